// Checking a calibration: leave-one-pose-out by re-fitting, and the verdict.
#include <Eigen/Dense>
#include <cmath>

#include "accelbench/calib/diagnostics.hpp"
#include "accelbench/calib/faces.hpp"
#include "accelbench/calib/parameters.hpp"
#include "common.hpp"
#include "free_fit.hpp"

namespace accelbench::calib {

using detail::fmt;
using detail::join;

namespace {

// √w per axis of a pose (1/σ̂ when it carries no noise information).
Vec3 sqrt_weight(const PoseObservation& p, double sigma_fallback) {
  if (p.samples >= 1.0 && (p.sd_mps2.array() > 0.0).all())
    return (p.samples / p.sd_mps2.array().square()).sqrt();
  return Vec3::Constant(sigma_fallback > 0.0 ? 1.0 / sigma_fallback : 1.0);
}

// The direction on S² that best explains m under the calibration (Gauss–Newton on the sphere).
Vec3 fit_direction(const model::LinearCalibration& c, const Vec3& m, const Vec3& sw, double g) {
  Vec3 u = c.M.lu().solve(m - c.b_mps2);
  u = u.norm() > 0.0 ? Vec3(u.normalized()) : Vec3::UnitZ();
  for (int it = 0; it < 20; ++it) {
    const Eigen::Matrix<double, 3, 2> B = detail::tangent_basis(u);
    const Vec3 r = sw.cwiseProduct(m - c.forward(g * u));
    const Eigen::Matrix<double, 3, 2> J = -(sw.asDiagonal() * (g * c.M) * B);
    const Eigen::Vector2d step = -(J.transpose() * J).ldlt().solve(J.transpose() * r);
    u = (u + B * step).normalized();
    if (step.norm() < 1e-15) break;
  }
  return u;
}

// The method a check re-fits: the ladder re-fits its selected rung, so that every left-out fit
// is the same model.
std::string refit_method(const Estimate& e, const std::string& method) {
  return e.model_selection ? e.model_selection->selected_method : method;
}

// Fitted (or known) direction of each pose under the estimate.
std::vector<Vec3> pose_directions(const Estimate& e, const CalibInput& in) {
  std::vector<Vec3> u;
  for (const auto& p : in.poses) {
    if (p.up_B && needs_known_poses(e.method)) {
      u.push_back(*p.up_B);
    } else if (e.linear) {
      u.push_back(
          fit_direction(*e.linear, p.mean_mps2, sqrt_weight(p, e.residual_rms_mps2), in.gravity_mps2));
    }
  }
  return u;
}

}  // namespace

LeaveOneOut leave_one_pose_out(const std::string& method, const CalibInput& in) {
  LeaveOneOut out;
  double ss = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < in.poses.size(); ++k) {
    PosePrediction pp;
    pp.pose = k;
    CalibInput sub = detail::without_poses(in, {k});
    sub.exclude_flagged = false;
    try {
      const Estimate e = estimate(method, sub);
      if (!e.linear) throw Error(method + " has no triad model to predict a pose with");
      const PoseObservation& p = in.poses[k];
      const Vec3 sw = sqrt_weight(p, e.residual_rms_mps2);
      Vec3 u;
      if (needs_known_poses(method)) {
        if (!p.up_B) throw Error("pose " + std::to_string(k) + " has no up_B");
        u = *p.up_B;
      } else {
        u = fit_direction(*e.linear, p.mean_mps2, sw, in.gravity_mps2);
      }
      pp.error_sigma = sw.cwiseProduct(p.mean_mps2 - e.linear->forward(in.gravity_mps2 * u));
      pp.error_norm_sigma = pp.error_sigma.norm();
      ss += pp.error_norm_sigma * pp.error_norm_sigma;
      ++n;
    } catch (const Error& err) {
      pp.determined = false;
      pp.reason = err.what();
      ++out.undetermined;
    }
    out.poses.push_back(pp);
  }
  out.rms_sigma = n > 0 ? std::sqrt(ss / static_cast<double>(n)) : 0.0;
  return out;
}

