#pragma once
// Paired accuracy comparison of per-trial errors. A baseline study and the current build run
// with the same seed, so trial t sees the same noise in both: their errors are strongly
// correlated and the per-trial differences show changes that summary figures cannot.
//
// Per method, over the n trials where both succeeded, per parameter p with errors e₀ₜ, e₁ₜ:
//   D_p   = ln(MSE₁_p / MSE₀_p),   MSE_p = (1/n) Σₜ eₜ²           (log MSE ratio; RMSE × e^(D/2))
//   uₜ,p  = e₁ₜ²/MSE₁_p − e₀ₜ²/MSE₀_p    (influence of trial t: D_p ≈ (1/n) Σₜ uₜ,p to first order)
//   SE(D_p) = sd(u·,p)/√n
//   T     = (1/P) Σ_p D_p,   SE(T) = sd(ūₜ)/√n,  ūₜ = (1/P) Σ_p uₜ,p   (the parameters of one
//           trial are correlated: ūₜ carries that, a √P rule would not)
//   Δ|b|_p = |ē₁| − |ē₀|,   SE = sd(e₁ − e₀)/√n                    (paired change of |bias|)
// Pairing holds while the draws are shared: a new noise stream, schedule or sample selection
// makes e₀ and e₁ independent (correlation ≈ 0 ± 1/√n), while a change that keeps a fraction f of
// each interval's samples keeps a correlation of about √f. The gate calls pairing broken when
// the median over parameters of that correlation is below min_correlation (0.7: about half the
// samples shared; trimming 1 s more of each 5 s dwell still shares 60 %, correlation 0.8).
//
// Thresholds (family-wise false-alarm rate α per run, Bonferroni): half of α goes to the
// combined tests T (one per method, one-sided), half to the per-parameter tests (RMSE
// one-sided, |bias| two-sided since |a| − |b| ≤ |a − b|, and each method's failure count).
#include <cstddef>
#include <string>
#include <vector>

namespace accelbench::study {

struct PairedParameter {
  std::string name;
  double log_mse_ratio = 0.0, se_log_mse_ratio = 0.0;  ///< D_p, SE(D_p)
  double bias_change = 0.0, se_bias_change = 0.0;      ///< Δ|b|_p, SE
  double correlation = 1.0;                            ///< of e₀ and e₁ (1 when e₀ = e₁)
};

struct PairedMethod {
  std::size_t n = 0;                                   ///< trials where both succeeded
  double log_mse_ratio = 0.0, se_log_mse_ratio = 0.0;  ///< T, SE(T)
  double median_correlation = 1.0;
  std::vector<PairedParameter> parameters;
};

/// base[p][t], current[p][t]: the error of parameter p in trial t (NaN: the trial failed).
/// Every row has the same length; parameters with no finite truth (all NaN) are left out.
PairedMethod compare_paired(const std::vector<std::string>& names,
                            const std::vector<std::vector<double>>& base,
                            const std::vector<std::vector<double>>& current);

struct PairedGate {
  double alpha = 1e-3;           ///< family-wise false-alarm rate per run
  double min_change = 0.005;     ///< relative RMSE change (and |bias| change / RMSE₀) below which
                                 ///< nothing is flagged: a different rounding path is no loss
  double min_correlation = 0.7;  ///< median error correlation below which pairing is broken
};

struct PairedThresholds {
  double z_combined = 0.0;   ///< one-sided, per method
  double z_parameter = 0.0;  ///< one-sided, per parameter test (|bias|: each tail)
};

/// methods: the methods compared in the run; parameters: the sum of their parameter counts.
PairedThresholds paired_thresholds(double alpha, std::size_t methods, std::size_t parameters);

/// Worse by the log MSE ratio d with standard error se at threshold z.
bool paired_rmse_worse(double d, double se, double z, double min_change);
/// Worse by the |bias| change db (SE se) of a parameter with baseline RMSE rmse0.
bool paired_bias_worse(double db, double se, double z, double min_change, double rmse0);

}  // namespace accelbench::study
