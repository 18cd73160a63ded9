#pragma once
// The uniform front door of every estimator: one input type, one entry point, one result type.
//
//   CalibInput in;                       // intervals (from detect_static) or a table of poses
//   in.poses = observations(intervals, association, windows);   // or filled by hand from a table
//   Estimate e = estimate("known_pose", in);                     // throws Error with a reason
//
// Every estimator works on interval means ("the table form" of the source paper): pose k gives
// m_k (3 axes), its per-axis sd s_k and sample count n_k, so the mean's variance is s_k²/n_k
// (white noise). Weights are w_ki = n_k / s_ki². With noise_from_residuals (a table with no sd or
// n), all weights are 1 and the noise variance is estimated per axis from the residuals,
// σ̂_i² = RSS_i / dof_i, which then scales the covariance.
//
// Methods (parameter names in brackets, SI units: m/s² for biases, rad for angles):
//   two_point        paper case 1, one axis flipped ±1 g: b = (m₊+m₋)/2, k = (m₊−m₋)/(2g)     [k, b]
//   planar_four      paper case 2, axes a, c in one plane at ±e_a, ±e_c: per axis i (other axis j)
//                    b_i = mean of the 4, A = (m(+e_i)−m(−e_i))/2, B = (m(+e_j)−m(−e_j))/2,
//                    k_i = √(A²+B²)/g, alpha_i = atan2(B, A) (tilt of axis i toward j)
//                    [k_x, b_x, alpha_x, k_z, b_z, alpha_z] (letters of the two axes, in order)
//   known_pose       y = M g u_k + b, weighted LS over all poses, per axis row              [M00..M22,
//   b0..b2] orientation_free m_k = U g u_k + b with unknown u_k ∈ S² (nuisance, SphereManifold), U upper
//                    triangular (fixes the frame: sensor z = body z, sensor y in the body yz
//                    plane); Ceres from a closed-form ellipsoid fit                        [gain0..2,
//                    angle_xy, angle_xz, angle_yz, b0..b2]; linear = the canonical (U, b)
//   ieee1293_tumble  harmonic regression of each in-plane axis over the tumble angle          [K0_i, K1_i,
//   K2_i,
//                    K3_i, Kip_i|Kio_i, delta_i_p]; see tumble notes in docs/calibration.md
//   pose_refine      known_pose plus a direction u_k ∈ S² per pose with a prior N(u_nom, σ_pos²)
//                    from the table's positioning error                                  [M00..M22, b0..b2]
//   orientation_free_gain    the ladder's rung "bias_gain": m_k = g K u_k + b, K = diag(gain),
//                    u_k ∈ S² unknown; 6 parameters, needs 6 distinct directions     [gain0..2, b0..b2]
//   noise            each axis's white-noise density from the residuals of every static interval, and
//                    bias instability and random walk from the initial rest (noise.hpp); opt-in;
//                    with noise_terms the orientation and temperature coefficients (noise_scaling.hpp)
//                                                                   [N_x.., Nu_x.., Nt_x.., B_x.., K_x..]
//   known_pose_thermal  known_pose with temperature terms about θ0 (thermal.hpp)   [M00..M22, b0..b2,
//                    TB0..2, TSF0..2 (+ TBq0..2, TSFq0..2 with thermal_quadratic)]
//   known_pose_gls, orientation_free_gls  known_pose and orientation_free by generalised least
//                    squares under the noise model's covariance of the means (mean_covariance:
//                    bias instability, random walk, anti-alias filter, quantization; gls.cpp)
//   orientation_free_ladder  the richest rung of {bias_gain, bias_gain_orthogonality (= orientation_free)}
//                    the data determine and need (orientation_free_ladder below)
//
// Units and offsets: every estimator works on the means centred and scaled by the data
// (normalisation.hpp), so raw counts with a large offset (e.g. uint16 around 33,000 counts) are
// fitted like SI readings; gravity_mps2 stays in m/s², M is then in counts per m/s², b in counts.
//
// Diagnostics (Estimate::chi2_per_dof, misfit, covariance_scaled, diagnostics) are filled by
// known_pose, orientation_free and the ladder's rungs; see diagnostics.hpp.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "accelbench/calib/estimate.hpp"
#include "accelbench/calib/intervals.hpp"
#include "accelbench/calib/noise_scaling.hpp"
#include "accelbench/calib/spin.hpp"

