// Known faces from the readings: a six-face procedure recorded in raw counts, in any order and
// with repeats, assigned to its faces and calibrated by known_pose, two_point and planar_four.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/calib/faces.hpp"
#include "synth.hpp"

namespace accelbench::calib {
namespace {

using test::kG;
using ::testing::AllOf;
using ::testing::HasSubstr;

constexpr double kCountsPerMps2 = 415.0;
const Vec3 kOffsetCounts(33012.0, 32950.0, 33101.0);

// The faces ±x, ±y, ±z, each twice, in a shuffled order.
std::vector<Vec3> shuffled_faces() {
  const auto f = test::six_position();
  const int order[12] = {4, 2, 1, 5, 0, 3, 1, 0, 5, 4, 3, 2};  // no face twice in a row
  std::vector<Vec3> v;
  for (int i : order) v.push_back(f[static_cast<std::size_t>(i)]);
  return v;
}

// Readings of the shared (misaligned, biased) sensor in uint16-style counts: 415 counts per
// m/s² with per-axis gain differences, a mid-scale offset, rounded to whole counts.
struct Recording {
  model::Readings readings;
  model::LinearCalibration truth_counts;  // y_counts = M f + b
};

Recording record(const std::vector<Vec3>& up_B, std::uint64_t seed) {
  test::SynthSpec spec;
  spec.det = test::linear_sensor();
  spec.up_B = up_B;
  spec.sigma_mps2 = Vec3::Constant(1e-3 * kG);
  spec.seed = seed;
  const test::Synth s = test::synthesize(spec);
  const Vec3 gain = kCountsPerMps2 * Vec3(1.0, 1.03, 0.97);
  Recording r;
  r.readings = s.readings;
  for (auto& y : r.readings.y_mps2) {
    y = gain.cwiseProduct(y) + kOffsetCounts;
    for (int i = 0; i < 3; ++i) y(i) = std::round(y(i));
  }
  const model::LinearCalibration si = model::linear_part(spec.det);
  r.truth_counts.M = gain.asDiagonal() * si.M;
  r.truth_counts.b_mps2 = gain.cwiseProduct(si.b_mps2) + kOffsetCounts;
  return r;
}

TEST(Faces, ShuffledRepeatsInRawCountsAssignAndCalibrate) {
  const auto up = shuffled_faces();
  const Recording rec = record(up, 51);
  const auto intervals = detect_static(rec.readings, DetectorConfig{});
  ASSERT_EQ(intervals.size(), up.size());
  const FaceAssignment a = assign_faces(intervals);
  const auto faces = six_faces();
  ASSERT_EQ(a.face_of_interval.size(), up.size());
  for (std::size_t k = 0; k < up.size(); ++k) {
    ASSERT_GE(a.face_of_interval[k], 0);
    EXPECT_EQ(faces[static_cast<std::size_t>(a.face_of_interval[k])], up[k]) << "interval " << k;
    EXPECT_LT(a.angle_rad[k], 3 * units::kDegToRad);  // the sensor's own misalignment, ~1°
  }
  EXPECT_EQ(a.count, (std::vector<std::size_t>(6, 2)));
  EXPECT_TRUE(a.missing.empty());
  EXPECT_THAT(a.summary, HasSubstr("12 intervals on 6 faces"));
  // The frame found: zero-g reading and 1 g response per axis, near the truth.
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(a.centre(i), rec.truth_counts.b_mps2(i), 0.02 * kCountsPerMps2 * kG);

  // known_pose: 12 parameters from the six faces, in counts, within 4 SE of the truth (12
  // parameters: a false alarm below 1e-3).
  CalibInput in;
  in.intervals = intervals;
  in.poses = a.poses;
  const Estimate e = known_pose(in);
  const Eigen::VectorXd truth = model::to_vector(rec.truth_counts), se = e.std_errors();
  for (int j = 0; j < 12; ++j) EXPECT_LE(std::abs(e.values(j) - truth(j)), 4 * se(j)) << e.names[j];
  EXPECT_FALSE(e.misfit) << e.chi2_per_dof;

  // two_point and planar_four on the same assignment (the first of each face; and all repeats
  // pooled).
  EXPECT_TRUE(supports("two_point", in));
  EXPECT_TRUE(supports("planar_four", in));
  const Estimate tp = two_point(in);
  EXPECT_NEAR(tp.value("b"), rec.truth_counts.b_mps2(0), 5 * tp.std_errors()(1));
  CalibInput merged = in;
  merged.poses = merge_repeats(a);
  ASSERT_EQ(merged.poses.size(), 6u);
  EXPECT_EQ(merged.poses[0].samples, a.poses[4].samples + a.poses[7].samples);  // +x: intervals 4 and 7
  const Estimate pf = planar_four(merged);
  EXPECT_NEAR(pf.value("b_z"), rec.truth_counts.b_mps2(2), 5 * pf.std_errors()(4));
  EXPECT_NEAR(pf.value("k_x"), std::hypot(rec.truth_counts.M(0, 0), rec.truth_counts.M(0, 2)),
              5 * pf.std_errors()(0));
}

TEST(Faces, AMissingFaceDoesNotBiasTheFrame) {
  // Without -z the midrange of z would sit half a g off; the per-axis refit uses the four
  // faces perpendicular to z instead.
  std::vector<Vec3> up = {Vec3::UnitZ(),  Vec3::UnitX(), -Vec3::UnitY(),
                          -Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
  const auto truth = model::linear_part(test::linear_sensor());
  const CalibInput t =
      test::transformed(test::noisy_table(truth, up, 1e-3 * kG, 500, 52, 0, false), 415.0, kOffsetCounts);
  const FaceAssignment a = assign_faces(t.poses);
  EXPECT_EQ(a.missing, std::vector<std::string>{"-z"});
  for (std::size_t k = 0; k < up.size(); ++k) EXPECT_EQ(*a.poses[k].up_B, up[k]);
  EXPECT_NEAR(a.centre(2), 415.0 * truth.b_mps2(2) + kOffsetCounts(2), 0.02 * 415.0 * kG);
}

TEST(Faces, AnIntervalFarFromEveryFaceIsRefusedOrLeftOut) {
  std::vector<Vec3> up = test::six_position();
  up.push_back(Vec3(1, 0, 1).normalized());  // an edge: 45° from +x and +z
  const auto truth = model::linear_part(test::linear_sensor());
  const CalibInput t = test::noisy_table(truth, up, 1e-3 * kG, 500, 53, 0, false);
  try {
    assign_faces(t.poses);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("interval 6"), HasSubstr("deg from the nearest face"),
                                HasSubstr("beyond 15 deg"), HasSubstr("drop_far")));
  }
  FaceOptions o;
  o.drop_far = true;
  const FaceAssignment a = assign_faces(t.poses, o);
  EXPECT_EQ(a.unassigned, std::vector<std::size_t>{6});
  EXPECT_EQ(a.face_of_interval[6], -1);
  EXPECT_EQ(a.poses.size(), 6u);
  EXPECT_NEAR(a.angle_rad[6], 45 * units::kDegToRad, 2 * units::kDegToRad);
}

}  // namespace
}  // namespace accelbench::calib
