// Truth family "reduced": two_point, planar_four and ieee1293_tumble, each in its own
// parameterisation (reduced_truth.hpp: the mapping from the trial's sensor and the bound).
#include <regex>

#include "accelbench/study/engine/reduced_truth.hpp"
#include "truth_families.hpp"

namespace accelbench::study {

namespace {

// The nominal poses the estimator was given (those with a detected interval), with the white-noise
// weight and temperature of their interval.
std::vector<ReducedPose> reduced_poses(const TruthContext& ctx) {
  std::vector<ReducedPose> v;
  for (std::size_t p = 0; p < ctx.interval_of_pose.size() && p < ctx.nominal.poses.size(); ++p) {
    const int k = ctx.interval_of_pose[p];
    if (k < 0) continue;
    const TruthInterval& iv = ctx.intervals[static_cast<std::size_t>(k)];
    ReducedPose r;
    r.up_B = ctx.nominal.poses[p].up_B;
    for (int i = 0; i < 3; ++i) r.weight(i) = iv.samples / (iv.sigma_mps2(i) * iv.sigma_mps2(i));
    r.temperature_c = iv.temperature_c;
    v.push_back(r);
  }
  return v;
}

// two_point states its axis in its note "axis N: ..." (the axis it found or was given).
int two_point_axis(const calib::Estimate& e) {
  static const std::regex re("^axis ([0-2])\\b.*");
  for (const auto& note : e.notes) {
    std::smatch m;
    if (std::regex_match(note, m, re)) return std::stoi(m[1].str());
  }
  throw Error("two_point truth: the estimate names no axis (note \"axis N: ...\")");
}

}  // namespace

TruthFamily reduced_family() {
  TruthFamily f;
  f.name = "reduced";
  // The tumble's harmonics carry K2, K3 and the cross-coupling (and the asymmetry with its
  // column); the one- and two-axis fits are linear.
  f.models = [](const std::string& method, const Scenario& sc) -> std::optional<unsigned> {
    if (method == "two_point" || method == "planar_four") return 0u;
    if (method == "ieee1293_tumble")
      return static_cast<unsigned>(kCrlbNonlinear) | (sc.calibration.tumble_asymmetry ? kCrlbAsymmetry : 0u);
    return std::nullopt;
  };
  f.claims = [](const std::string& method, const calib::Estimate&) {
    return method == "two_point" || method == "planar_four" || method == "ieee1293_tumble";
  };
  f.evaluate = [](const std::string& method, const calib::Estimate& e, bool, const TruthContext& ctx) {
    const auto poses = reduced_poses(ctx);
    const auto& det = ctx.truth.params.det;
    const Vec3& on = ctx.truth.turn_on_bias_mps2;
    const double g = ctx.gravity_mps2;
    ReducedTruthBound r;
    if (method == "two_point")
      r = two_point_truth_bound(det, on, poses, two_point_axis(e), g);
    else if (method == "planar_four")
      r = planar_four_truth_bound(det, on, poses, e.names, g);
    else
      r = tumble_truth_bound(det, on, poses, e.names, g);
    return TruthAndBound{r.truth, r.bound};
  };
  return f;
}

}  // namespace accelbench::study
