// What the schedule cannot determine is refused by name; failed solves are reported.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/model/rng.hpp"
#include "synth.hpp"

namespace accelbench::calib {
namespace {

using test::kG;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

// A table of exact means (noise only for the covariance): sd 1 mg, n = 500.
CalibInput table(const std::vector<Vec3>& dirs, bool with_up = true,
                 const model::LinearCalibration& truth = model::linear_part(test::linear_sensor())) {
  CalibInput in;
  for (const Vec3& u : dirs) {
    PoseObservation p;
    if (with_up) p.up_B = u.normalized();
    p.mean_mps2 = truth.forward(kG * u.normalized());
    p.sd_mps2 = Vec3::Constant(1e-3 * kG);
    p.samples = 500;
    in.poses.push_back(p);
  }
  return in;
}

std::string error_of(const std::string& method, const CalibInput& in) {
  try {
    estimate(method, in);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

std::vector<Vec3> in_xy_plane(int n) {
  std::vector<Vec3> v;
  for (int k = 0; k < n; ++k)
    v.emplace_back(std::cos(2 * units::kPi * k / n), std::sin(2 * units::kPi * k / n), 0);
  return v;
}

// A fit without its diagnostics (as a study runs it) checks observability by a Cholesky factor
// where that proves it (calib/information.hpp): it refuses the same schedules with the same
// message, gives the same estimate bit for bit, and leaves only the condition number out.
TEST(Observability, WithoutTheDiagnosticsOnlyTheConditionNumberIsLeftOut) {
  for (const std::string method : {"known_pose", "orientation_free"}) {
    SCOPED_TRACE(method);
    const bool with_up = method == "known_pose";
    const auto with_diagnostics = [&](const std::vector<Vec3>& dirs, bool diagnostics) {
      CalibInput in = table(dirs, with_up);
      in.diagnostics = diagnostics;
      return in;
    };
    const std::string refused = error_of(method, with_diagnostics(in_xy_plane(8), false));
    EXPECT_THAT(refused, HasSubstr("undetermined"));
    EXPECT_EQ(refused, error_of(method, with_diagnostics(in_xy_plane(8), true)));
    const Estimate a = estimate(method, with_diagnostics(test::dodecahedron(), true));
    const Estimate b = estimate(method, with_diagnostics(test::dodecahedron(), false));
    EXPECT_GT(a.observability.condition_number, 1.0);
    EXPECT_TRUE(std::isfinite(a.observability.condition_number));
    EXPECT_TRUE(std::isnan(b.observability.condition_number));
    EXPECT_TRUE(a.observability.ok && b.observability.ok);
    ASSERT_EQ(a.values.size(), b.values.size());
    for (Eigen::Index j = 0; j < a.values.size(); ++j) EXPECT_EQ(a.values(j), b.values(j)) << a.names[j];
    EXPECT_TRUE(a.covariance == b.covariance);
  }
}

TEST(Observability, KnownPoseCoplanarNamesTheColumnAlongTheNormal) {
  const std::string m = error_of("known_pose", table(in_xy_plane(8)));
  EXPECT_THAT(m, AllOf(HasSubstr("M02"), HasSubstr("M12"), HasSubstr("M22"), HasSubstr("one plane"),
                       HasSubstr("(0, 0, 1)")));
  EXPECT_THAT(m, AllOf(Not(HasSubstr("M00")), Not(HasSubstr("M11")), Not(HasSubstr("b0"))));
}

TEST(Observability, KnownPoseConeNamesColumnAndBias) {
  // All poses at 30° elevation: u_z constant, so M_i2 trades with b_i.
  std::vector<Vec3> v;
  for (int k = 0; k < 8; ++k)
    v.emplace_back(std::cos(0.5) * std::cos(0.8 * k), std::cos(0.5) * std::sin(0.8 * k), std::sin(0.5));
  const std::string m = error_of("known_pose", table(v));
  EXPECT_THAT(
      m, AllOf(HasSubstr("M02"), HasSubstr("M22"), HasSubstr("b0"), HasSubstr("b2"), HasSubstr("one plane")));
}

TEST(Observability, KnownPoseFlipOnlySeesOneColumn) {
  const std::string m =
      error_of("known_pose", table({Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitX(), -Vec3::UnitX()}));
  EXPECT_THAT(m, AllOf(HasSubstr("M01"), HasSubstr("M02"), HasSubstr("M21"), HasSubstr("one line")));
  EXPECT_THAT(m, Not(HasSubstr("M00,")));
}

TEST(Observability, OrientationFreeNeedsNineDirections) {
  const std::string m = error_of("orientation_free", table(test::six_position(), false));
  EXPECT_THAT(m, AllOf(HasSubstr("gain0"), HasSubstr("angle_yz"), HasSubstr("b2"),
                       HasSubstr("6 distinct directions"), HasSubstr("at least 9")));
  // Twelve poses but only six directions (each repeated) are still six.
  auto rep = test::six_position();
  const auto more = test::six_position();
  rep.insert(rep.end(), more.begin(), more.end());
  EXPECT_THAT(error_of("orientation_free", table(rep, false)), HasSubstr("6 distinct directions"));
}

TEST(Observability, OrientationFreeRefusesPosesThatAreAllOneDirection) {
  // Twelve intervals all z up, their means scattered only by their own noise (sd/√n): about
  // their centre the directions are the noise's and would count as twelve distinct ones.
  CalibInput in = table(std::vector<Vec3>(12, Vec3::UnitZ()), false);
  model::RandomStream rng(3, 0, "one_cluster");
  for (auto& p : in.poses)
    for (int i = 0; i < 3; ++i) p.mean_mps2[i] += p.sd_mps2[i] / std::sqrt(p.samples) * rng.normal();
  for (const char* method : {"orientation_free", "orientation_free_gain"})
    EXPECT_THAT(error_of(method, in),
                AllOf(HasSubstr("undetermined"), HasSubstr("one cluster"), HasSubstr("same direction")))
        << method;
  // Spread beyond the noise (the dodecahedron's directions) is not refused.
  EXPECT_EQ(error_of("orientation_free", table(test::dodecahedron(), false)), "(no error)");
}

TEST(Observability, OrientationFreeCoplanarNamesTheOutOfPlaneTerms) {
  // A sensor with its axes along the body: the plane of the means is the body xy plane, so
  // exactly the z-axis terms are missing.
  const std::string m =
      error_of("orientation_free", table(in_xy_plane(12), false, model::LinearCalibration{}));
  EXPECT_THAT(m, AllOf(HasSubstr("gain2"), HasSubstr("angle_xz"), HasSubstr("angle_yz"), HasSubstr("b2"),
                       HasSubstr("one plane")));
  EXPECT_THAT(m, AllOf(Not(HasSubstr("gain0")), Not(HasSubstr("b0"))));
  // A misaligned sensor tilts that plane in sensor axes: the missing combinations then involve
  // every parameter, and the message still says what the schedule lacks.
  EXPECT_THAT(error_of("orientation_free", table(in_xy_plane(12), false)), HasSubstr("one plane"));
}

TEST(Observability, TumbleRefusesWhatNCannotSeparate) {
  const Estimate e = estimate("ieee1293_tumble", table(test::tumble(4)));
  // N = 4: sin 2θ is zero at every point (no cross-coupling), cos 3θ folds into cos θ.
  for (const char* n : {"K1_0", "K3_0", "Kio_0", "K1_2", "K3_2", "Kip_2", "K1_1"})
    EXPECT_THAT(e.observability.undetermined, ::testing::Contains(std::string(n)));
  for (const char* n : {"K1_0", "K3_0", "Kio_0", "K2_0"}) EXPECT_EQ(e.index(n), -1) << n;
  EXPECT_GE(e.index("K0_0"), 0);
  EXPECT_GE(e.index("K1eff_0"), 0);
  EXPECT_THAT(e.observability.reason, AllOf(HasSubstr("sin 2θ is zero"), HasSubstr("cos 3θ aliases")));
  // N = 8 separates them all.
  const Estimate e8 = estimate("ieee1293_tumble", table(test::tumble(8)));
  for (const char* n : {"K1_0", "K3_0", "Kio_0", "K2_0", "delta_0_2"}) EXPECT_GE(e8.index(n), 0) << n;
  // Without the Kpp assumption, one plane cannot split K0 from K2.
  CalibInput nokpp = table(test::tumble(12));
  nokpp.tumble_assume_kpp_zero = false;
  const Estimate ek = estimate("ieee1293_tumble", nokpp);
  EXPECT_EQ(ek.index("K0_0"), -1);
  EXPECT_EQ(ek.index("K2_0"), -1);
  EXPECT_THAT(ek.observability.undetermined, ::testing::Contains(std::string("K0_0")));
  // Not a tumble plane at all.
  EXPECT_THAT(error_of("ieee1293_tumble", table(test::dodecahedron())), HasSubstr("not one tumble plane"));
}

TEST(Observability, TumbleAsymmetryNeedsPositionsThatSeparateItFromK2) {
  // N ≤ 6 equally spaced angles: the six fitted columns span every function of them, so |cos θ|
  // is in their span (N = 4: it is (1 + cos 2θ)/2 exactly) and δK1 would be K2 and K0 again.
  // N = 7 with an angle at θ = 0 (axis 2 here; axis 0's angles start at 90°): |cos θ| is even,
  // and the even functions of 7 such angles are spanned by 1, cos θ, cos 2θ, cos 3θ.
  for (int n : {4, 6, 7}) {
    CalibInput in = table(test::tumble(n));
    in.tumble_asymmetry = true;
    const Estimate e = estimate("ieee1293_tumble", in);
    const std::vector<std::string> refused =
        n == 7 ? std::vector<std::string>{"dK1_2"} : std::vector<std::string>{"dK1_0", "dK1_2"};
    for (const auto& q : refused) {
      EXPECT_EQ(e.index(q), -1) << n << " " << q;
      EXPECT_THAT(e.observability.undetermined, ::testing::Contains(q)) << n;
    }
    EXPECT_THAT(e.observability.reason, HasSubstr("cannot separate the scale asymmetry dK1_2 from K2_2"))
        << n;
  }
  for (int n : {8, 12}) {
    CalibInput in = table(test::tumble(n));
    in.tumble_asymmetry = true;
    const Estimate e = estimate("ieee1293_tumble", in);
    for (const char* q : {"dK1_0", "dK1_2", "K2_0", "K0_0", "K1_0"})
      EXPECT_GE(e.index(q), 0) << n << " " << q;
    EXPECT_THAT(e.observability.reason, ::testing::Not(HasSubstr("scale asymmetry")));
  }
  // Off (the default): no dK1 at all, named or refused.
  const Estimate off = estimate("ieee1293_tumble", table(test::tumble(12)));
  EXPECT_EQ(off.index("dK1_0"), -1);
  EXPECT_THAT(off.observability.undetermined, ::testing::Not(::testing::Contains(std::string("dK1_0"))));
}

TEST(Observability, PoseRefineNeedsThePositioningPrior) {
  const std::string m = error_of("pose_refine", table(test::dodecahedron()));
  EXPECT_THAT(m, AllOf(HasSubstr("pose_sd_rad"), HasSubstr("rotation of the whole triad")));
  EXPECT_THAT(error_of("pose_refine",
                       [] {
                         auto in = table(in_xy_plane(8));
                         in.pose_sd_rad = 1e-3;
                         return in;
                       }()),
              HasSubstr("M22"));
}

TEST(Observability, PlanarFourNamesMissingPositions) {
  const std::string m =
      error_of("planar_four", table({Vec3::UnitZ(), -Vec3::UnitZ(), Vec3::UnitX(), Vec3::UnitY()}));
  EXPECT_THAT(m, AllOf(HasSubstr("-x"), HasSubstr("missing")));
}

TEST(Observability, BadInputNamesPoseAndField) {
  CalibInput in = table(test::dodecahedron());
  in.poses[3].mean_mps2.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(error_of("known_pose", in), AllOf(HasSubstr("pose 3"), HasSubstr("mean_mps2")));
  in = table(test::dodecahedron());
  in.poses[2].up_B = Vec3(1, 1, 0);
  EXPECT_THAT(error_of("known_pose", in), AllOf(HasSubstr("pose 2"), HasSubstr("not a unit vector")));
  in = table(test::dodecahedron());
  in.poses[5].samples = 0;
  EXPECT_THAT(error_of("known_pose", in), AllOf(HasSubstr("pose 5"), HasSubstr("noise_from_residuals")));
}

TEST(FailedSolve, ReportsTheSolverReason) {
  // Noisy means so that the ellipsoid start is not already the optimum, one iteration allowed.
  CalibInput in = table(test::dodecahedron(), false);
  model::RandomStream rng(3, 0, "failed_solve");
  for (auto& p : in.poses)
    for (int i = 0; i < 3; ++i) p.mean_mps2(i) += 0.02 * rng.normal();
  in.max_iterations = 1;
  const std::string m = error_of("orientation_free", in);
  EXPECT_THAT(m, AllOf(HasSubstr("the solve failed"), HasSubstr("no convergence"),
                       HasSubstr("maximum number of iterations (1)")));
  in.max_iterations = 100;
  EXPECT_EQ(error_of("orientation_free", in), "(no error)");
}

TEST(Supports, MatchesTheSchedule) {
  const CalibInput dodeca = table(test::dodecahedron());
  EXPECT_TRUE(supports("known_pose", dodeca));
  EXPECT_TRUE(supports("orientation_free", dodeca));
  EXPECT_TRUE(supports("two_point", dodeca));     // poses 1 and 18 are +z and -z: a flip pair
  EXPECT_FALSE(supports("planar_four", dodeca));  // no second axis at +/-1 g
  EXPECT_FALSE(supports("ieee1293_tumble", dodeca));
  EXPECT_FALSE(supports("pose_refine", dodeca));
  EXPECT_TRUE(supports("planar_four", table(test::six_position())));
  EXPECT_TRUE(supports("two_point", table(test::six_position())));
  EXPECT_TRUE(supports("ieee1293_tumble", table(test::tumble(12))));
  EXPECT_FALSE(supports("orientation_free", table(test::six_position(), false)));
  EXPECT_EQ(method_names().size(), 6u);
}

}  // namespace
}  // namespace accelbench::calib
