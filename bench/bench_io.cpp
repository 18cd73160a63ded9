// Reading a long recording: a generated 10-million-sample EuRoC imu0/data.csv (200 Hz, 13.9 h,
// twelve static poses in turn with 5 s moves, white noise, every number at full precision as
// real EuRoC files have them: ~1.45 GB) read by study::read_euroc (two threads, and one), then
// the Allan deviation and the static-interval detector on its readings. Reports the times, MB/s
// and the process's peak resident memory. Figures go to docs/formats.md, never to pass/fail.
//
// The file is generated once (streamed, a few MB of memory) at
// $ACCELBENCH_BENCH_IO_FILE, else <temp>/accelbench-bench-io/euroc_10M.csv, and kept for the
// whole-command measurements of docs/formats.md (/usr/bin/time -v accelbench allan|calibrate).
#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <sys/resource.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "accelbench/calib/intervals.hpp"
#include "accelbench/model/allan.hpp"
#include "accelbench/study/io/readings.hpp"
#include "accelbench/study/io/writers.hpp"
#include "smoke.hpp"

using namespace accelbench;
namespace fs = std::filesystem;

namespace {

const std::size_t kSamples = bench::size<std::size_t>(10'000'000, 100'000);
constexpr double kRate_hz = 200.0;

std::string bench_file() {
  if (const char* p = std::getenv("ACCELBENCH_BENCH_IO_FILE")) return p;
  return (fs::temp_directory_path() / "accelbench-bench-io" /
          (bench::smoke() ? "euroc_smoke.csv" : "euroc_10M.csv"))
      .string();
}

/// Deterministic white noise (LCG + Box-Muller): the same file on every machine.
struct Noise {
  std::uint64_t s = 0x9e3779b97f4a7c15ULL;
  double uniform() {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (static_cast<double>(s >> 11) + 0.5) / 9007199254740992.0;
  }
  double normal() { return std::sqrt(-2.0 * std::log(uniform())) * std::cos(6.283185307179586 * uniform()); }
};

void generate(const std::string& path) {
  fs::create_directories(fs::path(path).parent_path());
  const std::string tmp = path + ".partial";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot write " + tmp);
  // twelve directions (an icosahedron's vertices): enough distinct poses for every method
  const double a = 0.5257311121191336, b = 0.85065080835204;
  const Vec3 up[12] = {{-a, b, 0},  {a, b, 0},  {-a, -b, 0}, {a, -b, 0}, {0, -a, b},  {0, a, b},
                       {0, -a, -b}, {0, a, -b}, {b, 0, -a},  {b, 0, a},  {-b, 0, -a}, {-b, 0, a}};
  const std::size_t dwell = static_cast<std::size_t>(60 * kRate_hz),
                    move = static_cast<std::size_t>(5 * kRate_hz);
  Noise n;
  fmt::memory_buffer buf;
  fmt::format_to(std::back_inserter(buf), "{}\n", study::kEurocHeader);
  for (std::size_t k = 0; k < kSamples; ++k) {
    const std::size_t cycle = k / (dwell + move), in = k % (dwell + move);
    const Vec3& u0 = up[cycle % 12];
    const Vec3& u1 = up[(cycle + 1) % 12];
    const double s = in < dwell ? 0.0 : static_cast<double>(in - dwell + 1) / static_cast<double>(move + 1);
    const Vec3 f_B = 9.80665 * ((1 - s) * u0 + s * u1).normalized();
    const auto t_ns =
        static_cast<std::int64_t>(1'403'636'579'758'555'392LL + static_cast<std::int64_t>(k) * 5'000'000);
    fmt::format_to(std::back_inserter(buf), "{},{},{},{},{},{},{}\n", t_ns, 0.002 * n.normal(),
                   0.002 * n.normal(), 0.002 * n.normal(), f_B(0) + 0.02 * n.normal(),
                   f_B(1) + 0.02 * n.normal(), f_B(2) + 0.02 * n.normal());
    if (buf.size() > (1u << 20)) {
      std::fwrite(buf.data(), 1, buf.size(), f);
      buf.clear();
    }
  }
  std::fwrite(buf.data(), 1, buf.size(), f);
  if (std::fclose(f) != 0) throw std::runtime_error("cannot write " + tmp);
  fs::rename(tmp, path);
}

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

}  // namespace

// Arg 1: the default read (two threads on a file this long); arg 0: one thread.
static void BM_ReadEuroc10M(benchmark::State& state) {
  const std::string path = bench_file();
  if (!fs::exists(path)) generate(path);
  const double bytes = static_cast<double>(fs::file_size(path));
  study::ReadOptions o;
  if (state.range(0) == 0) o.two_thread_min_bytes = 0;
  std::size_t rows = 0;
  for (auto _ : state) {
    const model::Readings r = study::read_euroc(path, o);
    rows = r.size();
    benchmark::DoNotOptimize(r.y_mps2.data());
  }
  state.counters["samples"] = static_cast<double>(rows);
  state.counters["file_MB"] = bytes / 1e6;
  state.counters["MB_per_s"] =
      benchmark::Counter(bytes / 1e6 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["peak_rss_MiB"] = peak_rss_mib();  // the whole process: the readings dominate
  state.counters["readings_MiB"] =
      static_cast<double>(rows) * (sizeof(std::int64_t) + sizeof(Vec3)) / 1048576.0;
}
BENCHMARK(BM_ReadEuroc10M)
    ->Arg(1)
    ->Arg(0)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(bench::size(3, 1))
    ->UseRealTime();

/// The file's readings, read once for the analyses below.
const model::Readings& bench_readings() {
  static const model::Readings r = [] {
    const std::string path = bench_file();
    if (!fs::exists(path)) generate(path);
    return study::read_euroc(path);
  }();
  return r;
}

// What `accelbench allan` computes after the read: three axes, 4 points per octave.
static void BM_AllanDeviation10M(benchmark::State& state) {
  const model::Readings& r = bench_readings();
  for (auto _ : state) {
    const auto curves = model::allan_deviation(r, 4);
    benchmark::DoNotOptimize(curves[0].adev.data());
  }
  state.counters["peak_rss_MiB"] = peak_rss_mib();
}
BENCHMARK(BM_AllanDeviation10M)->Unit(benchmark::kMillisecond)->Iterations(bench::size(3, 1))->UseRealTime();

// The static-interval detector of `calibrate` (and of allan's static check).
static void BM_DetectStatic10M(benchmark::State& state) {
  const model::Readings& r = bench_readings();
  std::size_t found = 0;
  for (auto _ : state) found = calib::detect_static(r, calib::DetectorConfig{}).size();
  state.counters["intervals"] = static_cast<double>(found);
  state.counters["peak_rss_MiB"] = peak_rss_mib();
}
BENCHMARK(BM_DetectStatic10M)->Unit(benchmark::kMillisecond)->Iterations(bench::size(3, 1))->UseRealTime();

BENCHMARK_MAIN();
