#pragma once
// The result of one estimator: named parameters, their covariance, and what could not be known.
#include <Eigen/Core>
#include <algorithm>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "accelbench/calib/intervals.hpp"
#include "accelbench/model/linear.hpp"

namespace accelbench::calib {

/// What the data determine. Estimators check this BEFORE solving and throw Error (message naming
/// the undetermined parameters and what the schedule lacks) when a parameter they must estimate
/// is not determined. On success ok = true and condition_number is that of the information
/// matrix scaled to unit diagonal. Only ieee1293_tumble returns a partial set: the terms its N
/// and planes cannot separate are listed in `undetermined` (never given values) with the reason.
struct Observability {
  bool ok = true;
  std::vector<std::string> undetermined;  ///< parameter names the data cannot determine
  std::string reason;                     ///< what the schedule lacks
  /// Of the (scaled) information matrix; NaN when not computed (CalibInput::diagnostics off and
  /// the information proven well conditioned without it).
  double condition_number = 0.0;
};

/// A derived parameter set with its propagated covariance (e.g. the intrinsic 9 of a 12-parameter
/// fit, through the Jacobian of model::intrinsic_of).
struct ParameterBlock {
  std::vector<std::string> names;
  Eigen::VectorXd values;
  Eigen::MatrixXd covariance;
  Eigen::VectorXd std_errors() const { return covariance.diagonal().cwiseSqrt(); }
};

/// Which covariance a consumer should quote (Estimate::primary).
enum class CovarianceKind {
  white,   ///< Estimate::covariance: the noise of the means is sd²/n (white noise), as the data say
  scaled,  ///< Estimate::covariance_scaled = covariance · χ²/dof: the misfit is significant, so the
           ///< white-noise errors are too small by √(χ²/dof) at least
};

/// One fitted interval mean checked against the fit. Whitened residual r = √w ∘ (m − m̂)
/// (w = n/sd², so r is in units of the noise sd of the mean). Its covariance under the model is
/// I − H_kk (H the hat matrix of the linearised fit, the pose's free direction included), so
///   T = rᵀ (I − H_kk)⁺ r ~ χ²(dof),  dof = rank(I − H_kk)
/// (3 with known directions, 1 orientation-free: an unknown direction absorbs two of the three
/// components, so a pose is checked only along the radius of the ellipsoid).
struct IntervalCheck {
  std::size_t pose = 0;                ///< index into CalibInput::poses (the input of the fit)
  Vec3 residual_sigma = Vec3::Zero();  ///< √w ∘ (m − m̂), noise-σ units
  /// T above, against the fit without the intervals flagged before this one (the backward search
  /// of FitDiagnostics::flagged); with the noise known, T is this pose's own deletion statistic.
  /// With the noise estimated from the residuals, T is in units of the noise estimated without
  /// this pose (externally studentised), and T / dof is F(dof, ν − dof).
  double statistic = 0.0;
  int dof = 0;            ///< 0: nothing left to check (the pose alone determines something)
  double leverage = 0.0;  ///< trace H_kk (the pose's own direction counts 2)
  double p_value = 1.0;   ///< P(χ²(dof) ≥ T), or P(F(dof, ν − dof) ≥ T / dof) (noise estimated)
  double z = 0.0;         ///< normal deviate of the same upper-tail probability
  /// Prediction error of this pose by the fit without it, ‖(I − H_kk)⁺ r‖ (noise-σ units; the
  /// exact leave-one-out residual for a linear model, first order otherwise).
  double loo_error_sigma = 0.0;  ///< (of the full fit)
  /// The largest change of a reported parameter when this pose is left out, in primary SE
  /// (first order), and which parameter (Influence lists those beyond kInfluenceSe).
  double max_change_se = 0.0;
  std::string max_change_parameter;
  bool flagged = false;  ///< p_value < kIntervalFamilyAlpha / K (Bonferroni)
};

/// A pose on which a parameter rests: without it the parameter is undetermined, its standard
/// error grows by more than kInfluenceSeRatio, or it moves by more than kInfluenceSe standard errors.
struct Influence {
  std::size_t pose = 0;    ///< index into CalibInput::poses
  std::string parameter;   ///< Estimate::names entry
  double change_se = 0.0;  ///< (θ without the pose − θ) / primary SE (first order)
  double se_ratio = 1.0;   ///< SE without the pose / SE (∞ when undetermined)
  bool undetermined_without = false;
};

/// A score test of a term the model lacks, on the whitened residuals of the linearised fit:
/// S = gᵀ (F̂ᵀF̂)⁺ g with F̂ the term's columns with the model's own columns projected out and
/// g = F̂ᵀ r; S ~ χ²(rank F̂) when the term is absent.
struct MisfitTest {
  std::string term;  ///< "drift" (linear in time per axis) or "second_order" (u_a u_b per axis)
  double statistic = 0.0;
  int dof = 0;
  double p_value = 1.0;
  bool significant = false;  ///< p_value < kMisfitP
};

/// Diagnostics of a least-squares fit (known_pose, orientation_free and its rungs; pose_refine
/// has only the χ² part). Thresholds (constants in diagnostics.hpp, reasons there):
/// kMisfitP = 1e-3, kIntervalFamilyAlpha = 0.01, kConditionLimit = 1e4, kInflationLimit = 100,
/// kInfluenceSe = 3, kInfluenceSeRatio = 2.
struct FitDiagnostics {
  bool available = false;  ///< false: closed forms without residual freedom, or no noise information
  std::string noise;       ///< "white (sd/n)" or "from the residuals" (σ units are then σ̂)
  std::vector<IntervalCheck> intervals;  ///< one per fitted pose
  /// Poses (CalibInput::poses indices) beyond the threshold, worst first: found by a backward
  /// search, each checked against the fit without those flagged before it (IntervalCheck).
  std::vector<std::size_t> flagged;
  /// Poses as far from the fit as a flagged one when it was flagged (statistic within 5 %):
  /// which of them is disturbed cannot be told (two repeats of a face that disagree).
  std::vector<std::size_t> tied_with_flagged;
  double chi2_without_flagged = 0.0;  ///< χ² of the fit without them (first order)
  int dof_without_flagged = 0;
  double loo_rms_sigma = 0.0;  ///< rms of IntervalCheck::loo_error_sigma
  /// Of the information in the reported parameters, scaled to unit diagonal.
  double condition_number = 0.0;
  bool ill_conditioned = false;  ///< condition_number > kConditionLimit or any inflation > kInflationLimit
  /// Variance inflation per parameter (Estimate::names order): C_jj · I_jj ≥ 1, the factor by
  /// which correlation with the other parameters multiplies its variance.
  Eigen::VectorXd inflation;
  std::vector<Influence> influential;
  std::vector<MisfitTest> misfit_tests;     ///< run when the misfit is significant
  std::vector<std::size_t> excluded_poses;  ///< poses left out by the exclusion re-fit (input indices)
  std::string robust_loss;                  ///< "" (none), "huber" or "cauchy" with its scale
  std::vector<double> robust_weight;  ///< per fitted pose: ρ'(‖r‖²) at the solution (1 = full weight)
  std::vector<std::string> notes;     ///< what is wrong and its likely causes, in words
};

/// The model ladder (orientation_free_ladder): every rung tried and why the ladder stopped.
struct RungReport {
  std::string rung;    ///< "bias_gain" (6) or "bias_gain_orthogonality" (9)
  std::string method;  ///< the method that fits it ("orientation_free_gain", "orientation_free")
  int parameters = 0;
  std::size_t distinct_directions = 0;
  bool fitted = false;
  bool selected = false;
  std::string reason;  ///< why refused, or why selected / not selected
  double chi2 = 0.0;
  int dof = 0;
  double p_value = 1.0;  ///< goodness of fit of this rung
  double aic = 0.0;      ///< χ² + 2p, for reference (the choice is by the test below)
  /// Test of this rung against the previous one: LR (Δχ² vs χ²(Δp)) when the noise is known and
  /// the richer fit consistent, else F = (Δχ²/Δp)/(χ²/dof of the richer rung) vs F(Δp, dof).
  std::string test;  ///< "" (first rung), "LR" or "F"
  double test_statistic = 0.0;
  double test_p_value = 1.0;
};

struct ModelSelection {
  std::vector<RungReport> rungs;
  std::string selected;         ///< rung name
  std::string selected_method;  ///< method of the selected rung
  double level = 0.0;           ///< the test level (kLadderLevel)
};

struct Estimate {
  std::string method;              ///< "known_pose", "orientation_free", ...
  std::vector<std::string> names;  ///< parameter names, as in the result JSON and summaries
  Eigen::VectorXd values;          ///< SI (m/s², rad, dimensionless)
  /// Same order as names. From the Fisher information at the solution (noise from the intervals'
  /// sd and sample counts, or from the residuals when noise_from_residuals). A 0×0 matrix means
  /// the data carry no noise information at all (a table without sd and no residual freedom).
  Eigen::MatrixXd covariance;
  /// The correction this estimate implies, where it implies one (apply, tilt).
  std::optional<model::LinearCalibration> linear;
  std::optional<Eigen::MatrixXd> linear_covariance;  ///< 12×12 over [M row-major, b] when linear is set
  /// The intrinsic (mount-invariant) set, model::Intrinsic::names() order, where the method
  /// determines it (known_pose, pose_refine, orientation_free).
  std::optional<ParameterBlock> intrinsic;
  std::vector<StaticInterval> intervals;  ///< the intervals used
  double residual_rms_mps2 = 0.0;         ///< rms over all fitted interval-mean components
  double chi2 = 0.0;                      ///< weighted residual sum of squares at the solution
  int dof = 0;                            ///< residual degrees of freedom (components − parameters)
  Observability observability;
  int iterations = 0;
  std::vector<std::string> notes;  ///< assumptions made, conventions (printed with the result)
  /// known_pose_thermal: the reference temperature θ0 of its temperature coefficients, °C
  /// (M and b are the calibration at it).
  std::optional<double> theta0_c;

