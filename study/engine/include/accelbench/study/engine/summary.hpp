#pragma once
// The running summary of a study, built from its per-trial records (io/trials_csv.hpp).
//
// A running reduction in trial order (Welford for mean and sd), never a store of all
// estimates: memory is flat in the number of trials.
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "accelbench/study/io/trials_csv.hpp"

namespace accelbench::study {

/// Half-width factor of the reported 95 % intervals (two-sided normal quantile).
inline constexpr double kZ95 = 1.959963984540054;

/// A trial's standard errors are at rounding level when every one is below this fraction of the
/// largest |estimate| of that trial (noise-free data: the covariance is round-off, so NEES and
/// coverage measure nothing). A method is flagged when at least half its trials are.
inline constexpr double kRoundingLevelSe = 1e-9;

/// Distinct failure kinds kept per method; further kinds are counted under kOtherFailures.
inline constexpr std::size_t kMaxFailureKinds = 20;
inline constexpr const char* kOtherFailures = "(other reasons)";

/// Running statistics of one parameter of one method (Welford, in trial order).
struct ParamStats {
  std::uint64_t n = 0;  ///< trials with a finite error
  double err_mean = 0.0, err_m2 = 0.0;
  double err_sq_sum = 0.0;
  double truth_mean = 0.0;
  double se_sq_sum = 0.0;  ///< Σ std_error² (for the rms reported standard error)
  std::uint64_t se_n = 0;
  std::uint64_t covered = 0;  ///< |error| <= z95 · std_error
  double crlb_var_sum = 0.0;  ///< Σ crlb_sd² (bound on the mean squared error)
  std::uint64_t crlb_n = 0;
  void add(const ParamResult& p);
};

struct MethodStats {
  std::string method;
  std::uint64_t trials = 0;
  std::uint64_t failures = 0;
  /// Failures grouped by kind: the reason with its numbers masked (sys/text.hpp). A kind whose
  /// reasons were all the same text is reported under that text; one whose reasons differ (in
  /// their numbers) under the masked text, with its first reason as the example.
  struct FailureKind {
    std::uint64_t count = 0;
    std::string first;    ///< the first reason of this kind, in full
    bool varied = false;  ///< a later reason of this kind differed from first
    const std::string& key(const std::string& kind) const { return varied ? kind : first; }
  };
  std::map<std::string, FailureKind> failures_by_kind;
  std::vector<std::string> order;  ///< parameter names in first-seen order
  std::map<std::string, ParamStats> params;
  double nees_sum = 0.0;
  std::uint64_t nees_n = 0;
  std::size_t nees_dof = 0;
  std::uint64_t se_checked = 0;   ///< successful trials with standard errors
  std::uint64_t se_rounding = 0;  ///< of those, trials whose standard errors are at rounding level
  bool se_at_rounding_level() const { return se_checked > 0 && 2 * se_rounding >= se_checked; }
};

class SummaryAccumulator {
 public:
  /// Methods appear in the summary in this order (others after, as first seen).
  explicit SummaryAccumulator(std::vector<std::string> method_order = {});
  /// Must be called in increasing trial order.
  void add(const TrialResult& t);
  std::uint64_t trials() const { return trials_; }
  const std::vector<MethodStats>& methods() const { return methods_; }
  /// {"<method>": {"trials", "failures", "failure_reasons" {reason or kind: count},
  ///  "failure_examples" {kind: its first reason} (kinds whose reasons varied), "nees_mean", "nees_dof",
  ///  "se_at_rounding_level", ["note"], "parameters": {"<p>": {truth_mean, mean_error, sd_error, rmse,
  ///  crlb_sd, efficiency, coverage95, se_rms, n}}}}; non-finite numbers become null. With
  ///  se_at_rounding_level the note says that nees_mean and coverage95 are not meaningful.
  nlohmann::ordered_json methods_json() const;

 private:
  MethodStats& method(const std::string& name);
  std::vector<MethodStats> methods_;
  std::uint64_t trials_ = 0;
  std::uint64_t last_trial_ = 0;
};

/// A human-readable table of a summary's methods (parameter, truth, bias, sd, RMSE, CRLB,
/// efficiency, coverage; failures and NEES per method).
std::string format_summary_table(const nlohmann::ordered_json& summary);

}  // namespace accelbench::study
