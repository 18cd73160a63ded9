#include "accelbench/study/sys/memory.hpp"

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#ifdef __GLIBC__
#include <malloc.h>
#endif

#include "accelbench/model/types.hpp"

namespace accelbench::study {

double MemoryEstimate::total() const {
  double t = 0.0;
  for (const auto& p : parts) t += p.bytes;
  return t;
}

std::uint64_t parse_memory_size(const std::string& text) {
  const auto bad = [&] {
    return Error("--max-memory '" + text + "': expected a size such as 2G, 512M, 1.5G or a number of bytes");
  };
  std::string s;
  for (char c : text)
    if (!std::isspace(static_cast<unsigned char>(c))) s += c;
  if (s.empty()) throw bad();
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || !std::isfinite(v) || v <= 0) throw bad();
  std::string suffix(end);
  for (auto& c : suffix) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (suffix.size() > 1 && suffix.back() == 'B') suffix.pop_back();
  if (suffix.size() > 1 && suffix.back() == 'I') suffix.pop_back();  // "GiB"
  double scale = 1.0;
  if (suffix == "K")
    scale = 1024.0;
  else if (suffix == "M")
    scale = 1024.0 * 1024;
  else if (suffix == "G")
    scale = 1024.0 * 1024 * 1024;
  else if (suffix == "T")
    scale = 1024.0 * 1024 * 1024 * 1024;
  else if (!suffix.empty() && suffix != "B")
    throw bad();
  const double bytes = v * scale;
  if (bytes < 1.0 || bytes > 1.8e19) throw bad();
  return static_cast<std::uint64_t>(bytes);
}

namespace {
std::uint64_t read_uint(const std::string& path) {
  std::ifstream in(path);
  std::string s;
  if (!(in >> s) || s == "max") return 0;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
  return *end == '\0' ? v : 0;
}
}  // namespace

std::uint64_t machine_memory_bytes() {
  std::uint64_t total = 0;
  std::ifstream in("/proc/meminfo");
  std::string key;
  unsigned long long kb = 0;
  std::string unit;
  while (in >> key >> kb >> unit) {
    if (key == "MemTotal:") {
      total = kb * 1024ull;
      break;
    }
  }
  // cgroup v2 (a container, a Slurm job step): the group's limit, where it is lower
  std::ifstream cg("/proc/self/cgroup");
  std::string line;
  while (std::getline(cg, line)) {
    if (line.rfind("0::", 0) != 0) continue;
    const std::uint64_t lim = read_uint("/sys/fs/cgroup" + line.substr(3) + "/memory.max");
    if (lim > 0 && (total == 0 || lim < total)) total = lim;
  }
  return total;
}

MemoryLimit memory_limit(const std::string& option) {
  MemoryLimit l;
  if (!option.empty()) {
    l.bytes = parse_memory_size(option);
    l.origin = "--max-memory " + option;
    return l;
  }
  const std::uint64_t m = machine_memory_bytes();
  if (m == 0) {
    l.bytes = 4ull << 30;
    l.origin = "the default when the machine's memory is unknown";
  } else {
    l.bytes = m / 2;
    l.origin = "the default: half of this machine's " + memory_text(static_cast<double>(m));
  }
  return l;
}

std::string memory_text(double b) {
  if (b >= 1024.0 * 1024 * 1024) return fmt::format("{:.1f} GiB", b / (1024.0 * 1024 * 1024));
  if (b >= 1024.0 * 1024) return fmt::format("{:.1f} MiB", b / (1024.0 * 1024));
  if (b >= 1024.0) return fmt::format("{:.1f} KiB", b / 1024.0);
  return fmt::format("{:.0f} B", b);
}

void check_memory(const std::string& command, const MemoryEstimate& e, const MemoryLimit& limit) {
  const double total = e.total();
  if (total <= static_cast<double>(limit.bytes)) return;
  std::string parts;
  for (const auto& p : e.parts) parts += (parts.empty() ? "" : "; ") + p.what + " = " + memory_text(p.bytes);
  throw Error(
      fmt::format("{}: needs about {} of memory ({}), more than {} ({}); to reduce it: {}, or raise "
                  "--max-memory",
                  command, memory_text(total), parts, memory_text(static_cast<double>(limit.bytes)),
                  limit.origin, e.knobs.empty() ? "use smaller inputs" : e.knobs));
}

void keep_freed_memory() {
#ifdef __GLIBC__
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // a fixed threshold: blocks below it come from the heap
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
}

}  // namespace accelbench::study
