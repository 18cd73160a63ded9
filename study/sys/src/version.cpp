#include "accelbench/study/sys/version.hpp"

namespace accelbench::study {
std::string version() { return ACCELBENCH_VERSION; }
}  // namespace accelbench::study
