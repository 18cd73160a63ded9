#pragma once
// The orientation-free model's Jacobian of one interval mean (crlb.hpp): shared by the white
// and the whole-noise bounds.
#include <Eigen/Core>

#include "accelbench/model/linear.hpp"

namespace accelbench::study::detail {

/// m_k = diag(k) T(angles) v_k + b at the truth; the columns of one interval's 3×11 Jacobian
/// are the 9 intrinsic parameters (gain0..2, the three angles, b0..b2) and the two tangent
/// directions of v_k.
class OrientationFreeJacobian {
 public:
  explicit OrientationFreeJacobian(const model::LinearCalibration& truth);
  /// false when the interval's direction is undefined (zero specific force).
  bool of(const Vec3& f_B_mps2, Eigen::Matrix<double, 3, 11>* J) const;

 private:
  model::LinearCalibration truth_;
  Vec3 k_;
  Mat3 T_, KT_, KT_inv_;
  Mat3 dT_[3];
};

}  // namespace accelbench::study::detail
