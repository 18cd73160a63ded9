// calibrate --method known_pose_thermal on an imu_tk file with a temperature column, generated
// here with known truth: six faces at four chamber temperatures.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "accelbench/calib/thermal.hpp"
#include "accelbench/model/rng.hpp"
#include "cli_harness.hpp"

using namespace accelbench;
using harness::q;
namespace fs = std::filesystem;

namespace {

calib::ThermalModel truth() {
  calib::ThermalModel m;
  m.M << 1.003, 0.002, -0.001, 0.0015, 0.998, 0.003, -0.002, 0.001, 1.004;
  m.b_mps2 = Vec3(0.15, -0.1, 0.2);
  m.TB_mps2_per_K = Vec3(1e-3, -0.8e-3, 1.2e-3);
  m.TSF_per_K = Vec3(50e-6, 40e-6, -30e-6);
  return m;
}

// 100 Hz; per temperature set the six faces, 4 s each, 1 s moves between them (a great-circle
// turn at constant rate, so the detector sees motion); the temperature steps during the move
// before each set. with_temperature: the fifth column.
void write_file(const fs::path& path, bool with_temperature) {
  const calib::ThermalModel m = truth();
  const double g = units::kStandardGravity_mps2, sigma = 0.003, theta0 = 25.0;
  const std::vector<double> temps = {25, 45, 5, 35};
  const std::vector<Vec3> faces = {Vec3::UnitX(),  -Vec3::UnitX(), Vec3::UnitY(),
                                   -Vec3::UnitY(), Vec3::UnitZ(),  -Vec3::UnitZ()};
  std::ofstream out(path);
  out.precision(17);
  out << "# t ax ay az" << (with_temperature ? " temperature_c" : "") << "\n";
  long k = 0;
  Vec3 prev = faces.back();
  double theta_prev = temps.front();
  const auto emit = [&](const Vec3& u, double theta) {
    Vec3 y = m.forward(g * u, theta - theta0);
    for (int i = 0; i < 3; ++i) y(i) += sigma * model::RandomStream(11, 0, "thermal_cli", 3 * k + i).normal();
    out << k * 0.01 << ' ' << y(0) << ' ' << y(1) << ' ' << y(2);
    if (with_temperature) out << ' ' << theta;
    out << '\n';
    ++k;
  };
  for (double theta : temps)
    for (const Vec3& u : faces) {
      // the move: rotate prev → u about a stable axis (antipodal faces through a third axis)
      Vec3 axis = prev.cross(u);
      double angle = std::atan2(axis.norm(), prev.dot(u));
      if (axis.norm() < 1e-9) axis = prev.unitOrthogonal();
      axis.normalize();
      for (int j = 0; j < 100; ++j) {
        const double s = (j + 0.5) / 100.0;
        const Vec3 v = Eigen::AngleAxisd(angle * s, axis) * prev;
        emit(v, theta_prev + (theta - theta_prev) * s);
      }
      for (int j = 0; j < 400; ++j) emit(u, theta);
      prev = u;
      theta_prev = theta;
    }
}

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(harness::slurp(p)); }

}  // namespace

TEST(ThermalCli, CalibrateRecoversTheTemperatureCoefficientsFromATemperatureColumn) {
  const fs::path dir = harness::fresh_test_dir("thermal", "column");
  const fs::path data = dir / "chamber.txt";
  write_file(data, true);
  const fs::path out = dir / "out";
  const auto r =
      harness::run_cli("calibrate --data " + q(data) +
                       " --format imutk --schedule faces --method known_pose_thermal --theta0-c 25 "
                       "--no-plots --out " +
                       q(out));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("TB0"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("theta0 = 25 C (given)"), std::string::npos) << r.output;
  const auto j = read_json(out / "known_pose_thermal.json");
  ASSERT_TRUE(j.contains("temperature")) << j.dump(1);
  EXPECT_EQ(j["temperature"]["theta0_c"].get<double>(), 25.0);
  const calib::ThermalModel m = truth();
  const Eigen::VectorXd want = calib::thermal_vector(m, false);
  const auto names = calib::thermal_names(false);
  // Every parameter within 4.5 of its SE (18 parameters: a 4.5 SE miss has probability 1e-4).
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto& v = j["values"][names[i]];
    const double est = v["value"].get<double>(), se = v["std_error"].get<double>();
    ASSERT_GT(se, 0.0) << names[i];
    EXPECT_LT(std::abs(est - want(static_cast<Eigen::Index>(i))), 4.5 * se) << names[i];
  }
  EXPECT_EQ(j["temperature"]["coefficients"]["TSF1"]["unit"], "1/K");
  const auto cal = read_json(out / "calibration.json");
  ASSERT_EQ(cal["methods"].size(), 1u);
  EXPECT_EQ(cal["methods"][0]["temperature"]["theta0_c"].get<double>(), 25.0);
  EXPECT_TRUE(cal["methods"][0]["temperature"]["coefficients"].contains("TB2"));
}

TEST(ThermalCli, WithoutTheColumnTheMethodRefusesNamingWhy) {
  const fs::path dir = harness::fresh_test_dir("thermal", "nocolumn");
  const fs::path data = dir / "chamber.txt";
  write_file(data, false);
  const auto r = harness::run_cli(
      "calibrate --data " + q(data) +
      " --format imutk --schedule faces --method known_pose_thermal --no-plots --out " + q(dir / "out"));
  EXPECT_NE(r.output.find("has no temperature"), std::string::npos) << r.output;
}

TEST(ThermalCli, MixedTemperatureColumnIsAnErrorNamingTheLine) {
  const fs::path dir = harness::fresh_test_dir("thermal", "mixed");
  const fs::path data = dir / "mixed.txt";
  {
    std::ofstream o(data);
    o << "0 0 0 9.8 25\n0.01 0 0 9.8 25\n0.02 0 0 9.8\n";
  }
  const auto r =
      harness::run_cli("calibrate --data " + q(data) + " --format imutk --no-plots --out " + q(dir / "out"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("mixed.txt:3"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("temperature"), std::string::npos) << r.output;
}
