#pragma once
// Noise-sensitivity (and any-key) sweeps: `accelbench sweep SCENARIO --vary key=START:STOP:STEPS[:log]`.
//
// At each grid point the scenario is loaded again with the point's --set overrides (after the
// user's), and a full Monte Carlo runs into DIR/points/<k>/. DIR/sweep.csv holds one row per
// point × method × parameter; per method and parameter group (scale, misalignment, bias;
// gain, angle, bias) a figure of RMSE (points) with the CRLB (line) against the first swept
// key, log axes where that axis is log, PNG and SVG.
#include <optional>
#include <string>
#include <vector>

#include "accelbench/study/engine/registry.hpp"
#include "accelbench/study/engine/shard.hpp"
#include "accelbench/study/scenario/sweep_grid.hpp"

namespace accelbench::study {

struct SweepOptions {
  std::string scenario_path;
  std::vector<std::string> sets;
  std::vector<VaryAxis> axes;
  std::optional<int> trials;
  int threads = 1;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> methods;
  std::string out_dir;
  const Registry* registry = nullptr;
  const std::atomic<bool>* stop = nullptr;
  bool allow_external = false;  ///< RunOptions::allow_external of every point (checked first)
  bool progress = false;
  bool plots = true;
  ShardSpec shard;  ///< which block of grid points this process runs
  /// out_dir holding another sweep (or files sweep does not write): replace it (sweep.csv and the
  /// figures removed first, points outside this grid removed, points of another study replaced);
  /// not with a shard. Without it such a directory is refused; the same sweep continues.
  bool force = false;
  std::string max_memory;           ///< per grid point, as run's (sys/memory.hpp)
  std::string fidelity = "sample";  ///< RunOptions::fidelity of every point
};

struct SweepResult {
  bool complete = false;     ///< every grid point is in sweep.csv
  bool interrupted = false;  ///< stopped by a signal before this shard's points were done
  std::size_t points_done = 0, points = 0;
  std::size_t points_reused = 0;    ///< of points_done, complete points found on disk
  std::size_t points_in_shard = 0;  ///< grid points this shard is responsible for
  std::string csv_path;
  std::vector<std::string> plots;
};

/// Checks every grid point's scenario, methods, trials and memory before out_dir is touched, then
/// takes out_dir (sys/output_dir.hpp: locked, shared between the shards of one sweep; another
/// sweep there refused unless force) and runs or reuses the points.
SweepResult run_sweep(const SweepOptions& options);

}  // namespace accelbench::study
