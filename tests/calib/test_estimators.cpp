// Estimators on noise-free readings, the paper's example, tables against an independent solve.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "accelbench/calib/apply.hpp"
#include "accelbench/calib/calibrate.hpp"
#include "synth.hpp"

namespace accelbench::calib {
namespace {

using test::kG;
using ::testing::HasSubstr;

// |e − t| ≤ 1e-8 |t|; parameters that are zero in truth are compared on the scale of the set.
void expect_rel(double est, double truth, double scale, const std::string& what) {
  const double ref = std::max(std::abs(truth), scale);
  EXPECT_LE(std::abs(est - truth), 1e-8 * ref) << what << ": est " << est << " truth " << truth;
}

CalibInput input_from(const test::Synth& s, bool with_poses) {
  CalibInput in;
  DetectorConfig dc;
  dc.allow_constant_axis = true;  // noise-free: an axis without input is constant
  in.intervals = detect_static(s.readings, dc);
  if (with_poses) {
    const Association a = associate(in.intervals, s.windows);
    EXPECT_TRUE(a.unmatched_poses.empty());
    in.poses = observations(in.intervals, a, s.windows);
  } else {
    in.poses = observations(in.intervals);
  }
  in.noise_from_residuals = true;  // noise-free: no sd to weight by
  return in;
}

TEST(TwoPoint, PaperWorkedExample) {
  CalibInput in;
  in.gravity_mps2 = 1.0;  // the paper works in g
  PoseObservation p1, p2;
  p1.mean_mps2 = Vec3(0, 0, 0.930700255);
  p2.mean_mps2 = Vec3(0, 0, -1.081450567);
  p1.up_B = Vec3::UnitZ();
  p2.up_B = -Vec3::UnitZ();
  p1.sd_mps2 = Vec3::Constant(0.006683);
  p2.sd_mps2 = Vec3::Constant(0.012284);
  in.poses = {p1, p2};
  const Estimate e = estimate("two_point", in);
  EXPECT_NEAR(e.value("k"), 1.006075411, 1e-9);
  EXPECT_NEAR(e.value("b"), -0.075375156, 1e-9);
  EXPECT_EQ(e.covariance.size(), 0);  // sd without sample counts: no standard error claimed
  // With sample counts the covariance follows from sd²/n.
  in.poses[0].samples = in.poses[1].samples = 100;
  const Estimate f = two_point(in);
  EXPECT_NEAR(f.std_errors()(1), 0.5 * std::sqrt((0.006683 * 0.006683 + 0.012284 * 0.012284) / 100), 1e-15);
  // Order-free table (no up_B): the larger mean is +1 g.
  in.poses[0].up_B.reset();
  in.poses[1].up_B.reset();
  std::swap(in.poses[0], in.poses[1]);
  EXPECT_NEAR(two_point(in).value("k"), 1.006075411, 1e-9);
}

TEST(NoiseFree, TwoPointFlip) {
  test::SynthSpec spec;
  spec.det = test::linear_sensor();
  spec.up_B = {Vec3::UnitZ(), -Vec3::UnitZ()};
  const auto s = test::synthesize(spec);
  CalibInput in = input_from(s, true);
  in.noise_from_residuals = false;
  for (auto& p : in.poses) p.sd_mps2 = Vec3::Constant(1e-3);  // any noise: only the covariance uses it
  const Estimate e = estimate("two_point", in);
  const auto lin = model::linear_part(spec.det);
  expect_rel(e.value("k"), lin.M(2, 2), 1.0, "k");
  expect_rel(e.value("b"), lin.b_mps2(2), 0.1, "b");
}

TEST(NoiseFree, PlanarFour) {
  test::SynthSpec spec;
  spec.det = test::linear_sensor();
  spec.up_B = {Vec3::UnitZ(), -Vec3::UnitZ(), -Vec3::UnitX(), Vec3::UnitX()};  // the paper's order
  const auto s = test::synthesize(spec);
  const Estimate e = estimate("planar_four", input_from(s, true));
  const auto lin = model::linear_part(spec.det);
  ASSERT_EQ(e.names, (std::vector<std::string>{"k_x", "b_x", "alpha_x", "k_z", "b_z", "alpha_z"}));
  expect_rel(e.value("k_x"), std::hypot(lin.M(0, 0), lin.M(0, 2)), 1.0, "k_x");
  expect_rel(e.value("alpha_x"), std::atan2(lin.M(0, 2), lin.M(0, 0)), 1.0, "alpha_x");
  expect_rel(e.value("b_x"), lin.b_mps2(0), 0.1, "b_x");
  expect_rel(e.value("k_z"), std::hypot(lin.M(2, 2), lin.M(2, 0)), 1.0, "k_z");
  expect_rel(e.value("alpha_z"), std::atan2(lin.M(2, 0), lin.M(2, 2)), 1.0, "alpha_z");
  expect_rel(e.value("b_z"), lin.b_mps2(2), 0.1, "b_z");
}

TEST(NoiseFree, KnownPoseDodecahedron) {
  test::SynthSpec spec;
  spec.det = test::linear_sensor();
  spec.up_B = test::dodecahedron();
  const auto s = test::synthesize(spec);
  const CalibInput in = input_from(s, true);
  ASSERT_EQ(in.poses.size(), 20u);
  const Estimate e = estimate("known_pose", in);
  const auto truth = model::to_vector(model::linear_part(spec.det));
  for (int j = 0; j < 12; ++j)
    expect_rel(e.values(j), truth(j), j < 9 ? 1.0 : 0.1, e.names[static_cast<std::size_t>(j)]);
  ASSERT_TRUE(e.intrinsic.has_value());
  const auto ti = model::intrinsic_of(spec.det).vector();
  for (int j = 0; j < 9; ++j)
    expect_rel(e.intrinsic->values(j), ti(j), 1.0, e.intrinsic->names[static_cast<std::size_t>(j)]);
  EXPECT_TRUE(e.observability.ok);
  // The dodecahedron is a spherical 2-design (Σu = 0, Σuuᵀ = (K/3) I) and the weights are
  // equal: the scaled information is the identity, the best-conditioned 12-parameter design.
  EXPECT_NEAR(e.observability.condition_number, 1.0, 1e-9);
}

TEST(NoiseFree, OrientationFreeIntrinsic) {
  test::SynthSpec spec;
  spec.det = test::linear_sensor();
  spec.up_B = test::dodecahedron();
  const auto s = test::synthesize(spec);
  const Estimate e = estimate("orientation_free", input_from(s, false));
  ASSERT_EQ(e.names,
            std::vector<std::string>(model::Intrinsic::names().begin(), model::Intrinsic::names().end()));
  const auto ti = model::intrinsic_of(spec.det).vector();
  for (int j = 0; j < 9; ++j)
    expect_rel(e.values(j), ti(j), j < 6 ? 1.0 : 0.1, e.names[static_cast<std::size_t>(j)]);
  // The canonical M is upper triangular and has the same intrinsic set.
  ASSERT_TRUE(e.linear.has_value());
  EXPECT_EQ(e.linear->M(1, 0), 0.0);
  EXPECT_EQ(e.linear->M(2, 0), 0.0);
  EXPECT_EQ(e.linear->M(2, 1), 0.0);
}

TEST(NoiseFree, PoseRefineExactPoses) {
  test::SynthSpec spec;
  spec.det = test::linear_sensor();
  spec.up_B = test::dodecahedron();
  const auto s = test::synthesize(spec);
  CalibInput in = input_from(s, true);
  in.pose_sd_rad = 1e-3;
  const Estimate e = estimate("pose_refine", in);
  const auto truth = model::to_vector(model::linear_part(spec.det));
  for (int j = 0; j < 12; ++j)
    expect_rel(e.values(j), truth(j), j < 9 ? 1.0 : 0.1, e.names[static_cast<std::size_t>(j)]);
}

TEST(NoiseFree, TumbleNonlinearTerms) {
  for (int n : {8, 12, 24}) {
    test::SynthSpec spec;
    spec.dwell_s = 1.0;
    spec.transition_s = 1.0;
    spec.up_B = test::tumble(n);
    spec.det.K0_mps2 = Vec3(0.03, -0.02, 0.05);
    spec.det.M_dev.diagonal() = Vec3(0.002, -0.001, 0.004);
    spec.det.K2_per_mps2 = Vec3(2e-4, 1e-4, -3e-4);
    spec.det.K3_per_mps2sq = Vec3(-1e-5, 0, 2e-5);
    spec.det.Kio_per_mps2 = Vec3(1.5e-4, 0, 0);   // axis x couples with z (its output axis o = 2)
    spec.det.Kip_per_mps2 = Vec3(0, 0, -2.5e-4);  // axis z couples with x (its pendulous axis p = 0)
    const auto s = test::synthesize(spec);
    const Estimate e = estimate("ieee1293_tumble", input_from(s, true));
    SCOPED_TRACE("N = " + std::to_string(n));
    for (int j : {0, 2}) {
      const std::string sj = std::to_string(j);
      expect_rel(e.value("K0_" + sj), spec.det.K0_mps2(j), 0.01, "K0");
      expect_rel(e.value("K1_" + sj), 1 + spec.det.M_dev(j, j), 1.0, "K1");
      expect_rel(e.value("K2_" + sj), spec.det.K2_per_mps2(j), 1e-4, "K2");
      expect_rel(e.value("K3_" + sj), spec.det.K3_per_mps2sq(j), 1e-5, "K3");
      expect_rel(e.value("delta_" + sj + "_" + std::to_string(2 - j)), 0.0, 1e-3, "delta");
    }
    expect_rel(e.value("Kio_0"), 1.5e-4, 1e-4, "Kio_0");
    expect_rel(e.value("Kip_2"), -2.5e-4, 1e-4, "Kip_2");
    expect_rel(e.value("K0_1"), spec.det.K0_mps2(1), 0.01, "K0_1");
    EXPECT_THAT(e.observability.undetermined, ::testing::Contains("K1_1"));
  }
}

TEST(NoiseFree, TumbleMisalignment) {
  test::SynthSpec spec;
  spec.dwell_s = 1.0;
  spec.transition_s = 1.0;
  spec.up_B = test::tumble(12);
  spec.det.M_dev << 0.003, 0, 0.0021, 0, 0, 0, -0.0018, 0, -0.002;
  const auto s = test::synthesize(spec);
  const Estimate e = estimate("ieee1293_tumble", input_from(s, true));
  const Mat3 M = model::linear_part(spec.det).M;
  expect_rel(e.value("K1_0"), M(0, 0), 1.0, "K1_0");
  expect_rel(e.value("delta_0_2"), M(0, 2) / M(0, 0), 1e-3, "delta_0_2");
  expect_rel(e.value("delta_2_0"), M(2, 0) / M(2, 2), 1e-3, "delta_2_0");
}

TEST(Table, KnownPoseEqualsIndependentLeastSquares) {
  // A table in the paper's form with noise: means, sd, n per pose.
  const auto dirs = test::dodecahedron();
  const model::LinearCalibration truth = model::linear_part(test::linear_sensor());
  model::RandomStream rng(7, 0, "table");
  CalibInput in;
  for (const Vec3& u : dirs) {
    PoseObservation p;
    p.up_B = u;
    p.samples = 200 + static_cast<double>(rng.next_u64() % 300);
    for (int i = 0; i < 3; ++i) p.sd_mps2(i) = 0.01 * (1.0 + rng.uniform());
    p.mean_mps2 = truth.forward(kG * u);
    for (int i = 0; i < 3; ++i) p.mean_mps2(i) += p.sd_mps2(i) / std::sqrt(p.samples) * rng.normal();
    in.poses.push_back(p);
  }
  // Independent route: the full 12-parameter weighted problem by normal equations.
  const auto K = static_cast<Eigen::Index>(dirs.size());
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(3 * K, 12);
  Eigen::VectorXd y(3 * K), wv(3 * K);
  for (Eigen::Index k = 0; k < K; ++k)
    for (int i = 0; i < 3; ++i) {
      const auto r = 3 * k + i;
      X.block<1, 3>(r, 3 * i) = kG * dirs[static_cast<std::size_t>(k)].transpose();
      X(r, 9 + i) = 1.0;
      y(r) = in.poses[static_cast<std::size_t>(k)].mean_mps2(i);
      const double sd = in.poses[static_cast<std::size_t>(k)].sd_mps2(i);
      wv(r) = in.poses[static_cast<std::size_t>(k)].samples / (sd * sd);
    }
  const Eigen::MatrixXd N = X.transpose() * wv.asDiagonal() * X;
  const Eigen::VectorXd theta = N.llt().solve(X.transpose() * wv.asDiagonal() * y);
  const Eigen::MatrixXd C = N.inverse();
  const Estimate e = known_pose(in);
  for (int j = 0; j < 12; ++j) {
    EXPECT_NEAR(e.values(j), theta(j), 1e-10 * std::max(1.0, std::abs(theta(j))))
        << e.names[static_cast<std::size_t>(j)];
    EXPECT_NEAR(e.std_errors()(j), std::sqrt(C(j, j)), 1e-10 * std::sqrt(C(j, j)))
        << e.names[static_cast<std::size_t>(j)];
  }
  // Without sd or n: unit weights, noise per axis from the residuals, σ̂² = RSS_i / (K − 4).
  CalibInput table = in;
  table.noise_from_residuals = true;
  for (auto& p : table.poses) {
    p.samples = 0;
    p.sd_mps2.setZero();
  }
  const Estimate t = known_pose(table);
  const Eigen::MatrixXd N1 = X.transpose() * X;
  const Eigen::VectorXd th1 = N1.llt().solve(X.transpose() * y);
  const Eigen::VectorXd res = y - X * th1;
  Eigen::Vector3d s2 = Eigen::Vector3d::Zero();
  for (Eigen::Index r = 0; r < 3 * K; ++r) s2(r % 3) += res(r) * res(r) / static_cast<double>(K - 4);
  const Eigen::MatrixXd C1 = N1.inverse();
  for (int j = 0; j < 12; ++j) {
    const int axis = j < 9 ? j / 3 : j - 9;
    EXPECT_NEAR(t.values(j), th1(j), 1e-10 * std::max(1.0, std::abs(th1(j))));
    const double se = std::sqrt(C1(j, j) * s2(axis));
    EXPECT_NEAR(t.std_errors()(j), se, 1e-10 * se) << t.names[static_cast<std::size_t>(j)];
  }
}

TEST(Apply, CorrectsReadingsAndTilt) {
  test::SynthSpec spec;
  spec.det = test::linear_sensor();
  spec.up_B = test::dodecahedron();
  const auto s = test::synthesize(spec);
  const Estimate e = known_pose(input_from(s, true));
  const model::Readings c = apply(s.readings, e);
  ASSERT_EQ(c.size(), s.readings.size());
  // Mid-dwell of pose 5: corrected force = g up_B, tilt from it.
  const auto& w = s.windows[5];
  std::size_t j = 0;
  while (s.readings.t_ns[j] < (w.start_ns + w.end_ns) / 2) ++j;
  EXPECT_LT((c.y_mps2[j] - kG * w.up_B).norm(), 1e-9);
  const model::Tilt t = model::tilt_of(c.y_mps2[j]);
  EXPECT_NEAR(t.roll_rad, std::atan2(w.up_B.y(), w.up_B.z()), 1e-10);
  EXPECT_NEAR(t.pitch_rad, std::atan2(-w.up_B.x(), std::hypot(w.up_B.y(), w.up_B.z())), 1e-10);
  // Single-axis methods imply no triad correction.
  CalibInput flip;
  PoseObservation a, b;
  a.mean_mps2 = Vec3(0, 0, 9.8);
  b.mean_mps2 = Vec3(0, 0, -9.8);
  flip.poses = {a, b};
  EXPECT_THROW(
      {
        try {
          apply(s.readings, two_point(flip));
        } catch (const Error& err) {
          EXPECT_THAT(err.what(), HasSubstr("two_point"));
          throw;
        }
      },
      Error);
}

TEST(Estimate, UnknownMethodListsKnownOnes) {
  try {
    estimate("magic", CalibInput{});
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("magic"));
    EXPECT_THAT(e.what(), HasSubstr("orientation_free"));
  }
}

}  // namespace
}  // namespace accelbench::calib