Verdict verdict(const Estimate& e, const CalibInput& in, const VerdictTargets& targets) {
  Verdict v;
  const FitDiagnostics& D = e.diagnostics;
  // Only a fit with residual freedom and known noise can be tested against the noise floor.
  v.consistent_with_noise = std::isfinite(e.chi2_per_dof) && !e.misfit && D.flagged.empty();
  // Directions seen, in the sensor frame (the triad's own for orientation-free fits).
  const std::vector<Vec3> u = pose_directions(e, in);
  for (const Vec3& f : six_faces()) {
    bool near = false;
    for (const Vec3& x : u) near = near || x.dot(f) > std::cos(30.0 * units::kDegToRad);
    if (!near) v.missing_faces.push_back(face_name(f));
  }
  {
    // Largest empty cap: the grid point furthest from every direction (a 2,000-point Fibonacci grid
    // resolves it to ~2.5°).
    const int N = 2000;
    const double ga = units::kPi * (3.0 - std::sqrt(5.0));
    double worst = 0.0;
    for (int j = 0; j < N && !u.empty(); ++j) {
      const double z = 1.0 - 2.0 * (j + 0.5) / N, r = std::sqrt(1 - z * z);
      const Vec3 q(r * std::cos(ga * j), r * std::sin(ga * j), z);
      double best = -1.0;
      for (const Vec3& x : u) best = std::max(best, x.dot(q));
      worst = std::max(worst, std::acos(std::clamp(best, -1.0, 1.0)));
    }
    v.largest_gap_deg = worst * units::kRadToDeg;
  }
  // The worst parameter against its target, by the primary and by the white SE.
  const Eigen::VectorXd se_primary = e.covariance.rows() > 0 ? e.primary_std_errors() : Eigen::VectorXd();
  const Eigen::VectorXd se_white = e.covariance.rows() > 0 ? e.std_errors() : Eigen::VectorXd();
  Vec3 gain = Vec3::Ones();
  if (e.linear)
    for (int i = 0; i < 3; ++i) gain(i) = e.linear->M.row(i).norm();
  double worst_white = 0.0;
  for (std::size_t j = 0; j < e.names.size() && se_primary.size() > 0; ++j) {
    const std::string& name = e.names[j];
    const std::string group = parameter_group(name);
    const int axis =
        std::isdigit(static_cast<unsigned char>(name[name.size() > 1 ? 1 : 0])) ? name[1] - '0' : -1;
    const double gi = axis >= 0 && axis < 3 ? gain(axis) : 1.0;
    const int last = name.back() - '0';
    double target = 0.0;
    if (group == "bias")
      target = targets.bias_mps2 * gain(last >= 0 && last < 3 ? last : 0);
    else if (group == "gain")
      target = targets.gain * gain(last >= 0 && last < 3 ? last : 0);
    else if (group == "scale")
      target = targets.gain * gi;
    else if (group == "misalignment")
      target = targets.angle_rad * gi;
    else if (group == "angle")
      target = targets.angle_rad;
    if (!(target > 0.0)) continue;
    const auto jj = static_cast<Eigen::Index>(j);
    const double rp = se_primary(jj) / target, rw = se_white(jj) / target;
    if (rp > v.worst_ratio) {
      v.worst_ratio = rp;
      v.worst_parameter = name;
    }
    worst_white = std::max(worst_white, rw);
  }
  bool rests = false;
  std::vector<std::string> resting;
  for (const auto& inf : D.influential)
    if (inf.undetermined_without || inf.se_ratio > kInfluenceSeRatio) {
      rests = true;
      resting.push_back(inf.parameter + " on pose " + std::to_string(inf.pose));
    }
  if (e.misfit)
    v.limited_by = "misfit";
  else if (D.ill_conditioned || rests)
    v.limited_by = "geometry";
  else
    v.limited_by = "noise";
  // Dwell: the white-noise SE falls as 1/√n, so n' = n (SE/target)² per interval.
  double dwell = 0.0;
  std::size_t nd = 0;
  for (const auto& s : in.intervals)
    if (s.end_ns > s.start_ns) {
      dwell += units::ns_to_s(s.end_ns - s.start_ns);
      ++nd;
    }
  v.current_dwell_s = nd > 0 ? dwell / static_cast<double>(nd) : 0.0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  v.dwell_factor = v.limited_by == "noise" && worst_white > 0.0 ? worst_white * worst_white : nan;
  v.dwell_s =
      std::isfinite(v.dwell_factor) && v.current_dwell_s > 0.0 ? v.current_dwell_s * v.dwell_factor : nan;

  std::string t;
  if (v.consistent_with_noise) {
    t = "Consistent with the noise floor";
    if (std::isfinite(e.chi2_per_dof))
      t += " (chi2/dof = " + fmt(e.chi2_per_dof) + ", p = " + fmt(e.chi2_p_value) + ")";
    t += ". ";
  } else if (e.misfit) {
    t = "Not consistent with the noise floor: chi2/dof = " + fmt(e.chi2_per_dof) +
        " (p = " + fmt(e.chi2_p_value) + "); the quoted errors are scaled by " +
        fmt(std::sqrt(e.chi2_per_dof)) + ". ";
  } else if (!D.flagged.empty()) {
    t = "Interval(s) flagged as disturbed: " + std::to_string(D.flagged.size()) + ". ";
  } else {
    t = "Not tested against the noise floor: " +
        std::string(e.dof <= 0 ? "as many parameters as equations, so the fit is exact and nothing checks it"
                               : "no noise information (the residuals set the noise)") +
        "; record more directions or repeat poses. ";
  }
  if (!v.worst_parameter.empty())
    t += "Worst parameter against its target: " + v.worst_parameter + " (SE " + fmt(v.worst_ratio) +
         "x the target). ";
  if (v.limited_by == "misfit") {
    t += "Limited by the misfit: more dwell will not help; ";
    std::string causes = "check the poses and the model";
    for (const auto& n : D.notes)
      if (n.rfind("likely causes", 0) == 0) causes = n;
    t += causes;
    t += ". ";
  } else if (v.limited_by == "geometry") {
    t += "Limited by the geometry: more directions, not more time";
    if (!resting.empty()) t += " (" + join(resting) + " rests on one pose)";
    if (D.ill_conditioned) t += " (ill-conditioned, condition number " + fmt(D.condition_number) + ")";
    t += ". ";
  } else if (std::isfinite(v.dwell_factor)) {
    if (v.dwell_factor > 1.0) {
      t += "Limited by the noise: " + fmt(v.dwell_factor) + "x the dwell per interval";
      if (std::isfinite(v.dwell_s))
        t += " (" + fmt(v.dwell_s) + " s instead of " + fmt(v.current_dwell_s) + " s)";
      t += " brings every parameter to its target. ";
    } else {
      t += "Every parameter meets its target; the dwell could be " + fmt(v.dwell_factor) + "x as long";
      // Detection, not the noise, sets the shortest dwell: a window, two trims and the minimum
      // interval of the default detector are about 1.5 s, so advise no less than 2 s.
      if (std::isfinite(v.dwell_s))
        t += v.dwell_s >= kMinAdvisedDwell_s ? " (" + fmt(v.dwell_s) + " s)"
                                             : " (the noise allows " + fmt(v.dwell_s) +
                                                   " s, but finding the static intervals needs about " +
                                                   fmt(kMinAdvisedDwell_s) + " s per pose)";
      t += ". ";
    }
  }
  if (!v.missing_faces.empty()) t += "Faces without a pose within 30 deg: " + join(v.missing_faces) + ". ";
  t += "Largest empty cap among the directions: " + fmt(v.largest_gap_deg) + " deg.";
  v.text = t;
  return v;
}

CalibrationCheck check_calibration(const std::string& method, const CalibInput& in,
                                   const VerdictTargets& targets) {
  CalibrationCheck c;
  c.estimate = estimate(method, in);
  CalibInput used = in;
  if (!c.estimate.diagnostics.excluded_poses.empty())
    used = detail::without_poses(in, c.estimate.diagnostics.excluded_poses);
  used.exclude_flagged = false;
  c.loo = leave_one_pose_out(refit_method(c.estimate, method), used);
  c.verdict = verdict(c.estimate, used, targets);
  c.verdict.text += " Leave-one-pose-out: rms prediction error " + fmt(c.loo.rms_sigma) + " sigma over " +
                    std::to_string(c.loo.poses.size() - c.loo.undetermined) + " poses";
  if (c.loo.undetermined > 0)
    c.verdict.text +=
        ", " + std::to_string(c.loo.undetermined) + " pose(s) whose removal leaves the model undetermined";
  c.verdict.text += ".";
  return c;
}

}  // namespace accelbench::calib
