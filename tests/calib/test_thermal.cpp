// known_pose_thermal: the linear model with temperature bias and scale coefficients.
#include <gtest/gtest.h>

#include <cmath>

#include "accelbench/calib/parameters.hpp"
#include "accelbench/calib/thermal.hpp"
#include "accelbench/model/accelerometer.hpp"
#include "accelbench/model/rng.hpp"
#include "synth.hpp"

namespace accelbench::calib {
namespace {

using test::kG;

ThermalModel truth_model() {
  ThermalModel m;
  m.M << 1.003, 0.002, -0.001, 0.0015, 0.998, 0.003, -0.002, 0.001, 1.004;
  m.b_mps2 = Vec3(0.15, -0.1, 0.2);
  m.TB_mps2_per_K = Vec3(1e-3, -0.8e-3, 1.2e-3);
  m.TSF_per_K = Vec3(50e-6, 40e-6, -30e-6);
  return m;
}

// Six positions at each temperature; pose means from the model plus noise of the mean
// (sd σ per sample, n samples).
CalibInput table(const ThermalModel& m, const std::vector<double>& temps_c, double theta0_c, double sigma,
                 double n, std::uint64_t trial) {
  CalibInput in;
  in.theta0_c = theta0_c;
  int idx = 0;
  for (double t : temps_c)
    for (const Vec3& u : test::six_position()) {
      PoseObservation p;
      p.up_B = u;
      p.samples = n;
      p.sd_mps2 = Vec3::Constant(sigma);
      p.temperature_c = t;
      Vec3 e = Vec3::Zero();
      for (int i = 0; i < 3; ++i)
        e(i) = sigma / std::sqrt(n) * model::RandomStream(7, trial, "thermal_test", 3 * idx + i).normal();
      p.mean_mps2 = m.forward(kG * u, t - theta0_c) + e;
      in.poses.push_back(p);
      ++idx;
    }
  return in;
}

TEST(KnownPoseThermal, NoiseFreeRecoversEveryCoefficient) {
  const ThermalModel m = truth_model();
  const CalibInput in = table(m, {25, 45, 5, 35}, 25.0, 0.0, 500, 0);
  CalibInput w = in;
  for (auto& p : w.poses) p.sd_mps2 = Vec3::Constant(0.002);  // weights only
  const Estimate e = known_pose_thermal(w);
  ASSERT_EQ(e.names, thermal_names(false));
  const Eigen::VectorXd want = thermal_vector(m, false);
  for (Eigen::Index j = 0; j < want.size(); ++j)
    EXPECT_NEAR(e.values(j), want(j), 1e-10 * std::max(1.0, std::abs(want(j)))) << e.names[j];
  EXPECT_NEAR(e.linear->b_mps2(1), m.b_mps2(1), 1e-10);
  // θ0 is said in the notes.
  bool said = false;
  for (const auto& n : e.notes) said = said || n.find("theta0 = 25 C (given)") != std::string::npos;
  EXPECT_TRUE(said);
}

TEST(KnownPoseThermal, DefaultReferenceIsTheMeanTemperature) {
  ThermalModel m = truth_model();
  CalibInput in = table(m, {20, 30}, 25.0, 0.0, 500, 0);  // generated about 25 C, the mean
  for (auto& p : in.poses) p.sd_mps2 = Vec3::Constant(0.002);
  in.theta0_c.reset();
  const Estimate e = known_pose_thermal(in);
  EXPECT_NEAR(e.value("b0"), m.b_mps2(0), 1e-10);
  bool said = false;
  for (const auto& n : e.notes)
    said = said || n.find("the mean of the intervals' temperatures") != std::string::npos;
  EXPECT_TRUE(said);
}

// Seeded: the errors scaled by the reported SE have unit variance. With N trials the mean of z²
// (χ²(1) each, variance 2) has sd √(2/N); 4 sd either side.
TEST(KnownPoseThermal, StandardErrorsMatchTheScatter) {
  const ThermalModel m = truth_model();
  const int N = 400;
  const double sigma = 0.02, n = 500;
  const Eigen::VectorXd want = thermal_vector(m, false);
  Eigen::VectorXd z2 = Eigen::VectorXd::Zero(want.size());
  for (int t = 0; t < N; ++t) {
    const Estimate e =
        known_pose_thermal(table(m, {25, 45, 5, 35}, 25.0, sigma, n, static_cast<std::uint64_t>(t)));
    z2 += (e.values - want).cwiseQuotient(e.std_errors()).cwiseAbs2();
  }
  z2 /= N;
  const double tol = 4 * std::sqrt(2.0 / N);
  for (Eigen::Index j = 0; j < z2.size(); ++j) EXPECT_NEAR(z2(j), 1.0, tol) << thermal_names(false)[j];
}

TEST(KnownPoseThermal, CovarianceIsTheInverseInformationAtTheSolution) {
  const ThermalModel m = truth_model();
  const CalibInput in = table(m, {25, 45, 5, 35}, 25.0, 0.02, 500, 3);
  const Estimate e = known_pose_thermal(in);
  std::vector<ThermalPoint> pts;
  for (const auto& p : in.poses)
    pts.push_back({kG * *p.up_B, *p.temperature_c - 25.0, p.samples / p.sd_mps2.array().square()});
  const Eigen::MatrixXd C = thermal_information(m, pts, false).inverse();
  for (Eigen::Index j = 0; j < C.rows(); ++j)
    EXPECT_NEAR(e.covariance(j, j) / C(j, j), 1.0, 1e-3) << e.names[static_cast<std::size_t>(j)];
}

TEST(KnownPoseThermal, OneTemperatureRefusesNamingTheCoefficients) {
  const CalibInput in = table(truth_model(), {30}, 25.0, 0.02, 500, 0);
  try {
    (void)known_pose_thermal(in);
    FAIL() << "no refusal";
  } catch (const Error& ex) {
    const std::string w = ex.what();
    EXPECT_NE(w.find("TB0"), std::string::npos) << w;
    EXPECT_NE(w.find("TSF2"), std::string::npos) << w;
    EXPECT_NE(w.find("span 0 K"), std::string::npos) << w;
    EXPECT_NE(w.find("2 or more distinct temperatures"), std::string::npos) << w;
  }
}

TEST(KnownPoseThermal, TooSmallASpanRefusesWithTheSpanItNeeds) {
  // 0.02 K about 30 C with θ0 = 25 C: TB is confounded with b (inflation ~ (5 / 0.01)²).
  const CalibInput in = table(truth_model(), {29.99, 30.01}, 25.0, 0.02, 500, 0);
  try {
    (void)known_pose_thermal(in);
    FAIL() << "no refusal";
  } catch (const Error& ex) {
    const std::string w = ex.what();
    EXPECT_NE(w.find("not determined"), std::string::npos) << w;
    EXPECT_NE(w.find("a span of about"), std::string::npos) << w;
  }
  // The span it names is enough.
  const CalibInput ok = table(truth_model(), {29.5, 30.5}, 25.0, 0.02, 500, 0);
  EXPECT_NO_THROW((void)known_pose_thermal(ok));
}

TEST(KnownPoseThermal, QuadraticDroppedWithANoteWhenOnlyTwoTemperatures) {
  CalibInput in = table(truth_model(), {15, 35}, 25.0, 0.02, 500, 0);
  in.thermal_quadratic = true;
  const Estimate e = known_pose_thermal(in);
  EXPECT_EQ(e.names.size(), 18u);
  bool noted = false;
  for (const auto& n : e.notes)
    noted = noted || n.find("quadratic temperature terms dropped") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(KnownPoseThermal, QuadraticRecoveredWithFourTemperatures) {
  ThermalModel m = truth_model();
  m.TBq_mps2_per_K2 = Vec3(2e-5, -1e-5, 3e-5);
  m.TSFq_per_K2 = Vec3(1e-6, -2e-6, 0.5e-6);
  CalibInput in = table(m, {25, 45, 5, 35}, 25.0, 0.0, 500, 0);
  for (auto& p : in.poses) p.sd_mps2 = Vec3::Constant(0.002);
  in.thermal_quadratic = true;
  const Estimate e = known_pose_thermal(in);
  ASSERT_EQ(e.names, thermal_names(true));
  const Eigen::VectorXd want = thermal_vector(m, true);
  for (Eigen::Index j = 0; j < want.size(); ++j)
    EXPECT_NEAR(e.values(j), want(j), 1e-9 * std::max(1.0, std::abs(want(j)))) << e.names[j];
  // Without the quadratic option the linear model misfits these data (noise 0.002 per sample).
  in.thermal_quadratic = false;
  EXPECT_TRUE(known_pose_thermal(in).misfit);
}

TEST(KnownPoseThermal, PoseWithoutTemperatureIsAnErrorNamingIt) {
  CalibInput in = table(truth_model(), {20, 30}, 25.0, 0.02, 500, 0);
  in.poses[3].temperature_c.reset();
  try {
    (void)known_pose_thermal(in);
    FAIL();
  } catch (const Error& ex) {
    EXPECT_NE(std::string(ex.what()).find("pose 3 has no temperature"), std::string::npos) << ex.what();
  }
  EXPECT_FALSE(supports("known_pose_thermal", in));
}

TEST(KnownPoseThermal, EstimateEntryPointAndUnits) {
  const CalibInput in = table(truth_model(), {20, 30}, 25.0, 0.02, 500, 0);
  EXPECT_TRUE(supports("known_pose_thermal", in));
  EXPECT_EQ(estimate("known_pose_thermal", in).method, "known_pose_thermal");
  EXPECT_EQ(parameter_unit("TB0"), "m/s^2/K");
  EXPECT_EQ(parameter_unit("TSF2"), "1/K");
  EXPECT_EQ(parameter_unit("TBq1"), "m/s^2/K^2");
  EXPECT_EQ(parameter_unit("TSFq0"), "1/K^2");
}

TEST(KnownPoseThermal, IntervalsCarryTheirMeanTemperature) {
  model::Readings r;
  r.sample_rate_hz = 100;
  for (int k = 0; k < 10; ++k) {
    r.t_ns.push_back(k * 10'000'000);
    r.y_mps2.push_back(Vec3(0, 0, kG));
    r.temperature_c.push_back(20.0 + k);
  }
  const StaticInterval s = summarize(r, 2, 6);
  EXPECT_DOUBLE_EQ(s.temperature_c, 23.5);
  EXPECT_DOUBLE_EQ(*observations({s})[0].temperature_c, 23.5);
  r.temperature_c.clear();
  EXPECT_TRUE(std::isnan(summarize(r, 2, 6).temperature_c));
  EXPECT_FALSE(observations({summarize(r, 2, 6)})[0].temperature_c.has_value());
}

}  // namespace
}  // namespace accelbench::calib
