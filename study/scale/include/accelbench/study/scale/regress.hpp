#pragma once
// Accuracy regression (`accelbench regress`): fixed-seed studies against a stored baseline.
//
// Per scenario, method and parameter the baseline keeps RMSE, bias (mean error), error sd and
// the failure count of a study with N trials. A current study (same seed, same N) is worse when
//   RMSE:      rmse − rmse₀ > σ · rmse₀ / √(2N)          (relative SE of an RMSE ≈ 1/√(2N))
//   bias:      |bias| − |bias₀| > σ · sd₀ / √N           (SE of a mean error)
//   failures:  f − f₀ > σ · √(N p (1 − p)),  p = max(f₀, 1)/N   (binomial SE)
// with σ = --sigma (3 by default); a method or parameter missing from the current study is
// worse too. Improvements pass (update the baseline to keep them).
#include <atomic>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "accelbench/study/engine/registry.hpp"

namespace accelbench::study {

struct RegressFinding {
  std::string scenario, method, parameter, metric;
  double baseline = 0.0, current = 0.0, allowed = 0.0;  ///< allowed: the largest passing value
};

struct RegressOptions {
  std::vector<std::string> scenarios;  ///< scenario files
  std::vector<std::string> sets;       ///< --set overrides applied to every scenario
  std::string baseline_path;
  bool update = false;  ///< write the baseline instead of comparing
  double sigma = 3.0;
  std::optional<int> trials;  ///< default: the baseline's, else the scenario's
  int threads = 1;
  std::string out_dir;  ///< the studies' output (one subdirectory per scenario)
  const Registry* registry = nullptr;
  bool allow_external = false;              ///< RunOptions::allow_external of every study (checked first)
  const std::atomic<bool>* stop = nullptr;  ///< set (e.g. by SIGINT): stop; nothing is compared or written
};

struct RegressResult {
  bool ok = true;            ///< nothing got worse (or update)
  bool interrupted = false;  ///< stopped by *stop: not ok, no baseline written
  std::vector<RegressFinding> worse;
  nlohmann::ordered_json current;  ///< baseline-shaped figures of this run
  std::string table;               ///< human-readable comparison
};

/// The baseline entry of one study summary: {seed, trials, methods: {m: {trials, failures,
/// parameters: {p: {rmse, mean_error, sd_error}}}}}.
nlohmann::ordered_json baseline_entry(const nlohmann::ordered_json& summary);

/// Compares current entries (scenario key → baseline_entry) with a baseline's.
RegressResult compare_with_baseline(const nlohmann::ordered_json& baseline,
                                    const nlohmann::ordered_json& current, double sigma);

/// Runs the studies and compares (or, with update, writes the baseline file).
RegressResult run_regress(const RegressOptions& options);

}  // namespace accelbench::study
