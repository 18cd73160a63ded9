#include "accelbench/calib/apply.hpp"

#include <Eigen/LU>

namespace accelbench::calib {

const model::LinearCalibration& correction_of(const Estimate& estimate) {
  if (!estimate.linear)
    throw Error("apply: the " + estimate.method +
                " estimate calibrates single axes, not the triad; a full correction comes from known_pose, "
                "pose_refine or orientation_free");
  return *estimate.linear;
}

model::Readings apply(const model::Readings& readings, const model::LinearCalibration& c) {
  const Eigen::FullPivLU<Mat3> lu(c.M);
  if (!lu.isInvertible() || !c.M.allFinite() || !c.b_mps2.allFinite())
    throw Error("apply: the calibration matrix M is singular or not finite; it cannot be inverted");
  model::Readings out = readings;
  out.y_mps2 = model::corrected_specific_force(c, readings.y_mps2);
  return out;
}

model::Readings apply(const model::Readings& readings, const Estimate& estimate) {
  return apply(readings, correction_of(estimate));
}

std::vector<model::Tilt> tilt_per_interval(const std::vector<StaticInterval>& intervals,
                                           const model::LinearCalibration& c) {
  std::vector<model::Tilt> out;
  out.reserve(intervals.size());
  for (const auto& s : intervals) out.push_back(model::tilt_of(c.correct(s.mean_mps2)));
  return out;
}

}  // namespace accelbench::calib
