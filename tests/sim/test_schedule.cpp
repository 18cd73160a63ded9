// Pose presets, explicit-list helpers, the nominal plan and the refusal of bad schedules.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "accelbench/sim/rig.hpp"
#include "accelbench/sim/schedule.hpp"

namespace {

using namespace accelbench;
using namespace accelbench::sim;
using ::testing::AllOf;
using ::testing::HasSubstr;

std::vector<Vec3> dirs(const std::string& preset, std::uint64_t seed = 1) {
  ScheduleSpec s;
  s.preset = preset;
  std::vector<Vec3> out;
  for (const PoseSpec& p : expand_poses(s, seed)) out.push_back(p.up_B);
  return out;
}

// The source paper's table (docs/source-paper.md), as printed.
const double kPaperTable[20][3] = {
    {0, 0, 1},
    {0.577350269, 0.333333333, 0.745355992},
    {0.35682209, 0.872677996, 0.333333333},
    {-0.35682209, 0.872677996, 0.333333333},
    {-0.577350269, 0.333333333, 0.745355992},
    {-0.934172359, -0.127322004, 0.333333333},
    {-0.934172359, 0.127322004, -0.333333333},
    {-0.577350269, 0.745355992, -0.333333333},
    {0, 0.666666667, -0.745355992},
    {0.577350269, 0.745355992, -0.333333333},
    {0.934172359, 0.127322004, -0.333333333},
    {0.934172359, -0.127322004, 0.333333333},
    {0.577350269, -0.745355992, 0.333333333},
    {0, -0.666666667, 0.745355992},
    {-0.577350269, -0.745355992, 0.333333333},
    {-0.35682209, -0.872677996, -0.333333333},
    {-0.577350269, -0.333333333, -0.745355992},
    {0, 0, -1},
    {0.577350269, -0.333333333, -0.745355992},
    {0.35682209, -0.872677996, -0.333333333},
};

TEST(Presets, DodecahedronIsThePaperTable) {
  const auto d = dirs("dodecahedron_20");
  ASSERT_EQ(d.size(), 20u);
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(d[i][j], kPaperTable[i][j], 1e-9) << "position " << i + 1 << " axis " << j;
}

TEST(Presets, DodecahedronIsRegular) {
  // Each vertex of a regular dodecahedron has three nearest neighbours at cos = √5/3.
  const auto d = dirs("dodecahedron_20");
  for (std::size_t i = 0; i < d.size(); ++i) {
    int near = 0;
    for (std::size_t j = 0; j < d.size(); ++j)
      if (i != j && std::abs(d[i].dot(d[j]) - std::sqrt(5.0) / 3.0) < 1e-12) ++near;
    EXPECT_EQ(near, 3) << i;
  }
}

TEST(Presets, CountsAndUnitDirections) {
  const std::vector<std::pair<std::string, std::size_t>> cases = {
      {"flip_1d", 2},         {"planar_4", 4}, {"six_position", 6},  {"dodecahedron_20", 20},
      {"icosahedron_12", 12}, {"tumble_4", 4}, {"tumble_8", 8},      {"tumble_12", 12},
      {"tumble_24", 24},      {"tumble_7", 7}, {"fibonacci_50", 50}, {"fibonacci_2", 2},
      {"random_30", 30},      {"random_1", 1}};
  for (const auto& [name, n] : cases) {
    const auto d = dirs(name);
    EXPECT_EQ(d.size(), n) << name;
    for (const Vec3& u : d) EXPECT_NEAR(u.norm(), 1.0, 1e-15) << name;
  }
}

TEST(Presets, PlanarFourIsThePapersPositions) {
  // (gz, gx) = (1,0), (−1,0), (0,−1), (0,1), gy = 0.
  const auto d = dirs("planar_4");
  const double gz[4] = {1, -1, 0, 0}, gx[4] = {0, 0, -1, 1};
  for (int i = 0; i < 4; ++i) EXPECT_EQ(d[i], Vec3(gx[i], 0, gz[i])) << i;
}

TEST(Presets, SixPositionAndFlip) {
  const auto s = dirs("six_position");
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(s[2 * a], Vec3::Unit(a));
    EXPECT_EQ(s[2 * a + 1], -Vec3::Unit(a));
  }
  const auto f = dirs("flip_1d");
  EXPECT_EQ(f[0], Vec3::UnitZ());
  EXPECT_EQ(f[1], -Vec3::UnitZ());
}

