#include "accelbench/model/inverse.hpp"

#include <Eigen/LU>
#include <cmath>
#include <sstream>

namespace accelbench::model {

std::vector<Vec3> corrected_specific_force(const LinearCalibration& c, const std::vector<Vec3>& y_mps2) {
  const Mat3 M_inv = c.M.inverse();
  std::vector<Vec3> f(y_mps2.size());
  for (std::size_t k = 0; k < y_mps2.size(); ++k) f[k].noalias() = M_inv * (y_mps2[k] - c.b_mps2);
  return f;
}

InverseModel::InverseModel(const Deterministic& d, int max_newton_steps)
    : model_(d), d_(d), M_inv_(model_.M().inverse()), max_steps_(max_newton_steps) {}

Vec3 InverseModel::specific_force(const Vec3& y, double theta_c, const Vec3& omega_B,
                                  const Vec3& alpha_B) const {
  const double dtheta = theta_c - d_.theta0_c;
  // Linear start: remove bias and temperature bias, undo M.
  Vec3 f = M_inv_ * (y - model_.K0() - d_.TB_mps2_per_K * dtheta);
  if (model_.is_linear()) return f;
  for (int step = 0; step < max_steps_; ++step) {
    const Vec3 r = model_.output<double>(f, omega_B, alpha_B, theta_c) - y;
    const Mat3 J = jacobian(f, theta_c, omega_B, alpha_B);
    const Vec3 delta = J.lu().solve(r);
    f -= delta;
    if (!(delta.norm() > 1e-15 * (1.0 + f.norm()))) return f;  // converged (or exactly zero step)
  }
  // One last check: accept if the residual is at rounding level.
  const Vec3 r = model_.output<double>(f, omega_B, alpha_B, theta_c) - y;
  if (r.norm() <= 1e-12 * (1.0 + y.norm())) return f;
  std::ostringstream os;
  os << "inverse of the sensor model did not converge for reading y = (" << y.transpose()
     << ") m/s²: residual " << r.norm() << " after " << max_steps_
     << " Newton steps; expected a reading inside the range where the nonlinear terms are invertible";
  throw Error(os.str());
}

Mat3 InverseModel::jacobian(const Vec3& f_B, double theta_c, const Vec3& omega_B, const Vec3& alpha_B) const {
  const double dtheta = theta_c - d_.theta0_c;
  Vec3 u;
  model_.output<double>(f_B, omega_B, alpha_B, theta_c, &u);
  Mat3 dx_du = Mat3::Identity();
  Vec3 dy_dx;
  for (int i = 0; i < 3; ++i) {
    const int p = (i + 1) % 3, o = (i + 2) % 3;
    dx_du(i, i) = 1 + 2 * d_.K2_per_mps2(i) * u(i) + 3 * d_.K3_per_mps2sq(i) * u(i) * u(i) +
                  d_.Kip_per_mps2(i) * u(p) + d_.Kio_per_mps2(i) * u(o);
    dx_du(i, p) = d_.Kip_per_mps2(i) * u(i);
    dx_du(i, o) = d_.Kio_per_mps2(i) * u(i);
    const double sgn = u(i) > 0 ? 1.0 : (u(i) < 0 ? -1.0 : 0.0);
    dy_dx(i) = model_.K1()(i) * (1 + d_.dK1_asym(i) * sgn + d_.TSF_per_K(i) * dtheta);
  }
  return dy_dx.asDiagonal() * dx_du * model_.TC();
}

std::vector<Vec3> InverseModel::specific_force(const Readings& r) const {
  std::vector<Vec3> f(r.size());
  const bool has_t = r.temperature_c.size() == r.size();
  for (std::size_t k = 0; k < r.size(); ++k)
    f[k] = specific_force(r.y_mps2[k], has_t ? r.temperature_c[k] : d_.theta0_c);
  return f;
}

Vec3 gravity_direction(const Vec3& f_B) { return f_B / f_B.norm(); }

Tilt tilt_of(const Vec3& f_B) {
  const double n = f_B.norm();
  if (!(n > 0.0) || !std::isfinite(n))
    throw Error("tilt: specific force of zero or non-finite magnitude has no direction");
  const Vec3 g = gravity_direction(f_B);
  return {std::atan2(g.y(), g.z()), std::atan2(-g.x(), std::hypot(g.y(), g.z())), g};
}

double tilt_error_rad(const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

}  // namespace accelbench::model