  /// Goodness of fit: χ²/dof and P(χ²(dof) ≥ χ²) (NaN when dof ≤ 0 or the noise was estimated
  /// from the residuals, which makes χ²/dof = 1 by construction).
  double chi2_per_dof = std::numeric_limits<double>::quiet_NaN();
  double chi2_p_value = std::numeric_limits<double>::quiet_NaN();
  bool misfit = false;  ///< chi2_p_value < kMisfitP (and χ²/dof > 1)
  /// covariance · max(1, χ²/dof) (same order as names; empty when chi2_per_dof is NaN). The white
  /// covariance stays in `covariance`; `primary` says which to quote.
  Eigen::MatrixXd covariance_scaled;
  CovarianceKind primary = CovarianceKind::white;
  FitDiagnostics diagnostics;
  std::optional<ModelSelection> model_selection;  ///< orientation_free_ladder only

  Eigen::VectorXd std_errors() const { return covariance.diagonal().cwiseSqrt(); }
  /// The covariance to quote (scaled when the misfit is significant) and its standard errors.
  const Eigen::MatrixXd& primary_covariance() const {
    return primary == CovarianceKind::scaled ? covariance_scaled : covariance;
  }
  Eigen::VectorXd primary_std_errors() const { return primary_covariance().diagonal().cwiseSqrt(); }
  /// Factor on every covariance of this estimate (linear_covariance, intrinsic) for the primary one.
  double covariance_factor() const {
    return primary == CovarianceKind::scaled ? std::max(1.0, chi2_per_dof) : 1.0;
  }
  /// Index of a named parameter, or -1.
  int index(const std::string& name) const {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return static_cast<int>(i);
    return -1;
  }
  /// Value of a named parameter; throws Error naming it when absent.
  double value(const std::string& name) const;
};

}  // namespace accelbench::calib