TEST(Presets, TumbleIsEquallySpacedAboutItsAxis) {
  for (const Vec3& axis : {Vec3(Vec3::UnitY()), Vec3(Vec3::UnitZ()), Vec3(Vec3(1, 2, -2) / 3.0)}) {
    for (int n : {4, 8, 12, 24}) {
      ScheduleSpec s;
      s.preset = "tumble_" + std::to_string(n);
      s.tumble_axis_B = axis;
      const auto p = expand_poses(s, 1);
      ASSERT_EQ(p.size(), static_cast<std::size_t>(n));
      for (int k = 0; k < n; ++k) {
        EXPECT_NEAR(p[k].up_B.dot(axis), 0.0, 1e-15);
        const Vec3& a = p[k].up_B;
        const Vec3& b = p[(k + 1) % n].up_B;
        // Body tumbles by +2π/n about the axis: up_B turns by −2π/n about it.
        EXPECT_NEAR(std::atan2(a.cross(b).dot(axis), a.dot(b)), -2 * units::kPi / n, 1e-12) << n << " " << k;
      }
    }
  }
}

TEST(Presets, IcosahedronVerticesHaveFiveNeighbours) {
  const auto d = dirs("icosahedron_12");
  for (std::size_t i = 0; i < d.size(); ++i) {
    int near = 0;
    for (std::size_t j = 0; j < d.size(); ++j)
      if (i != j && std::abs(d[i].dot(d[j]) - 1.0 / std::sqrt(5.0)) < 1e-12) ++near;
    EXPECT_EQ(near, 5) << i;
  }
}

TEST(Presets, RandomIsSeededAndUniform) {
  EXPECT_EQ(dirs("random_20", 7), dirs("random_20", 7));
  EXPECT_NE(dirs("random_20", 7), dirs("random_20", 8));
  // Uniform on the sphere: each component has mean 0 and variance 1/3; the sample mean of
  // N = 4000 has sd √(1/(3N)) = 0.0091; 4.5 sd bounds a false alarm at < 1e-5 per component.
  const auto d = dirs("random_4000", 3);
  Vec3 mean = Vec3::Zero();
  Vec3 sq = Vec3::Zero();
  for (const Vec3& u : d) {
    mean += u;
    sq += u.cwiseProduct(u);
  }
  mean /= d.size();
  sq /= d.size();
  const double sd_mean = std::sqrt(1.0 / (3.0 * d.size()));
  // u_i² has variance E u⁴ − (E u²)² = 1/5 − 1/9 = 4/45.
  const double sd_sq = std::sqrt(4.0 / 45.0 / d.size());
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(mean[i]), 4.5 * sd_mean) << i;
    EXPECT_LT(std::abs(sq[i] - 1.0 / 3.0), 4.5 * sd_sq) << i;
  }
}

// Information matrix of y = M f + b (12 parameters: M row-major, then b) from unit-g directions:
// each pose contributes Aᵀ A with A = [I3 ⊗ fᵀ, I3] (3 × 12).
Eigen::Matrix<double, 12, 12> information(const std::vector<Vec3>& d) {
  Eigen::Matrix<double, 12, 12> F = Eigen::Matrix<double, 12, 12>::Zero();
  for (const Vec3& f : d) {
    Eigen::Matrix<double, 3, 12> A = Eigen::Matrix<double, 3, 12>::Zero();
    for (int r = 0; r < 3; ++r) {
      A.block<1, 3>(r, 3 * r) = f.transpose();
      A(r, 9 + r) = 1.0;
    }
    F += A.transpose() * A;
  }
  return F;
}

int rank(const Eigen::Matrix<double, 12, 12>& F) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 12, 12>> es(F);
  const double top = es.eigenvalues().maxCoeff();
  return static_cast<int>((es.eigenvalues().array() > 1e-9 * top).count());
}

TEST(Presets, InformationMatrixRank) {
  EXPECT_EQ(rank(information(dirs("six_position"))), 12);
  EXPECT_EQ(rank(information(dirs("dodecahedron_20"))), 12);
  EXPECT_EQ(rank(information(dirs("icosahedron_12"))), 12);
  // Planar and one-axis schedules cannot see everything: the check must be able to fail.
  EXPECT_LT(rank(information(dirs("planar_4"))), 12);
  EXPECT_LT(rank(information(dirs("flip_1d"))), 12);
  EXPECT_LT(rank(information(dirs("tumble_24"))), 12);
}

