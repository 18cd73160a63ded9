// The single-trial pipeline: detection, association, every method through calib's entry point,
// failures recorded per method without stopping the others.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "accelbench/model/linear.hpp"
#include "accelbench/model/rng.hpp"
#include "accelbench/study/engine/pipeline.hpp"
#include "support/normal_draws.hpp"

using namespace accelbench;
using namespace accelbench::study;
using ::testing::HasSubstr;

namespace {

// The paper's 20 dodecahedron directions (source-paper.md, case 3).
std::vector<Vec3> dodecahedron() {
  const double a = 0.577350269, b = 0.333333333, c = 0.745355992, d = 0.35682209, e = 0.872677996,
               f = 0.934172359, h = 0.127322004, k = 0.666666667;
  std::vector<Vec3> v = {{0, 0, 1},    {a, b, c},    {d, e, b},   {-d, e, b},  {-a, b, c},
                         {-f, -h, b},  {-f, h, -b},  {-a, c, -b}, {0, k, -c},  {a, c, -b},
                         {f, h, -b},   {f, -h, b},   {a, -c, b},  {0, -k, c},  {-a, -c, b},
                         {-d, -e, -b}, {-a, -b, -c}, {0, 0, -1},  {a, -b, -c}, {d, -e, -b}};
  for (auto& x : v) x.normalize();
  return v;
}

struct Synthetic {
  model::Readings readings;
  std::vector<calib::NominalWindow> windows;
  model::LinearCalibration truth;
};

/// Dwell/move schedule at 100 Hz: y = M g up(t) + b + white noise (σ per sample), moves by
/// normalised linear interpolation of the direction (fast enough to be seen as motion).
Synthetic make(const std::vector<Vec3>& dirs, double sigma_mps2, std::uint64_t trial) {
  Synthetic s;
  s.truth.M << 1.006, 0.12, -0.03, -0.05, 0.985, 0.08, 0.02, -0.10, 1.012;
  s.truth.b_mps2 = Vec3(-0.74, 0.40, 0.78);
  const double g = units::kStandardGravity_mps2, rate = 100.0;
  const int dwell = 500, move = 200;
  model::RandomStream rng(7, trial, "test.pipeline");
  std::int64_t k = 0;
  auto push = [&](const Vec3& up) {
    s.readings.t_ns.push_back(k * 10'000'000);
    Vec3 n = test::normal_vec3(rng);
    s.readings.y_mps2.push_back(s.truth.forward(g * up) + sigma_mps2 * n);
    ++k;
  };
  for (std::size_t p = 0; p < dirs.size(); ++p) {
    if (p > 0)
      for (int i = 1; i <= move; ++i) {
        const double u = double(i) / move;
        // a wobbling path: the motion is plainly not static
        Vec3 up =
            ((1 - u) * dirs[p - 1] + u * dirs[p] + 0.3 * std::sin(u * units::kPi) * Vec3(0.3, -0.5, 0.4))
                .normalized();
        push(up);
      }
    calib::NominalWindow w;
    w.up_B = dirs[p];
    w.start_ns = k * 10'000'000;
    for (int i = 0; i < dwell; ++i) push(dirs[p]);
    w.end_ns = (k - 1) * 10'000'000;
    s.windows.push_back(w);
  }
  s.readings.sample_rate_hz = rate;
  return s;
}

}  // namespace

TEST(Pipeline, KnownPoseAndOrientationFreeOnTwentyPoses) {
  const Synthetic s = make(dodecahedron(), 0.098, 0);  // 0.01 g
  PipelineConfig c;
  c.methods = {"known_pose", "orientation_free"};
  c.detector.min_interval_s = 1.0;
  c.detector.trim_s = 0.2;
  const PipelineResult r = run_pipeline(s.readings, &s.windows, c);
  ASSERT_TRUE(r.detect_failure.empty()) << r.detect_failure;
  EXPECT_EQ(r.intervals.size(), 20u);
  ASSERT_EQ(r.outcomes.size(), 2u);
  const MethodOutcome* kp = r.find("known_pose");
  ASSERT_TRUE(kp && kp->ok()) << (kp ? kp->failure : "missing");
  // each of the 12 within 4 standard errors of the truth (seeded; P(all 12 within 4σ) > 0.999)
  const Eigen::VectorXd truth = model::to_vector(s.truth);
  const Eigen::VectorXd se = kp->estimate->std_errors();
  for (int i = 0; i < 12; ++i)
    EXPECT_LT(std::abs(kp->estimate->values(i) - truth(i)), 4 * se(i))
        << kp->estimate->names[static_cast<std::size_t>(i)];
  const MethodOutcome* of = r.find("orientation_free");
  ASSERT_TRUE(of && of->ok()) << (of ? of->failure : "missing");
  const Eigen::Matrix<double, 9, 1> ti = model::intrinsic_of(s.truth).vector();
  const Eigen::VectorXd ose = of->estimate->std_errors();
  for (int i = 0; i < 9; ++i)
    EXPECT_LT(std::abs(of->estimate->values(i) - ti(i)), 4 * ose(i))
        << of->estimate->names[static_cast<std::size_t>(i)];
}

