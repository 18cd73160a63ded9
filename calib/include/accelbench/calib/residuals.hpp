#pragma once
// The residual functors of the interval-mean fits (templated for Ceres's automatic
// differentiation; Ceres itself stays private to calib/src). A pose k gives the mean m_k of its
// interval with per-axis weights w_k = n_k / sd_k² (the inverse variance of the mean under white
// noise), so every residual is in units of the noise sd of the mean:
//
//   TriangularMeanResidual   r = √w ∘ (m − (g U u + b)),  U upper triangular (U00 U01 U02 U11 U12 U22)
//                            orientation-free: u ∈ S² unknown; rung bias_gain holds U01 U02 U12 at 0
//   LinearMeanResidual       r = √w ∘ (m − (g M u + b)),  M full, row-major (known or refined u)
//   DirectionPrior           r = (u − u_nom) / σ          (the radial part is second order on S²)
//
// mean_jacobians gives the analytic derivatives the diagnostics use (tested against these
// functors by automatic and numerical differentiation).
#include <Eigen/Core>

#include "accelbench/model/types.hpp"

namespace accelbench::calib {

struct TriangularMeanResidual {
  TriangularMeanResidual(const Vec3& m, const Vec3& sqrt_w, double g) : m_(m), sqrt_w_(sqrt_w), g_(g) {}
  template <typename T>
  bool operator()(const T* U, const T* b, const T* u, T* r) const {
    const T p0 = U[0] * u[0] + U[1] * u[1] + U[2] * u[2];
    const T p1 = U[3] * u[1] + U[4] * u[2];
    const T p2 = U[5] * u[2];
    r[0] = sqrt_w_(0) * (m_(0) - (g_ * p0 + b[0]));
    r[1] = sqrt_w_(1) * (m_(1) - (g_ * p1 + b[1]));
    r[2] = sqrt_w_(2) * (m_(2) - (g_ * p2 + b[2]));
    return true;
  }
  Vec3 m_, sqrt_w_;
  double g_;
};

struct LinearMeanResidual {
  LinearMeanResidual(const Vec3& m, const Vec3& sqrt_w, double g) : m_(m), sqrt_w_(sqrt_w), g_(g) {}
  template <typename T>
  bool operator()(const T* M, const T* b, const T* u, T* r) const {
    for (int i = 0; i < 3; ++i)
      r[i] =
          sqrt_w_(i) * (m_(i) - (g_ * (M[3 * i] * u[0] + M[3 * i + 1] * u[1] + M[3 * i + 2] * u[2]) + b[i]));
    return true;
  }
  Vec3 m_, sqrt_w_;
  double g_;
};

struct DirectionPrior {
  DirectionPrior(const Vec3& u_nom, double inv_sd) : u_nom_(u_nom), inv_sd_(inv_sd) {}
  template <typename T>
  bool operator()(const T* u, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = inv_sd_ * (u[i] - u_nom_(i));
    return true;
  }
  Vec3 u_nom_;
  double inv_sd_;
};

/// Derivatives of the whitened prediction p = √w ∘ (g M u + b) (so the residual's are −these):
/// dp/dM (3×9, row-major M), dp/db (3×3) and dp/du (3×3, ambient; times a tangent basis B(u)
/// for the 2 directions on S²).
struct MeanJacobians {
  Eigen::Matrix<double, 3, 9> dM;
  Mat3 db;
  Mat3 du;
};
inline MeanJacobians mean_jacobians(const Mat3& M, const Vec3& u, const Vec3& sqrt_w, double g) {
  MeanJacobians j;
  j.dM.setZero();
  for (int i = 0; i < 3; ++i) j.dM.block<1, 3>(i, 3 * i) = sqrt_w(i) * g * u.transpose();
  j.db = sqrt_w.asDiagonal();
  j.du = sqrt_w.asDiagonal() * (g * M);
  return j;
}

}  // namespace accelbench::calib