namespace accelbench::calib {

struct NoiseStatistics;  // noise.hpp

/// One static pose reduced to its mean (a row of the paper's tables).
struct PoseObservation {
  Vec3 mean_mps2 = Vec3::Zero();
  Vec3 sd_mps2 = Vec3::Zero();  ///< population sd of the samples per axis (0 = unknown)
  double samples = 0.0;         ///< sample count n (0 = unknown)
  /// Nominal gravity-reaction direction in body axes (unit): at rest f_B = g up_B.
  std::optional<Vec3> up_B;
  /// Mid-time of the interval (observations() sets it): the diagnostics' drift test. Without
  /// it the pose order stands for time.
  std::optional<std::int64_t> t_ns;
  /// Mean sensor temperature of the pose, °C (observations() sets it when the readings carry a
  /// temperature): known_pose_thermal's θ_k.
  std::optional<double> temperature_c;
};

/// Robust loss on each pose's whitened residual norm s = ‖r_k‖² (Ceres's loss functions, scale
/// a = robust_scale_sigma): huber ρ = s for s ≤ a², 2a√s − a² beyond; cauchy ρ = a² log(1 + s/a²).
enum class RobustLoss { none, huber, cauchy };

/// A nominal dwell window of the schedule (sim::NominalPose without the sim dependency).
struct NominalWindow {
  Vec3 up_B = Vec3::UnitZ();
  std::int64_t start_ns = 0;
  std::int64_t end_ns = 0;
};

/// Which detected interval belongs to which nominal pose.
struct Association {
  std::vector<int> pose_of_interval;         ///< -1: interval with no pose
  std::vector<int> interval_of_pose;         ///< -1: pose with no interval
  std::vector<std::size_t> unmatched_poses;  ///< indices of poses that got no interval
  std::vector<std::size_t> unmatched_intervals;
};

/// By time overlap when windows have end_ns > start_ns (each interval to the window it overlaps
/// most; a window claimed twice keeps the longer overlap), else by order (interval k ↔ pose k).
Association associate(const std::vector<StaticInterval>& intervals,
                      const std::vector<NominalWindow>& windows);

/// PoseObservations from intervals: with windows, only associated intervals, each with its pose's
/// up_B; with no windows, every interval without up_B (orientation_free).
std::vector<PoseObservation> observations(const std::vector<StaticInterval>& intervals,
                                          const Association& association,
                                          const std::vector<NominalWindow>& windows);
std::vector<PoseObservation> observations(const std::vector<StaticInterval>& intervals);

struct CalibInput {
  std::vector<StaticInterval> intervals;  ///< carried into Estimate::intervals (may be empty: a table)
  std::vector<PoseObservation> poses;     ///< what the estimators fit
  std::vector<SpinObservation> spins;     ///< steady spin segments (spin_lever_arm, spin_size_effect)
  double gravity_mps2 = units::kStandardGravity_mps2;  ///< local g (1.0 for tables in units of g)
  bool noise_from_residuals = false;                   ///< ignore sd/n; estimate the noise from the residuals
  int axis = -1;  ///< two_point: the flipped axis (-1: find it from up_B or the means)
  std::array<int, 2> plane_axes = {0,
                                   2};  ///< planar_four: the two axes (used when poses allow several planes)
  double pose_sd_rad = 0.0;             ///< pose_refine: per-pose positioning error (rms angle, > 0)
  /// ieee1293_tumble: assume Kpp = 0 (the device model of sensor-model.md §2 has no Kpp term) to
  /// split K0 from K2 in one plane; false refuses K0 and K2 unless poses with zero input exist.
  bool tumble_assume_kpp_zero = true;
  /// ieee1293_tumble: fit the scale asymmetry δK1 too (a column |cos θ| per in-plane axis, dK1_j);
  /// refused by name when the angles do not separate it from K2 and K0.
  bool tumble_asymmetry = false;
  int max_iterations = 100;               ///< Ceres methods
  double direction_tolerance_rad = 1e-6;  ///< up_B matching (e.g. "+x" for two_point)
  /// Disturbed poses (known_pose, orientation_free, orientation_free_gain, the ladder). A robust
  /// loss downweights poses whose residual norm exceeds robust_scale_sigma noise σ (the
  /// covariance then uses the loss's weights ρ'); exclude_flagged re-fits without the interval
  /// flagged worst by the diagnostics, one at a time, until none is flagged, max_excluded poses
  /// are gone (0: a quarter of them) or the rest would not determine the model. Both are
  /// reported in Estimate::diagnostics (robust_loss, robust_weight, excluded_poses, notes).
  RobustLoss robust_loss = RobustLoss::none;
  double robust_scale_sigma = 3.0;
  bool exclude_flagged = false;
  std::size_t max_excluded = 0;
  /// Estimate::diagnostics (per-interval checks, influence, conditioning, misfit tests). false
  /// skips them (a Monte Carlo study that needs the estimate alone: they cost about as much as
  /// a known_pose fit itself); χ²/dof, its p-value and the scaled covariance are always given.
  /// exclude_flagged needs them and turns them on.
  bool diagnostics = true;
  /// noise: the residuals and the rest's Allan curve, computed from the readings
  /// (noise_statistics); unset for a table of means, which the method cannot use.
  std::shared_ptr<const NoiseStatistics> noise_statistics;
  /// noise: the orientation and temperature terms of the white noise to fit (noise_scaling.hpp;
  /// θ0 is theta0_c below).
  NoiseScalingTerms noise_terms;
  /// known_pose_thermal: the reference temperature θ0 of its coefficients (unset: the mean of
  /// the poses' temperatures, said in the notes) and whether to fit the quadratic terms too.
  std::optional<double> theta0_c;
  bool thermal_quadratic = false;
  /// known_pose_gls, orientation_free_gls: per axis the K×K covariance of the poses' means (pose
  /// order) under the noise model (the study fills it: study::interval_mean_covariance). Unset:
  /// those methods refuse.
  std::optional<std::array<Eigen::MatrixXd, 3>> mean_covariance;
};

/// Every method name `all` runs, in a fixed order (studies and their recorded outputs are held
/// to this set; the ladder methods are opt-in by name, extended_method_names()).
const std::vector<std::string>& method_names();
/// method_names() and then orientation_free_gain, orientation_free_ladder.
const std::vector<std::string>& extended_method_names();
/// Whether the method needs every pose's nominal direction up_B (false for the orientation-free
/// family: they take the intervals alone).
bool needs_known_poses(const std::string& method);
/// Whether the input carries what the method needs (known poses, the right pose set, counts).
/// For `--method all`; says nothing about the numerics (estimate still checks observability).
bool supports(const std::string& method, const CalibInput& input);
/// Runs one method. Throws Error: unknown method (listing the known ones), bad input (naming
/// the pose and field), unobservable parameters (naming them), failed solve (solver's reason).
Estimate estimate(const std::string& method, const CalibInput& input);

Estimate two_point(const CalibInput& input);
Estimate planar_four(const CalibInput& input);
Estimate known_pose(const CalibInput& input);
Estimate orientation_free(const CalibInput& input);
Estimate ieee1293_tumble(const CalibInput& input);
Estimate pose_refine(const CalibInput& input);
/// The ladder's rung "bias_gain" alone: m_k = g diag(gain) u_k + b, u_k ∈ S² unknown.
Estimate orientation_free_gain(const CalibInput& input);

/// known_pose and orientation_free by generalised least squares under mean_covariance (gls.cpp).
Estimate known_pose_gls(const CalibInput& input);
Estimate orientation_free_gls(const CalibInput& input);

/// y = M f + b with temperature bias and scale terms about θ0 (thermal.hpp).
Estimate known_pose_thermal(const CalibInput& input);

/// The model ladder for orientation-free data (rungs in order):
///   bias_gain                 6  b, per-axis gain               needs ≥ 6 distinct directions
///   bias_gain_orthogonality   9  + the three axis angles        needs ≥ 9 distinct directions
/// Directions are counted on the centred, scaled means (1° apart). A rung is tried when its
/// directions suffice and its observability check passes; the richer rung is selected when
/// its extra parameters are needed: LR test Δχ² = χ²_6 − χ²_9 against χ²(3) at level
/// kLadderLevel = 0.01 when the noise is known and the 9-parameter fit is consistent with it,
/// else the F test (Δχ²/3)/(χ²_9/dof_9) against F(3, dof_9) (a misfit inflates Δχ² with it).
/// Throws Error listing every rung's reason when not even bias_gain is determined.
struct Ladder {
  Estimate selected;                          ///< with model_selection set and the reasons in notes
  std::vector<RungReport> rungs;              ///< = selected.model_selection->rungs
  std::vector<std::optional<Estimate>> fits;  ///< per rung, when it was fitted
};
Ladder orientation_free_ladder(const CalibInput& input);

/// The 9 intrinsic parameters of a linear calibration and their covariance propagated from a
/// 12×12 covariance over [M row-major, b] through the Jacobian of model::intrinsic_of.
ParameterBlock intrinsic_block(const model::LinearCalibration& c, const Eigen::MatrixXd& linear_covariance);
/// d intrinsic / d [M row-major, b] (9×12), analytic.
Eigen::Matrix<double, 9, 12> intrinsic_jacobian(const model::LinearCalibration& c);

}  // namespace accelbench::calib