TEST(Pipeline, AllRunsWhatTheDataSupportAndFailuresDoNotStopOthers) {
  const Synthetic s = make(dodecahedron(), 0.05, 1);
  PipelineConfig c;
  c.methods = {"planar_four", "known_pose", "no_such_method", "external:mine"};
  const PipelineResult r = run_pipeline(s.readings, &s.windows, c);
  ASSERT_EQ(r.outcomes.size(), 4u);
  EXPECT_FALSE(r.outcomes[0].ok());  // no ±x pair among the dodecahedron poses (only ±z)
  EXPECT_FALSE(r.outcomes[0].failure.empty());
  EXPECT_TRUE(r.outcomes[1].ok()) << r.outcomes[1].failure;
  EXPECT_FALSE(r.outcomes[2].ok());
  EXPECT_THAT(r.outcomes[2].failure, HasSubstr("no_such_method"));
  EXPECT_THAT(r.outcomes[3].failure, HasSubstr("external"));

  c.methods = {"all"};
  const PipelineResult all = run_pipeline(s.readings, &s.windows, c);
  ASSERT_NE(all.find("known_pose"), nullptr);
  ASSERT_NE(all.find("orientation_free"), nullptr);
  EXPECT_EQ(all.find("planar_four"), nullptr);  // not supported by these poses: not run

  // without nominal poses only the orientation-free method can run
  const PipelineResult blind = run_pipeline(s.readings, nullptr, c);
  ASSERT_FALSE(blind.outcomes.empty());
  for (const auto& o : blind.outcomes) EXPECT_EQ(o.method, "orientation_free");
}

TEST(Pipeline, ExternalHookIsCalled) {
  const Synthetic s = make(dodecahedron(), 0.05, 2);
  PipelineConfig c;
  c.methods = {"external:mine"};
  int calls = 0;
  c.external = [&](const std::string& m, const calib::CalibInput& in, const model::Readings* r) {
    ++calls;
    EXPECT_EQ(m, "external:mine");
    EXPECT_EQ(in.poses.size(), 20u);
    EXPECT_NE(r, nullptr);
    calib::Estimate e;
    e.method = m;
    return e;
  };
  const PipelineResult r = run_pipeline(s.readings, &s.windows, c);
  EXPECT_EQ(calls, 1);
  EXPECT_TRUE(r.outcomes[0].ok());
}

TEST(Pipeline, DetectionFailureFailsEveryMethodWithTheReason) {
  model::Readings r;
  r.sample_rate_hz = 100;
  for (int k = 0; k < 20; ++k) {
    r.t_ns.push_back(k * 10'000'000);
    r.y_mps2.push_back(Vec3(0, 0, 9.8));
  }
  PipelineConfig c;
  c.methods = {"known_pose", "orientation_free"};
  const PipelineResult res = run_pipeline(r, nullptr, c);
  EXPECT_FALSE(res.detect_failure.empty());
  ASSERT_EQ(res.outcomes.size(), 2u);
  for (const auto& o : res.outcomes) EXPECT_THAT(o.failure, HasSubstr("detection failed"));
}

TEST(Pipeline, PaperCaseOneTable) {
  const double g = units::kStandardGravity_mps2;
  std::vector<calib::PoseObservation> poses(2);
  poses[0].mean_mps2 = Vec3(0, 0, 0.930700255 * g);
  poses[0].up_B = Vec3(0, 0, 1);
  poses[1].mean_mps2 = Vec3(0, 0, -1.081450567 * g);
  poses[1].up_B = Vec3(0, 0, -1);
  PipelineConfig c;
  c.methods = {"two_point"};
  c.noise_from_residuals = true;
  const PipelineResult r = run_pipeline_table(poses, c);
  ASSERT_TRUE(r.outcomes[0].ok()) << r.outcomes[0].failure;
  const calib::Estimate& e = *r.outcomes[0].estimate;
  EXPECT_NEAR(e.values(e.index("k")), 1.006075411, 1e-9);
  EXPECT_NEAR(e.values(e.index("b")) / g, -0.075375156, 1e-9);
}

namespace {

// calibrate --antialias: the value's form and each field, refused by name.
TEST(AntialiasOption, ParsesAndRefusesByField) {
  const auto f = accelbench::study::parse_antialias("2,40,1000");
  EXPECT_EQ(f.order, 2);
  EXPECT_EQ(f.bandwidth_hz, 40.0);
  EXPECT_EQ(f.physics_rate_hz, 1000.0);
  EXPECT_EQ(accelbench::study::parse_antialias("0").order, 0);
  EXPECT_EQ(accelbench::study::parse_antialias("1,2.5e1,1e3").bandwidth_hz, 25.0);
  const auto refused = [](const std::string& text, const std::string& what) {
    try {
      accelbench::study::parse_antialias(text);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const accelbench::Error& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("--antialias"));
      EXPECT_THAT(e.what(), ::testing::HasSubstr(what)) << text;
    }
  };
  refused("", "1 field(s)");
  refused("2,40", "2 field(s)");
  refused("2,40,1000,5", "4 field(s)");
  refused("3,40,1000", "ORDER 3: expected 1 or 2");
  refused("1.5,40,1000", "ORDER 1.5");
  refused("0,40,1000", "ORDER 0");
  refused("x,40,1000", "ORDER 'x' is not a finite number");
  refused("2, 40,1000", "BANDWIDTH_HZ ' 40' is not a finite number");
  refused("2,40hz,1000", "BANDWIDTH_HZ '40hz'");
  refused("2,nan,1000", "BANDWIDTH_HZ 'nan'");
  refused("2,40,inf", "PHYSICS_RATE_HZ 'inf'");
  refused("2,40,-1000", "PHYSICS_RATE_HZ -1000: expected > 0");
  refused("2,0,1000", "BANDWIDTH_HZ 0: expected > 0 and below half");
  refused("2,500,1000", "BANDWIDTH_HZ 500");
  refused(std::string("2,4\x01", 4) + ",1000", "\\x01");
}

}  // namespace
