// Closed-form and linear least-squares estimators: two_point, planar_four, known_pose.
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

// ---------------------------------------------------------------------------------------------
namespace {

// What a set of directions lacks for the 12-parameter affine model.
std::string known_pose_geometry(const std::vector<Vec3>& u, Vec3* normal) {
  Vec3 mean = Vec3::Zero();
  for (const Vec3& x : u) mean += x;
  mean /= static_cast<double>(u.size());
  Eigen::Matrix3Xd C(3, static_cast<Eigen::Index>(u.size()));
  for (std::size_t k = 0; k < u.size(); ++k) C.col(static_cast<Eigen::Index>(k)) = u[k] - mean;
  Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(C, Eigen::ComputeFullU);
  const Eigen::Vector3d s = svd.singularValues();
  const double tol = 1e-6 * std::max(1.0, s(0));
  *normal = svd.matrixU().col(2);
  if (u.size() < 4)
    return "only " + std::to_string(u.size()) + " poses; at least 4 not in one plane are needed";
  if (s(0) <= tol) return "all poses share one direction " + detail::fmt(mean);
  if (s(1) <= tol)
    return "the pose directions lie on one line (along " + detail::fmt(Vec3(svd.matrixU().col(0))) +
           "): only the response along it is seen";
  if (s(2) <= tol)
    return "the pose directions lie in one plane (normal " + detail::fmt(*normal) +
           " in body axes): the response along the normal cannot be told from the bias; add poses out of "
           "that plane";
  return "the poses are nearly degenerate";
}

}  // namespace

Estimate known_pose(const CalibInput& in) {
  const std::string method = "known_pose";
  detail::check_input(method, in, true, 1);
  const double g = in.gravity_mps2;
  const std::size_t K = in.poses.size();
  const std::vector<Vec3> w = detail::weights(method, in);
  std::vector<Vec3> u(K);
  for (std::size_t k = 0; k < K; ++k) u[k] = *in.poses[k].up_B;
  const auto& ln = model::linear_names();
  const std::vector<std::string> names(ln.begin(), ln.end());

  // Observability before solving (the information of the known-direction model).
  const Eigen::Matrix<double, 12, 12> H = detail::linear_information(Mat3::Identity(), u, w, g, false, 0.0);
  Observability obs = detail::observability_of(H, names);
  if (!obs.ok || K < 4) {
    Vec3 normal;
    obs.ok = false;
    if (obs.undetermined.empty()) obs.undetermined = names;
    obs.reason = known_pose_geometry(u, &normal);
    throw Error(method + ": the 12-parameter model is not determined: " + join(obs.undetermined) +
                " undetermined; " + obs.reason);
  }
  if (in.noise_from_residuals && K <= 4)
    throw Error(method + ": noise_from_residuals with " + std::to_string(K) +
                " poses leaves no residual freedom (need at least 5 poses)");

  Estimate e = detail::base_estimate(method, in);
  e.names = names;
  e.values.resize(12);
  e.covariance = Eigen::MatrixXd::Zero(12, 12);
  double rss = 0.0, chi2 = 0.0;
  for (int i = 0; i < 3; ++i) {
    Eigen::MatrixXd A(static_cast<Eigen::Index>(K), 4);
    Eigen::VectorXd y(static_cast<Eigen::Index>(K));
    for (std::size_t k = 0; k < K; ++k) {
      const double sw = std::sqrt(w[k](i));
      const auto r = static_cast<Eigen::Index>(k);
      A.row(r) << sw * g * u[k].transpose(), sw;
      y(r) = sw * in.poses[k].mean_mps2(i);
    }
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
    const Eigen::Vector4d x = qr.solve(y);
    const Eigen::Matrix4d R = qr.matrixQR().topLeftCorner<4, 4>().triangularView<Eigen::Upper>();
    const Eigen::Matrix4d Rinv = R.triangularView<Eigen::Upper>().solve(Eigen::Matrix4d::Identity());
    Eigen::Matrix4d C = Rinv * Rinv.transpose();  // (AᵀA)⁻¹
    const double chi2_i = (A * x - y).squaredNorm();
    chi2 += chi2_i;
    for (std::size_t k = 0; k < K; ++k) {
      const double r = in.poses[k].mean_mps2(i) - (g * u[k].dot(x.head<3>()) + x(3));
      rss += r * r;
    }
    if (in.noise_from_residuals) C *= chi2_i / static_cast<double>(K - 4);
    e.values.segment<3>(3 * i) = x.head<3>();
    e.values(9 + i) = x(3);
    const int idx[4] = {3 * i, 3 * i + 1, 3 * i + 2, 9 + i};
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) e.covariance(idx[a], idx[b]) = C(a, b);
  }
  e.chi2 = chi2;
  e.dof = static_cast<int>(3 * K) - 12;
  e.residual_rms_mps2 = std::sqrt(rss / static_cast<double>(3 * K));
  e.observability = obs;
  e.linear = model::from_vector(e.values);
  e.linear_covariance = e.covariance;
  e.intrinsic = intrinsic_block(*e.linear, e.covariance);
  if (in.noise_from_residuals)
    e.notes.push_back("noise estimated per axis from the residuals (RSS_i / (K - 4))");
  return e;
}

}  // namespace accelbench::calib
