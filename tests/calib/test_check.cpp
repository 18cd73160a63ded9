// Checking a calibration: leave-one-pose-out by re-fitting and the verdict with its dwell advice.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/calib/diagnostics.hpp"
#include "synth.hpp"

namespace accelbench::calib {
namespace {

using test::kG;
using ::testing::HasSubstr;

// Exact means (no noise draw) with a known sd and n: the standard errors are then the bound
// itself, and scale exactly as 1/√n.
CalibInput exact_table(const std::vector<Vec3>& dirs, double n, bool with_up) {
  const auto truth = model::linear_part(test::linear_sensor());
  CalibInput in;
  for (const Vec3& u : dirs) {
    PoseObservation p;
    p.mean_mps2 = truth.forward(kG * u.normalized());
    p.sd_mps2 = Vec3::Constant(1e-3 * kG);
    p.samples = n;
    if (with_up) p.up_B = u.normalized();
    in.poses.push_back(p);
  }
  return in;
}

TEST(Verdict, AnExactFitIsNotCalledConsistent) {
  // Six faces for the six parameters of bias + gain: as many equations as unknowns, nothing
  // left to test the fit with, so the verdict must not claim it agrees with the noise.
  const CalibInput in = exact_table(test::six_position(), 200, false);
  const Estimate e = orientation_free_gain(in);
  ASSERT_EQ(e.dof, 0);
  const Verdict v = verdict(e, in, VerdictTargets{});
  EXPECT_FALSE(v.consistent_with_noise);
  EXPECT_THAT(v.text, HasSubstr("Not tested against the noise floor"));
  EXPECT_THAT(v.text, ::testing::Not(HasSubstr("Consistent with the noise floor")));
}

TEST(Verdict, NoiseLimitedDwellAdviceReachesTheTarget) {
  const CalibInput in = exact_table(test::dodecahedron(), 200, true);
  VerdictTargets targets;
  targets.bias_mps2 = 2e-5;  // tighter than 200 samples give: more dwell is needed
  const Estimate e = known_pose(in);
  const Verdict v = verdict(e, in, targets);
  EXPECT_TRUE(v.consistent_with_noise);
  EXPECT_EQ(v.limited_by, "noise");
  ASSERT_GT(v.dwell_factor, 1.0);
  EXPECT_NEAR(v.dwell_factor, v.worst_ratio * v.worst_ratio, 1e-12 * v.dwell_factor);
  EXPECT_TRUE(v.missing_faces.empty());
  EXPECT_LT(v.largest_gap_deg, 45.0);
  EXPECT_THAT(v.text, HasSubstr("Limited by the noise"));
  // With that many more samples per interval the worst parameter meets its target exactly.
  const CalibInput longer = exact_table(test::dodecahedron(), 200 * v.dwell_factor, true);
  const Verdict w = verdict(known_pose(longer), longer, targets);
  EXPECT_NEAR(w.worst_ratio, 1.0, 1e-9);
  EXPECT_NEAR(w.dwell_factor, 1.0, 1e-9);
  EXPECT_EQ(w.worst_parameter, v.worst_parameter);
}

TEST(Verdict, DwellInSecondsFromTheIntervals) {
  test::SynthSpec spec;
  spec.det = test::linear_sensor();
  spec.up_B = test::dodecahedron();
  spec.sigma_mps2 = Vec3::Constant(1e-3 * kG);
  const auto s = test::synthesize(spec);
  CalibInput in;
  in.intervals = detect_static(s.readings, DetectorConfig{});
  in.poses = observations(in.intervals, associate(in.intervals, s.windows), s.windows);
  VerdictTargets targets;
  targets.bias_mps2 = 1e-5;
  const Verdict v = verdict(known_pose(in), in, targets);
  EXPECT_GT(v.current_dwell_s, 3.0);  // 5 s dwells less the trimmed ends
  EXPECT_NEAR(v.dwell_s, v.current_dwell_s * v.dwell_factor, 1e-9 * v.dwell_s);
  EXPECT_THAT(v.text, HasSubstr(" s instead of "));
  // Loose targets: the noise would allow a dwell shorter than detection needs, and the advice
  // never goes below kMinAdvisedDwell_s.
  VerdictTargets loose;
  loose.bias_mps2 = 1.0;
  loose.gain = 1.0;
  loose.angle_rad = 1.0;
  const Verdict l = verdict(known_pose(in), in, loose);
  ASSERT_LT(l.dwell_s, kMinAdvisedDwell_s);
  EXPECT_THAT(l.text, HasSubstr("finding the static intervals needs about 2 s per pose"));
}

TEST(Verdict, GeometryLimitedAsksForDirectionsNotTime) {
  // Six faces once, orientation-free: each gain and bias rests on its two faces.
  const CalibInput in = exact_table(test::six_position(), 500, false);
  const CalibrationCheck c = check_calibration("orientation_free_gain", in);
  EXPECT_EQ(c.verdict.limited_by, "geometry");
  EXPECT_TRUE(std::isnan(c.verdict.dwell_factor));
  EXPECT_THAT(c.verdict.text, HasSubstr("more directions, not more time"));
  // Leaving any face out leaves five directions: nothing to predict it with.
  EXPECT_EQ(c.loo.undetermined, 6u);
  EXPECT_THAT(c.verdict.text, HasSubstr("6 pose(s) whose removal leaves the model undetermined"));
}

TEST(Verdict, MissingFacesAreNamed) {
  // Five faces and two edges: the -z face is never visited.
  std::vector<Vec3> v = {Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitY(),
                         Vec3::UnitZ(), Vec3(1, 0, 1),  Vec3(0, -1, 1)};
  const CalibInput in = exact_table(v, 500, true);
  const Verdict verd = verdict(known_pose(in), in);
  EXPECT_EQ(verd.missing_faces, std::vector<std::string>{"-z"});
  EXPECT_GT(verd.largest_gap_deg, 80.0);  // the whole lower cap around -z
  EXPECT_THAT(verd.text, HasSubstr("Faces without a pose within 30 deg: -z"));
}

TEST(Verdict, MisfitSaysMoreDwellWillNotHelp) {
  const auto lin = model::linear_part(test::linear_sensor());
  const auto model = [&](const Vec3& f) {
    return Vec3(lin.forward(f) + Vec3(1e-4, 0, 0).cwiseProduct(f.cwiseAbs2()));
  };
  const CalibInput in =
      test::noisy_table(model, test::dodecahedron(), Vec3::Constant(1e-3 * kG), 500, 81, 0, true);
  const CalibrationCheck c = check_calibration("known_pose", in);
  EXPECT_FALSE(c.verdict.consistent_with_noise);
  EXPECT_EQ(c.verdict.limited_by, "misfit");
  EXPECT_TRUE(std::isnan(c.verdict.dwell_factor));
  EXPECT_THAT(c.verdict.text, HasSubstr("more dwell will not help"));
  EXPECT_THAT(c.verdict.text, HasSubstr("nonlinearity"));
  // The leave-one-out error is far above the noise too.
  EXPECT_GT(c.loo.rms_sigma, 3.0);
}

TEST(LeaveOneOut, ConsistentFitPredictsAtTheNoiseLevel) {
  // For a consistent known-pose fit E‖e_(k)‖² = tr (I − H_kk)⁻¹ ≥ 3 components' worth; with the
  // dodecahedron (h = 0.6 per pose, 0.2 per component) about 3/0.8 = 3.75, so the rms is near
  // √3.75 ≈ 1.9 σ.
  const auto truth = model::linear_part(test::linear_sensor());
  const CalibInput in = test::noisy_table(truth, test::dodecahedron(), 1e-3 * kG, 500, 82, 0, true);
  const LeaveOneOut loo = leave_one_pose_out("known_pose", in);
  EXPECT_EQ(loo.undetermined, 0u);
  EXPECT_NEAR(loo.rms_sigma, std::sqrt(3.75), 0.6);
  // The ladder is checked on its selected rung, never re-choosing the rung per left-out pose.
  const CalibInput free =
      test::noisy_table(test::orthogonal_sensor(), test::fibonacci(12), 1e-3 * kG, 500, 83, 0, false);
  const CalibrationCheck c = check_calibration("orientation_free_ladder", free);
  EXPECT_EQ(c.estimate.model_selection->selected, "bias_gain");
  EXPECT_EQ(c.loo.poses.size(), 12u);
  EXPECT_EQ(c.loo.undetermined, 0u);
  EXPECT_TRUE(c.verdict.consistent_with_noise);
}

}  // namespace
}  // namespace accelbench::calib
