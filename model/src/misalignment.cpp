#include "accelbench/model/misalignment.hpp"

#include <Eigen/LU>
#include <cmath>
#include <string>

#include "accelbench/model/text.hpp"

namespace accelbench::model {
namespace {

void require_proper(const Mat3& M, const char* what) {
  const double d = M.determinant();
  double hadamard = 1.0;
  for (int r = 0; r < 3; ++r) hadamard *= M.row(r).norm();
  if (!std::isfinite(d) || !(std::abs(d) > 1e-12 * hadamard))
    throw Error(std::string(what) + ": matrix M is singular or not finite (det " + num(d) +
                "); expected a non-singular M");
  if (d < 0)
    throw Error(
        std::string(what) + ": matrix M has det " + num(d) +
        " < 0 (left-handed axes); expected a right-handed triad (det M > 0) for a decomposition into a"
        " rotation");
}

// Modified Gram–Schmidt on the rows of M in the given order; returns the orthonormal rows
// (as a rotation) and fills the triangular factor G with M = G R.
Mat3 gram_schmidt_rows(const Mat3& M, const int order[3], Mat3& G) {
  Mat3 R = Mat3::Zero();
  G.setZero();
  for (int a = 0; a < 3; ++a) {
    const int i = order[a];
    Vec3 v = M.row(i).transpose();
    for (int b = 0; b < a; ++b) {
      const int j = order[b];
      const Vec3 rj = R.row(j).transpose();
      G(i, j) = rj.dot(v);
      v -= G(i, j) * rj;
    }
    G(i, i) = v.norm();
    R.row(i) = (v / G(i, i)).transpose();
  }
  return R;
}

}  // namespace

Mat3 ImuTkForm::T() const {
  Mat3 t;
  t << 1, -mis_yz, mis_zy, 0, 1, -mis_zx, 0, 0, 1;
  return t;
}

Mat3 total_matrix(const Deterministic& d) { return linear_part(d).M; }

void set_total_matrix(Deterministic& d, const Mat3& M) {
  d.M_dev = M - Mat3::Identity();
  d.C_SB_rotvec_rad.setZero();
}

AxisAngles axis_angles_of(const Mat3& M) {
  AxisAngles a;
  for (int i = 0; i < 3; ++i) a.gain(i) = M.row(i).norm();
  // tan θ_ij = M_ij / M_ii: the direction's projection on the (e_i, e_j) plane.
  a.xy_rad = std::atan2(M(0, 1), M(0, 0));
  a.xz_rad = std::atan2(M(0, 2), M(0, 0));
  a.yx_rad = std::atan2(M(1, 0), M(1, 1));
  a.yz_rad = std::atan2(M(1, 2), M(1, 1));
  a.zx_rad = std::atan2(M(2, 0), M(2, 2));
  a.zy_rad = std::atan2(M(2, 1), M(2, 2));
  return a;
}

Mat3 matrix_of(const AxisAngles& a) {
  const Vec3 t[3] = {Vec3(1, std::tan(a.xy_rad), std::tan(a.xz_rad)),
                     Vec3(std::tan(a.yx_rad), 1, std::tan(a.yz_rad)),
                     Vec3(std::tan(a.zx_rad), std::tan(a.zy_rad), 1)};
  Mat3 M;
  // k_i · (t_i / ‖t_i‖) in this order: the scenario outputs were recorded with this rounding.
  for (int i = 0; i < 3; ++i) M.row(i) = a.gain(i) * t[i].normalized().transpose();
  return M;
}

Mat3 M_dev_from_angles(const Vec3& scale, const AngleVector& angles_rad) {
  AxisAngles a;
  a.gain = Vec3::Ones() + scale;
  a.xy_rad = angles_rad(0), a.xz_rad = angles_rad(1);
  a.yx_rad = angles_rad(2), a.yz_rad = angles_rad(3);
  a.zx_rad = angles_rad(4), a.zy_rad = angles_rad(5);
  return matrix_of(a) - Mat3::Identity();
}

void angles_from_M_dev(const Mat3& M_dev, Vec3& scale, AngleVector& angles_rad) {
  const AxisAngles a = axis_angles_of(Mat3::Identity() + M_dev);
  scale = a.gain - Vec3::Ones();
  angles_rad << a.xy_rad, a.xz_rad, a.yx_rad, a.yz_rad, a.zx_rad, a.zy_rad;
}

Mat3 matrix_of_matlab_percent(const Mat3& P_pct) { return P_pct / 100.0; }
Mat3 matlab_percent_of(const Mat3& M) { return 100.0 * M; }

ImuTkForm imu_tk_of(const Mat3& M) {
  require_proper(M, "imu_tk decomposition");
  // M = U R with U upper-triangular: orthonormalise the rows from the last one up.
  const int order[3] = {2, 1, 0};
  Mat3 U;
  const Mat3 R = gram_schmidt_rows(M, order, U);
  // U = K⁻¹ T⁻¹ with T unit upper-triangular: K = diag(1/U_ii), T = (K U)⁻¹.
  ImuTkForm f;
  for (int i = 0; i < 3; ++i) f.scale(i) = 1.0 / U(i, i);
  const Mat3 T = (f.scale.asDiagonal() * U).inverse();
  f.mis_yz = -T(0, 1);
  f.mis_zy = T(0, 2);
  f.mis_zx = -T(1, 2);
  f.R_CB = R;
  return f;
}

Mat3 matrix_of(const ImuTkForm& f) { return (f.T() * f.K()).inverse() * f.R_CB; }

KalibrForm kalibr_of(const Mat3& M) {
  require_proper(M, "Kalibr decomposition");
  // M = L R with L lower-triangular: orthonormalise the rows from the first one down.
  const int order[3] = {0, 1, 2};
  KalibrForm f;
  f.C_i_b = gram_schmidt_rows(M, order, f.M_k);
  return f;
}

Mat3 matrix_of(const KalibrForm& f) { return f.M_k * f.C_i_b; }

void set_misalignment(Deterministic& d, const AxisAngles& a) { set_total_matrix(d, matrix_of(a)); }

void set_misalignment(Deterministic& d, const ImuTkForm& f) {
  d.M_dev = (f.T() * f.K()).inverse() - Mat3::Identity();
  d.C_SB_rotvec_rad = rotvec_from_rotation(f.R_CB);
}

void set_misalignment(Deterministic& d, const KalibrForm& f) {
  d.M_dev = f.M_k - Mat3::Identity();
  d.C_SB_rotvec_rad = rotvec_from_rotation(f.C_i_b);
}

}  // namespace accelbench::model
