// libFuzzer entry point; the body is in fuzz_writers_body.hpp (shared with the regression test).
#include "fuzz_writers_body.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  accelbench::fuzz::writers_one(data, size);
  return 0;
}
