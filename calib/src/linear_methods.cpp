// Closed-form estimators: two_point, planar_four; the intrinsic map of a linear calibration.
#include <Eigen/Dense>
#include <Eigen/SVD>

#include "common.hpp"

namespace accelbench::calib {

using detail::fmt;
using detail::join;

double Estimate::value(const std::string& name) const {
  const int i = index(name);
  if (i < 0)
    throw Error("estimate " + method + " has no parameter '" + name + "' (it has: " + detail::join(names) +
                ")");
  return values(i);
}

Eigen::Matrix<double, 9, 12> intrinsic_jacobian(const model::LinearCalibration& c) {
  Eigen::Matrix<double, 9, 12> J = Eigen::Matrix<double, 9, 12>::Zero();
  std::array<Vec3, 3> r, rh;
  std::array<double, 3> len{};
  for (int i = 0; i < 3; ++i) {
    r[i] = c.M.row(i).transpose();
    len[i] = r[i].norm();
    rh[i] = r[i] / len[i];
    J.block<1, 3>(i, 3 * i) = rh[i].transpose();  // gain_i = ‖row_i‖
  }
  // θ = angle(a, b): dθ/da = −(b̂ − cosθ â)/(‖a‖ sinθ).
  const int pairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
  for (int p = 0; p < 3; ++p) {
    const int a = pairs[p][0], b = pairs[p][1];
    const double cs = rh[a].dot(rh[b]);
    const double sn = rh[a].cross(rh[b]).norm();
    J.block<1, 3>(3 + p, 3 * a) = (-(rh[b] - cs * rh[a]) / (len[a] * sn)).transpose();
    J.block<1, 3>(3 + p, 3 * b) = (-(rh[a] - cs * rh[b]) / (len[b] * sn)).transpose();
  }
  J.block<3, 3>(6, 9).setIdentity();
  return J;
}

ParameterBlock intrinsic_block(const model::LinearCalibration& c, const Eigen::MatrixXd& linear_covariance) {
  ParameterBlock p;
  const auto& n = model::Intrinsic::names();
  p.names.assign(n.begin(), n.end());
  p.values = model::intrinsic_of(c).vector();
  if (linear_covariance.rows() == 12) {
    const Eigen::Matrix<double, 9, 12> J = intrinsic_jacobian(c);
    p.covariance = J * linear_covariance * J.transpose();
  }
  return p;
}

namespace {

bool along(const Vec3& u, const Vec3& e, double tol_rad) { return u.dot(e) >= std::cos(tol_rad); }

// Variance of one pose's mean on one axis: sd²/n, or NaN when unknown.
double mean_variance(const PoseObservation& p, int axis) {
  if (p.samples >= 1.0 && p.sd_mps2(axis) > 0.0) return p.sd_mps2(axis) * p.sd_mps2(axis) / p.samples;
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

// ---------------------------------------------------------------------------------------------
Estimate two_point(const CalibInput& in) {
  const std::string method = "two_point";
  detail::check_input(method, in, false, 2);
  const double g = in.gravity_mps2;
  int axis = in.axis;
  if (axis < -1 || axis > 2)
    throw Error(method + ": axis = " + std::to_string(axis) + ", expected 0, 1, 2 or -1 (find it)");
  int plus = -1, minus = -1;
  const bool have_up = std::all_of(in.poses.begin(), in.poses.end(),
                                   [](const PoseObservation& p) { return p.up_B.has_value(); });
  if (have_up) {
    for (int a = (axis < 0 ? 0 : axis); a <= (axis < 0 ? 2 : axis) && (plus < 0 || minus < 0); ++a) {
      plus = minus = -1;
      for (std::size_t k = 0; k < in.poses.size(); ++k) {
        if (along(*in.poses[k].up_B, Vec3::Unit(a), in.direction_tolerance_rad) && plus < 0)
          plus = static_cast<int>(k);
        if (along(*in.poses[k].up_B, -Vec3::Unit(a), in.direction_tolerance_rad) && minus < 0)
          minus = static_cast<int>(k);
      }
      if (plus >= 0 && minus >= 0) axis = a;
    }
    if (plus < 0 || minus < 0)
      throw Error(method + ": no pair of poses with up_B = +e and -e along " +
                  (in.axis < 0 ? std::string("any body axis") : "axis " + std::to_string(in.axis)) +
                  ": the flip test needs the axis at +1 g and -1 g");
  } else {
    if (in.poses.size() != 2)
      throw Error(method + ": " + std::to_string(in.poses.size()) +
                  " poses without nominal directions; give exactly the two flip positions or their up_B");
    if (axis < 0) {
      Vec3 d = (in.poses[0].mean_mps2 - in.poses[1].mean_mps2).cwiseAbs();
      d.maxCoeff(&axis);
    }
    plus = in.poses[0].mean_mps2(axis) >= in.poses[1].mean_mps2(axis) ? 0 : 1;
    minus = 1 - plus;
  }
  const double m1 = in.poses[static_cast<std::size_t>(plus)].mean_mps2(axis);
  const double m2 = in.poses[static_cast<std::size_t>(minus)].mean_mps2(axis);
  Estimate e = detail::base_estimate(method, in);
  e.names = {"k", "b"};
  e.values.resize(2);
  e.values << (m1 - m2) / (2.0 * g), (m1 + m2) / 2.0;
  e.dof = 0;
  e.notes.push_back("axis " + std::to_string(axis) +
                    ": k = (m+ - m-)/(2g), b = (m+ + m-)/2 (source paper, case 1)");
  const double v1 = mean_variance(in.poses[static_cast<std::size_t>(plus)], axis);
  const double v2 = mean_variance(in.poses[static_cast<std::size_t>(minus)], axis);
  if (std::isfinite(v1) && std::isfinite(v2) && !in.noise_from_residuals) {
    e.covariance.resize(2, 2);
    e.covariance << (v1 + v2) / (4 * g * g), (v1 - v2) / (4 * g), (v1 - v2) / (4 * g), (v1 + v2) / 4;
  } else {
    e.notes.push_back(
        "covariance unknown: the poses carry no sample count and sd, and two positions leave no residual");
  }
  e.observability.condition_number = 1.0;  // two means, two parameters: always determined
  return e;
}

// ---------------------------------------------------------------------------------------------
Estimate planar_four(const CalibInput& in) {
  const std::string method = "planar_four";
  detail::check_input(method, in, true, 4);
  const double g = in.gravity_mps2;
  // Which axes have both flip poses.
  std::array<std::array<int, 2>, 3> at{};  // [axis][0:+,1:−] → pose index
  for (auto& a : at) a = {-1, -1};
  for (std::size_t k = 0; k < in.poses.size(); ++k)
    for (int a = 0; a < 3; ++a) {
      if (along(*in.poses[k].up_B, Vec3::Unit(a), in.direction_tolerance_rad) && at[a][0] < 0)
        at[a][0] = static_cast<int>(k);
      if (along(*in.poses[k].up_B, -Vec3::Unit(a), in.direction_tolerance_rad) && at[a][1] < 0)
        at[a][1] = static_cast<int>(k);
    }
  std::array<int, 2> ax = in.plane_axes;
  if (ax[0] == ax[1] || ax[0] < 0 || ax[0] > 2 || ax[1] < 0 || ax[1] > 2)
    throw Error(method + ": plane_axes = (" + std::to_string(ax[0]) + ", " + std::to_string(ax[1]) +
                "), expected two different axes in 0..2");
  auto complete = [&](int a) { return at[a][0] >= 0 && at[a][1] >= 0; };
  if (!complete(ax[0]) || !complete(ax[1])) {
    std::vector<int> full;
    for (int a = 0; a < 3; ++a)
      if (complete(a)) full.push_back(a);
    if (full.size() == 2) {
      ax = {full[0], full[1]};
    } else {
      const char* L = "xyz";
      std::vector<std::string> missing;
      for (int a : {ax[0], ax[1]})
        for (int s = 0; s < 2; ++s)
          if (at[a][s] < 0) missing.push_back(std::string(s ? "-" : "+") + L[a]);
      throw Error(method + ": the four positions +/-" + std::string(1, L[ax[0]]) + ", +/-" +
                  std::string(1, L[ax[1]]) + " are needed; missing " + join(missing) +
                  " (k, b, alpha of those axes undetermined)");
    }
  }
  Estimate e = detail::base_estimate(method, in);
  const char* L = "xyz";
  e.values.resize(6);
  e.covariance = Eigen::MatrixXd::Zero(6, 6);
  bool cov_known = !in.noise_from_residuals;
  for (int q = 0; q < 2; ++q) {
    const int i = ax[q], j = ax[1 - q];
    const std::array<int, 4> idx = {at[i][0], at[i][1], at[j][0], at[j][1]};
    Eigen::Vector4d m, var;
    for (int t = 0; t < 4; ++t) {
      m(t) = in.poses[static_cast<std::size_t>(idx[t])].mean_mps2(i);
      var(t) = mean_variance(in.poses[static_cast<std::size_t>(idx[t])], i);
    }
    // Linear map from the four means to (A, B, b).
    Eigen::Matrix<double, 3, 4> L3;
    L3 << 0.5, -0.5, 0, 0, 0, 0, 0.5, -0.5, 0.25, 0.25, 0.25, 0.25;
    const Eigen::Vector3d abb = L3 * m;
    const double A = abb(0), B = abb(1);
    const double k = std::hypot(A, B) / g, alpha = std::atan2(B, A);
    e.values.segment<3>(3 * q) << k, abb(2), alpha;
    e.names.push_back(std::string("k_") + L[i]);
    e.names.push_back(std::string("b_") + L[i]);
    e.names.push_back(std::string("alpha_") + L[i]);
    // d(k, b, alpha)/d(A, B, b).
    const double r2 = A * A + B * B, r = std::sqrt(r2);
    Eigen::Matrix3d D;
    D << A / (r * g), B / (r * g), 0, 0, 0, 1, -B / r2, A / r2, 0;
    if (var.allFinite() && cov_known) {
      e.covariance.block<3, 3>(3 * q, 3 * q) = D * L3 * var.asDiagonal() * L3.transpose() * D.transpose();
    } else {
      // Noise from the single residual freedom: r = m1 + m2 − m3 − m4 has variance 4σ².
      const double res = m(0) + m(1) - m(2) - m(3);
      const double s2 = res * res / 4.0;
      if (!in.noise_from_residuals) cov_known = false;
      e.covariance.block<3, 3>(3 * q, 3 * q) = s2 * D * L3 * L3.transpose() * D.transpose();
    }
  }
  if (!cov_known) {
    e.covariance.resize(0, 0);
    e.notes.push_back(
        "covariance unknown: the poses carry no sample count and sd (set noise_from_residuals)");
  }
  e.dof = 2;
  e.notes.push_back(std::string("axes ") + L[ax[0]] + ", " + L[ax[1]] +
                    ": alpha_i = atan2(B, A) is the tilt of axis i toward the other axis of the plane");
  return e;
}

}  // namespace accelbench::calib
