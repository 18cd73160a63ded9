#pragma once
// Accuracy regression (`accelbench regress`): fixed-seed studies against a stored baseline.
//
// The baseline (format 2) keeps, per scenario and method, the summary figures and every
// trial's error per parameter. The current study runs with the baseline's seed and trial
// count, so its trials see the same noise: the comparison is paired (paired.hpp), per method
// on the mean over parameters of the log MSE ratio, and per parameter on the log MSE ratio and
// the change of |bias|, at a family-wise false-alarm rate α per run. When the draws are no
// longer shared (error correlation below PairedGate::min_correlation, or a trial's truth
// differs) pairing is broken: neither pass nor fail, the baseline must be updated deliberately.
//
// A format-1 baseline (summary figures only) gets the unpaired check of independent samples:
//   RMSE:      rmse − rmse₀ > σ · rmse₀ / √(2N)          (relative SE of an RMSE ≈ 1/√(2N))
//   bias:      |bias| − |bias₀| > σ · sd₀ / √N           (SE of a mean error)
//   failures:  f − f₀ > σ · √(N p (1 − p)),  p = max(f₀, 1)/N   (binomial SE)
// with σ = --sigma (3 by default). In both, a method or parameter missing from the current
// study is worse. Improvements pass (update the baseline to keep them).
#include <atomic>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "accelbench/study/engine/registry.hpp"
#include "accelbench/study/scale/paired.hpp"

namespace accelbench::study {

struct RegressFinding {
  std::string scenario, method, parameter, metric;
  double baseline = 0.0, current = 0.0, allowed = 0.0;  ///< allowed: the largest passing value
};

/// The paired estimate of one method's change: RMSE ratio exp(T/2) with its interval at the
/// gate's level (flagged when the interval lies above 1 and the ratio above 1 + min_change).
struct RegressChange {
  std::string scenario, method;
  std::size_t trials = 0;  ///< paired trials
  double rmse_ratio = 1.0, ratio_low = 1.0, ratio_high = 1.0;
  double z = 0.0;  ///< T / SE(T)
  double median_correlation = 1.0;
};

struct RegressOptions {
  std::vector<std::string> scenarios;  ///< scenario files
  std::vector<std::string> sets;       ///< --set overrides applied to every scenario
  std::string baseline_path;
  bool update = false;     ///< write the baseline instead of comparing
  bool overwrite = false;  ///< let update replace an existing baseline file (--overwrite)
  double sigma = 3.0;      ///< unpaired check (format-1 baselines)
  PairedGate gate;
  std::optional<int> trials;  ///< default: the baseline's, else the scenario's
  int threads = 1;
  std::string out_dir;  ///< the studies' output (one subdirectory per scenario); empty:
                        ///< a new temporary directory, removed afterwards
  const Registry* registry = nullptr;
  bool force = false;                       ///< replace other studies in out_dir (as run --force)
  std::string max_memory;                   ///< per study, as run's (sys/memory.hpp)
  bool allow_external = false;              ///< RunOptions::allow_external of every study (checked first)
  const std::atomic<bool>* stop = nullptr;  ///< set (e.g. by SIGINT): stop; nothing is compared or written
};

struct RegressResult {
  bool ok = true;            ///< nothing got worse, pairing held (or update)
  bool interrupted = false;  ///< stopped by *stop: not ok, no baseline written
  /// The draws changed for some method: not ok, and no verdict for it either way (worse holds the
  /// findings of the methods whose pairing held).
  bool pairing_broken = false;
  std::vector<RegressFinding> worse;
  std::vector<RegressChange> changes;  ///< paired methods
  std::vector<std::string> notes;      ///< why pairing broke; a format-1 baseline
  nlohmann::ordered_json current;      ///< baseline-shaped figures of this run
  std::string table;                   ///< human-readable comparison
};

/// The baseline entry of one study summary: {seed, trials, methods: {m: {trials, failures,
/// parameters: {p: {rmse, mean_error, sd_error}}}}}; with the study's trials.csv also, per
/// method, trial_errors: {p: [error of trial 0, …] (null: failed)} and truth_sum: [Σ_p truth of
/// trial t] (null: failed or no truth), which tells whether a trial's draws are still the same.
nlohmann::ordered_json baseline_entry(const nlohmann::ordered_json& summary,
                                      const std::string& trials_csv = "");

/// Throws Error naming the file and key for anything compare_with_baseline cannot read.
void check_baseline(const nlohmann::ordered_json& baseline, const std::string& path);

/// Compares current entries (scenario key → baseline_entry) with a checked baseline: paired
/// where both have trial_errors, unpaired (sigma) otherwise.
RegressResult compare_with_baseline(const nlohmann::ordered_json& baseline,
                                    const nlohmann::ordered_json& current, double sigma,
                                    const PairedGate& gate = {});

/// Runs the studies and compares (or, with update, writes the baseline file).
RegressResult run_regress(const RegressOptions& options);

}  // namespace accelbench::study
