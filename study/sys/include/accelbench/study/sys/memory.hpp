#pragma once
// Memory a command may use: estimated from its inputs before it allocates, refused beyond a limit.
//
//   --max-memory SIZE   bytes, or with a suffix K, M, G, T (powers of 1024; "2G", "512M", "1.5G")
//   default             half of the machine's memory: MemTotal of /proc/meminfo, or the cgroup's
//                       memory.max when that is lower (a container, a Slurm job)
// The estimates are of the large arrays only (what grows with the inputs), each part named in the
// refusal with the knobs that shrink it; the fixed cost of the process is a constant part.
#include <cstdint>
#include <string>
#include <vector>

namespace accelbench::study {

struct MemoryEstimate {
  struct Part {
    std::string what;  ///< e.g. "truth: 142,000,000 physics steps x 133 B"
    double bytes = 0.0;
  };
  std::vector<Part> parts;
  std::string knobs;  ///< what reduces it, e.g. "lower rig.physics_rate_hz (1e+06 Hz)"
  double total() const;
};

struct MemoryLimit {
  std::uint64_t bytes = 0;
  std::string origin;  ///< "--max-memory 2G" or "the default: half of this machine's 23.4 GiB"
};

/// "2G", "512M", "1.5G", "4096"; Error naming the text otherwise (also for 0).
std::uint64_t parse_memory_size(const std::string& text);
/// The machine's memory as this process sees it (MemTotal, capped by cgroup memory.max); 0 when unknown.
std::uint64_t machine_memory_bytes();
/// --max-memory's value, or the default when option is empty.
MemoryLimit memory_limit(const std::string& option);
/// "1.5 GiB", "512 MiB", "900 B".
std::string memory_text(double bytes);
/// Throws Error "COMMAND: needs about X (parts), more than LIMIT (origin); to reduce it: knobs,
/// or raise --max-memory" when the estimate exceeds the limit.
void check_memory(const std::string& command, const MemoryEstimate& estimate, const MemoryLimit& limit);

/// Process-wide, once at start: the allocator keeps what it frees below 32 MB for reuse instead
/// of handing it back to the system. With glibc's defaults a study's trial records (a few hundred
/// kB each, allocated and freed every trial) were at times trimmed and mapped afresh, a page fault
/// per 4 kB: 46 faults and about 60 µs a trial on one thread, measured. What the process holds
/// stays at its peak, which for a study does not grow with the trials. A no-op off glibc.
void keep_freed_memory();

}  // namespace accelbench::study
