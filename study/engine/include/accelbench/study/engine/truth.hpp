#pragma once
// What a study compares an estimate with: the truth of each estimated parameter and the
// Cramér–Rao bound of the estimator's parameter set, both for one trial.
//
// Estimands come in families. A family claims an estimate (by its method and parameter names)
// and gives, in the estimate's parameter order, each parameter's truth from the injected
// sensor and the bound covariance of exactly that set. The first family in truth_families()
// that claims an estimate evaluates it; an estimate no family claims is reported with its
// values and no error. Adding a family: its own file study/engine/src/truth_<family>.cpp, a
// factory declared in src/truth_families.hpp, one line in the list of src/truth.cpp.
#include <Eigen/Core>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "accelbench/calib/estimate.hpp"
#include "accelbench/calib/intervals.hpp"
#include "accelbench/model/linear.hpp"
#include "accelbench/model/params.hpp"
#include "accelbench/model/readings.hpp"
#include "accelbench/sim/schedule.hpp"
#include "accelbench/study/engine/crlb.hpp"
#include "accelbench/study/scenario/scenario.hpp"

namespace accelbench::study {

/// One trial's truth: the sensor drawn for the trial and what it drew.
struct TrialTruth {
  model::SensorParams params;  ///< this trial's sensor (per-trial draws applied)
  Vec3 turn_on_bias_mps2 = Vec3::Zero();
  model::LinearCalibration linear;  ///< linear_part(params.det), the turn-on bias added to b
  Eigen::Matrix<double, 12, 1> linear_vec = Eigen::Matrix<double, 12, 1>::Zero();   ///< to_vector(linear)
  Eigen::Matrix<double, 9, 1> intrinsic_vec = Eigen::Matrix<double, 9, 1>::Zero();  ///< of linear
};

/// A detected static interval as a bound sees it.
struct TruthInterval {
  const calib::StaticInterval* detected = nullptr;  ///< in the trial's readings
  int pose = -1;                                    ///< associated nominal pose, -1 none
  Vec3 f_B_mps2 = Vec3::Zero();                     ///< truth mean specific force at the sensor
  double samples = 0.0;
  Vec3 sigma_mps2 =
      Vec3::Zero();            ///< white-noise sd of one sample per axis (orientation, temperature terms in)
  double temperature_c = 0.0;  ///< mean sensor temperature over the interval
};

/// The mean sensor temperature of a detected interval as the truth takes it: the recorded mean,
/// else the scenario's profile start.
double interval_temperature_c(const calib::StaticInterval& detected, const Scenario& scenario);

/// A detected interval as a bound sees it for sensor `params`: f_B_mps2 the truth mean specific
/// force over it, σ the white sd there (white_noise_sigma); pose unset.
TruthInterval truth_interval(const calib::StaticInterval& detected, const Vec3& f_B_mps2,
                             const model::SensorParams& params, double temperature_c);

/// The interval as engine/crlb.hpp's CrlbInterval (times from its sample indices at sample_rate_hz).
CrlbInterval to_crlb(const TruthInterval& interval, double sample_rate_hz);

/// Everything a family may use, for one trial.
struct TruthContext {
  const Scenario& scenario;
  const TrialTruth& truth;
  const model::Readings& readings;
  const std::vector<TruthInterval>& intervals;  ///< every detected interval, time order
  const std::vector<int>& interval_of_pose;     ///< per nominal pose: index into intervals, -1 none
  const model::MotionSeries& motion;            ///< the study's truth motion (physics rate)
  const sim::NominalSchedule& nominal;
  double gravity_mps2;
  /// Per-trial cache shared by the methods of the trial (a bound is computed once per trial).
  std::map<std::string, std::optional<Eigen::MatrixXd>>& cache;
};

/// What a family gives one estimate: per parameter (Estimate::names order) its truth (NaN where
/// it has none) and the Cramér–Rao bound covariance of exactly that set, same order (nullopt:
/// no bound holds; a NaN diagonal entry: none for that parameter).
struct TruthAndBound {
  Eigen::VectorXd truth;
  std::optional<Eigen::MatrixXd> bound;
};

/// A family of estimands.
struct TruthFamily {
  std::string name;
  /// Does this family own the estimate (by method name and/or parameter names)?
  std::function<bool(const std::string& method, const calib::Estimate&)> claims;
  /// known_pose_bound: Estimator::bound_with_known_poses(…) of the method.
  std::function<TruthAndBound(const std::string& method, const calib::Estimate&, bool known_pose_bound,
                              const TruthContext&)>
      evaluate;
  /// For a method the family owns by its name: the terms beyond white noise and the linear model
  /// that its bound models (CrlbTerm bits, engine/crlb.hpp); nullopt for any other method. Unset:
  /// the family owns no method by name (it claims by parameter names).
  std::function<std::optional<unsigned>(const std::string& method, const Scenario& scenario)> models;
};

/// The families, in claim order.
const std::vector<TruthFamily>& truth_families();

/// The first family that claims the estimate, or nullptr.
const TruthFamily* family_for(const std::string& method, const calib::Estimate& estimate);

/// Why the bound of the method's family is not a bound for the scenario's sensor (empty: it is):
/// the sensor's terms outside what that family models with the scenario's calibration options
/// (the linear family when none owns the name).
std::vector<std::string> method_caveats(const std::string& method, const Scenario& scenario);

/// True when names are the intrinsic set's (gain0.., angle_xy, ...), false for the 12-parameter set.
bool is_intrinsic_set(const std::vector<std::string>& names);

}  // namespace accelbench::study
