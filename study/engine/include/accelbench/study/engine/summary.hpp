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
  std::map<std::string, std::uint64_t> failure_reasons;
  std::vector<std::string> order;  ///< parameter names in first-seen order
  std::map<std::string, ParamStats> params;
  double nees_sum = 0.0;
  std::uint64_t nees_n = 0;
  std::size_t nees_dof = 0;
};

class SummaryAccumulator {
 public:
  /// Methods appear in the summary in this order (others after, as first seen).
  explicit SummaryAccumulator(std::vector<std::string> method_order = {});
  /// Must be called in increasing trial order.
  void add(const TrialResult& t);
  std::uint64_t trials() const { return trials_; }
  const std::vector<MethodStats>& methods() const { return methods_; }
  /// {"<method>": {"trials", "failures", "failure_reasons", "nees_mean", "nees_dof",
  ///  "parameters": {"<p>": {truth_mean, mean_error, sd_error, rmse, crlb_sd, efficiency,
  ///  coverage95, se_rms, n}}}}; non-finite numbers become null.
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