TEST(Helpers, EulerZyxAndQuaternionRoundTrip) {
  for (double yaw : {0.0, 30.0, -120.0})
    for (double pitch : {0.0, 45.0, -80.0, 120.0})
      for (double roll : {0.0, 10.0, 170.0, -95.0}) {
        const PoseSpec p = pose_from_euler_zyx_deg(yaw, pitch, roll);
        const double k = units::kDegToRad;
        const Quat q =
            Quat(Eigen::AngleAxisd(yaw * k, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch * k, Vec3::UnitY()) *
                 Eigen::AngleAxisd(roll * k, Vec3::UnitX()));
        EXPECT_LT(pose_attitude(p).angularDistance(q), 1e-12) << yaw << " " << pitch << " " << roll;
        EXPECT_LT((p.up_B - q.conjugate() * Vec3::UnitZ()).norm(), 1e-15);
        // f_B = R_WBᵀ (0,0,g): the ZYX closed form of the gravity direction.
        if (std::abs(pitch) <= 90.0) {
          const Vec3 expect(-std::sin(pitch * k), std::sin(roll * k) * std::cos(pitch * k),
                            std::cos(roll * k) * std::cos(pitch * k));
          EXPECT_LT((p.up_B - expect).norm(), 1e-15);
          EXPECT_NEAR(*p.yaw_rad, yaw * k, 1e-12);
        }
        const PoseSpec pq = pose_from_quaternion(Quat(-q.coeffs()));  // either sign
        EXPECT_LT(pose_attitude(pq).angularDistance(q), 1e-12);
      }
}

TEST(Helpers, TiltAttitudeReachesEveryDirection) {
  for (const Vec3& u : dirs("fibonacci_200")) EXPECT_LT((up_of(tilt_attitude(u)) - u).norm(), 1e-15);
  for (const Vec3& u : {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 0, -1)})
    EXPECT_LT((up_of(tilt_attitude(u)) - u).norm(), 1e-15);
}

TEST(Plan, TimelineAndNominal) {
  RigConfig rig;
  ScheduleSpec s;
  s.preset = "dodecahedron_20";
  s.dwell_s = 5.0;
  s.transition_s = 2.0;
  s.initial_rest_s = 2.0;
  const NominalSchedule n = plan(rig, s, 1);
  ASSERT_EQ(n.poses.size(), 20u);
  EXPECT_EQ(n.duration_ns, 140 * units::kNsPerS);
  EXPECT_EQ(n.dt_ns, 1'000'000);
  const auto d = dirs("dodecahedron_20");
  for (std::size_t i = 0; i < 20; ++i) {
    const NominalPose& p = n.poses[i];
    EXPECT_EQ(p.up_B, d[i]);  // what was asked, unchanged
    EXPECT_LT((up_of(p.q_WB) - p.up_B).norm(), 1e-14);
    // The gimbal's attitudes are Ry·Rx: yaw 0 or 180°.
    const double yaw = std::abs(*pose_from_quaternion(p.q_WB).yaw_rad);
    EXPECT_TRUE(yaw < 1e-9 || std::abs(yaw - units::kPi) < 1e-9) << i << " yaw " << yaw;
    const std::int64_t start = (2 + 7 * static_cast<std::int64_t>(i)) * units::kNsPerS;
    EXPECT_EQ(p.dwell_start_ns, start);
    EXPECT_EQ(p.dwell_end_ns, start + 5 * units::kNsPerS - n.dt_ns);
  }
}

