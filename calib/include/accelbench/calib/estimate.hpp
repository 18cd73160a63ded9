#pragma once
// The result of one estimator: named parameters, their covariance, and what could not be known.
#include <Eigen/Core>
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
  double condition_number = 0.0;          ///< of the (scaled) information matrix
};

/// A derived parameter set with its propagated covariance (e.g. the intrinsic 9 of a 12-parameter
/// fit, through the Jacobian of model::intrinsic_of).
struct ParameterBlock {
  std::vector<std::string> names;
  Eigen::VectorXd values;
  Eigen::MatrixXd covariance;
  Eigen::VectorXd std_errors() const { return covariance.diagonal().cwiseSqrt(); }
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

  Eigen::VectorXd std_errors() const { return covariance.diagonal().cwiseSqrt(); }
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
