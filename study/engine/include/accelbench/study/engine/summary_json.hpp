#pragma once
// summary.json: built from a SummaryAccumulator and the run's facts, read back for merge.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "accelbench/study/engine/shard.hpp"
#include "accelbench/study/engine/summary.hpp"

namespace accelbench::study {

struct RunInfo {
  bool complete = false;
  std::uint64_t seed = 1;
  std::uint64_t trials_requested = 0;  ///< of the whole study (all shards)
  std::uint64_t trial_begin = 0;       ///< first trial of this summary
  std::uint64_t trials_done = 0;       ///< committed (a prefix from trial_begin)
  ShardSpec shard;                     ///< count 1: the whole study (or a merge)
  int threads = 1;
  double wall_s = 0.0;
  std::string scenario_name;
  nlohmann::json resolved;
  std::vector<std::string> methods;
  /// Per method (order of methods): why its bound is not a bound for this sensor (empty: it is).
  std::vector<std::vector<std::string>> method_caveats;
  /// crlb.model's text when it is not the white-noise one (coloured noise: the linear methods'
  /// bound is the whole-noise one); empty: the white-noise text.
  std::string crlb_model;
  /// "sample" (readings, detection) or "means" (interval means drawn: means_level.hpp).
  std::string fidelity = "sample";
  nlohmann::ordered_json timing = nlohmann::ordered_json::object();
};

/// summary.json content. Keys, in order: complete, accelbench_version, scenario_name, seed,
/// trials, trials_requested, trial_begin, trial_end, [shard], fidelity, threads, wall_s,
/// trials_per_second, methods, crlb, scenario, timing. Timing keys: see summary_timing_keys().
nlohmann::ordered_json build_summary(const SummaryAccumulator& acc, const RunInfo& info);

/// A summary's fidelity: its "fidelity", or "sample" for a summary written before the key.
std::string summary_fidelity(const nlohmann::ordered_json& summary);

/// Reads and parses a summary.json (Error naming the file on failure).
nlohmann::ordered_json read_summary(const std::string& path);

}  // namespace accelbench::study