TEST(Plan, PerPoseDwellAndSpinsExtendTheTimeline) {
  RigConfig rig;
  rig.type = "free";
  ScheduleSpec s;
  s.poses = {pose_from_up(Vec3::UnitZ()), pose_from_up(-Vec3::UnitX())};
  s.poses[1].dwell_s = 3.0;
  s.dwell_s = 1.0;
  s.transition_s = 0.5;
  s.initial_rest_s = 0.0;
  SpinSegment sp;
  sp.after_pose = 0;
  sp.axis_B = Vec3::UnitZ();
  sp.rate_radps = 1.0;
  sp.duration_s = 2.0;
  sp.ramp_s = 0.25;
  s.spins = {sp};
  const NominalSchedule n = plan(rig, s, 1);
  EXPECT_EQ(n.poses[0].dwell_start_ns, 0);
  EXPECT_EQ(n.poses[1].dwell_start_ns, (1'000 + 2'500 + 500) * 1'000'000LL);
  EXPECT_EQ(n.duration_ns, (1'000 + 2'500 + 500 + 3'000) * 1'000'000LL);
}

// ---- bad input: refused before simulating, naming the index and the field ----

std::string error_of(const RigConfig& rig, const ScheduleSpec& s) {
  try {
    plan(rig, s, 1);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

ScheduleSpec explicit_list() {
  ScheduleSpec s;
  s.poses = {pose_from_up(Vec3::UnitZ()), pose_from_up(Vec3::UnitX()), pose_from_up(-Vec3::UnitZ()),
             pose_from_up(Vec3::UnitY())};
  s.dwell_s = 1.0;
  s.transition_s = 1.0;
  return s;
}

TEST(BadInput, DirectionsMustBeUnit) {
  RigConfig rig;
  ScheduleSpec s = explicit_list();
  s.poses[2].up_B = Vec3(0, 0, -0.9);
  EXPECT_THAT(error_of(rig, s), AllOf(HasSubstr("schedule.poses[2].up_B"), HasSubstr("unit")));
  s.poses[2].up_B = Vec3::Zero();
  EXPECT_THAT(error_of(rig, s), AllOf(HasSubstr("schedule.poses[2].up_B"), HasSubstr("norm 0")));
  s.poses[2].up_B = Vec3(0, 0, -1.0 - 5e-7);  // rounded table values are accepted
  EXPECT_EQ(error_of(rig, s), "(no error)");
  s.poses[2].up_B = Vec3(0, 0, NAN);
  EXPECT_THAT(error_of(rig, s), HasSubstr("schedule.poses[2].up_B"));
}

TEST(BadInput, Durations) {
  RigConfig rig;
  ScheduleSpec s = explicit_list();
  s.poses[3].dwell_s = 0.0;
  EXPECT_THAT(error_of(rig, s), HasSubstr("schedule.poses[3].dwell_s"));
  s = explicit_list();
  s.poses[1].dwell_s = -2.0;
  EXPECT_THAT(error_of(rig, s), HasSubstr("schedule.poses[1].dwell_s"));
  s = explicit_list();
  s.dwell_s = 0.0;
  EXPECT_THAT(error_of(rig, s), HasSubstr("schedule.dwell_s"));
  s = explicit_list();
  s.transition_s = -1.0;
  EXPECT_THAT(error_of(rig, s), HasSubstr("schedule.transition_s"));
  s = explicit_list();
  s.transition_s = 1e-5;  // shorter than a 1 ms step
  EXPECT_THAT(error_of(rig, s),
              AllOf(HasSubstr("schedule.transition_s"), HasSubstr("shorter than one physics step")));
  s = explicit_list();
  s.initial_rest_s = -1.0;
  EXPECT_THAT(error_of(rig, s), HasSubstr("schedule.initial_rest_s"));
}

TEST(BadInput, ListsAndPresets) {
  RigConfig rig;
  ScheduleSpec s;
  EXPECT_THAT(error_of(rig, s), AllOf(HasSubstr("schedule.poses"), HasSubstr("empty")));
  s.preset = "octahedron_6";
  EXPECT_THAT(error_of(rig, s),
              AllOf(HasSubstr("schedule.preset"), HasSubstr("octahedron_6"), HasSubstr("dodecahedron_20")));
  s.preset = "tumble_x";
  EXPECT_THAT(error_of(rig, s), HasSubstr("schedule.preset"));
  s.preset = "tumble_1";
  EXPECT_THAT(error_of(rig, s), HasSubstr("count 1"));
  s.preset = "tumble_8";
  s.tumble_axis_B = Vec3(0, 2, 0);
  EXPECT_THAT(error_of(rig, s), HasSubstr("schedule.tumble_axis_B"));
  s = explicit_list();
  s.preset = "six_position";
  EXPECT_THAT(error_of(rig, s), HasSubstr("both preset"));
  s = explicit_list();
  s.profile = "cubic";
  EXPECT_THAT(error_of(rig, s), HasSubstr("schedule.profile"));
}

TEST(BadInput, PhysicsRateAndRig) {
  ScheduleSpec s = explicit_list();
  RigConfig rig;
  rig.physics_rate_hz = 300.0;  // 3333333.33 ns per step
  EXPECT_THAT(error_of(rig, s),
              AllOf(HasSubstr("rig.physics_rate_hz"), HasSubstr("integer number of nanoseconds")));
  rig.physics_rate_hz = 0.0;
  EXPECT_THAT(error_of(rig, s), HasSubstr("rig.physics_rate_hz"));
  rig = RigConfig{};
  rig.type = "hexapod";
  EXPECT_THAT(error_of(rig, s), HasSubstr("rig.type"));
  rig = RigConfig{};
  rig.payload.inertia_kgm2 = Vec3(0.01, 0.01, 0.05);
  EXPECT_THAT(error_of(rig, s), HasSubstr("rig.payload.inertia_kgm2"));
  rig = RigConfig{};
  rig.controller.bandwidth_hz = 40.0;  // too fast for 1 kHz
  EXPECT_THAT(error_of(rig, s), HasSubstr("rig.controller.bandwidth_hz"));
}

TEST(BadInput, UnreachablePoses) {
  ScheduleSpec s = explicit_list();
  RigConfig rig;
  // The gimbal cannot yaw.
  s.poses[1] = pose_from_euler_zyx_deg(30.0, 10.0, 0.0);
  EXPECT_THAT(error_of(rig, s), AllOf(HasSubstr("schedule.poses[1].yaw_rad"), HasSubstr("gimbal")));
  rig.type = "free";
  EXPECT_EQ(error_of(rig, s), "(no error)");
  // Yaw 180° is a gimbal attitude (flipped branch).
  rig.type = "gimbal";
  s.poses[1] = pose_from_euler_zyx_deg(180.0, 10.0, 20.0);
  EXPECT_EQ(error_of(rig, s), "(no error)");
  // A payload whose gravity torque exceeds the motors cannot be held where the offset is horizontal.
  s = explicit_list();
  rig = RigConfig{};
  rig.payload.com_offset_B_m = Vec3(0, 0, 0.1);
  rig.payload.mass_kg = 10.0;
  rig.controller.torque_limit_Nm = 5.0;  // m g |c| = 9.8 N·m
  EXPECT_THAT(error_of(rig, s), AllOf(HasSubstr("schedule pose 1"), HasSubstr("torque_limit_Nm")));
  // A gimbal spin only about one of its two axes.
  s = explicit_list();
  rig = RigConfig{};
  SpinSegment sp;
  sp.after_pose = 2;
  sp.axis_B = Vec3::UnitZ();
  sp.rate_radps = 1.0;
  sp.duration_s = 1.0;
  s.spins = {sp};
  EXPECT_THAT(error_of(rig, s), AllOf(HasSubstr("schedule.spins[0].axis_B"), HasSubstr("pose 2")));
  s.spins[0].axis_B = Vec3::UnitX();
  EXPECT_EQ(error_of(rig, s), "(no error)");
  s.spins[0].after_pose = 4;
  EXPECT_THAT(error_of(rig, s), HasSubstr("schedule.spins[0].after_pose"));
  s.spins[0].after_pose = 0;
  s.spins[0].duration_s = 0.0;
  EXPECT_THAT(error_of(rig, s), HasSubstr("schedule.spins[0].duration_s"));
  s.spins[0].duration_s = 1.0;
  s.spins[0].rate_radps = 0.0;
  EXPECT_THAT(error_of(rig, s), HasSubstr("schedule.spins[0].rate_radps"));
}

TEST(BadInput, TooLongATrajectory) {
  RigConfig rig;
  ScheduleSpec s;
  s.preset = "fibonacci_100000";
  s.dwell_s = 1000.0;  // 1e11 samples at 1 kHz
  EXPECT_THAT(error_of(rig, s), AllOf(HasSubstr("schedule"), HasSubstr("samples")));
}

TEST(BadInput, SimulateRefusesBeforeBuildingTheWorld) {
  RigConfig rig;
  ScheduleSpec s = explicit_list();
  s.poses[0].up_B = Vec3(0, 0, 2);
  EXPECT_THROW(simulate(rig, s, 1), Error);
}

}  // namespace
