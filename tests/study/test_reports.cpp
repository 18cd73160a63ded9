// The report files of allan, tilt and calibrate (study/io/*_report.hpp), from known inputs:
// exact headers, each column against the value it is made from, JSON keys and values.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "accelbench/calib/parameters.hpp"
#include "accelbench/model/rng.hpp"
#include "accelbench/study/io/allan_report.hpp"
#include "accelbench/study/io/calibration_report.hpp"
#include "accelbench/study/io/tilt_report.hpp"
#include "accelbench/study/sys/version.hpp"
#include "support/normal_draws.hpp"

using namespace accelbench;
using namespace accelbench::study;
using ::testing::ElementsAre;

namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::vector<double> numbers_of(const std::string& line) {
  std::vector<double> out;
  std::istringstream in(line);
  for (std::string f; std::getline(in, f, ',');) out.push_back(std::stod(f));
  return out;
}

// Hand-made curves: three axes on one τ grid, distinct values per axis.
AllanAnalysis known_allan() {
  AllanAnalysis a;
  for (std::size_t i = 0; i < 3; ++i) {
    auto& c = a.curves[i];
    c.sample_rate_hz = 100.0;
    c.n = 1000;
    c.m = {1, 2, 4};
    c.tau_s = {0.01, 0.02, 0.04};
    c.adev = {0.1 * (i + 1), 0.07 * (i + 1), 0.05 * (i + 1)};
    c.rel_error = {0.0224, 0.0317, 0.0449};
  }
  a.fits[0].white_noise_density = 0.0099;
  a.fits[1].white_noise_density = 0.0101;
  a.fits[1].bias_instability = 0.002;
  a.fits[1].floor_tau_s = 20.0;
  a.fits[2].random_walk = 3e-4;
  a.fits[2].gauss_markov_sd = 0.004;
  a.fits[2].gauss_markov_tau_s = 5.0;
  return a;
}

model::Readings record(std::size_t n, double rate_hz) {
  model::Readings r;
  r.sample_rate_hz = rate_hz;
  for (std::size_t k = 0; k < n; ++k) {
    r.t_ns.push_back(static_cast<std::int64_t>(k) * static_cast<std::int64_t>(1e9 / rate_hz));
    r.y_mps2.push_back(Vec3(0, 0, 9.8));
  }
  return r;
}

}  // namespace

TEST(AllanReport, CsvHeaderAndRowsAreTheCurves) {
  const AllanAnalysis a = known_allan();
  const auto l = lines_of(allan_csv(a));
  ASSERT_EQ(l.size(), 4u);
  EXPECT_EQ(l[0], "tau_s,adev_x_mps2,adev_y_mps2,adev_z_mps2,rel_error");
  for (std::size_t k = 0; k < 3; ++k) {
    // shortest round-trip decimals: each field reads back to the curve's double exactly
    EXPECT_THAT(numbers_of(l[k + 1]),
                ElementsAre(a.curves[0].tau_s[k], a.curves[0].adev[k], a.curves[1].adev[k],
                            a.curves[2].adev[k], a.curves[0].rel_error[k]))
        << l[k + 1];
  }
}

TEST(AllanReport, CsvRowsMatchModelCurvesOfARecord) {
  model::Readings r = record(4096, 200.0);
  model::RandomStream rng(3, 0, "test.reports.allan");
  for (auto& y : r.y_mps2) y += 0.01 * test::normal_vec3(rng);
  const AllanAnalysis a = analyse_allan(r, 2);
  const auto curves = model::allan_deviation(r, 2);
  const auto l = lines_of(allan_csv(a));
  ASSERT_EQ(l.size(), curves[0].tau_s.size() + 1);
  for (std::size_t k = 0; k < curves[0].tau_s.size(); ++k)
    EXPECT_THAT(numbers_of(l[k + 1]), ElementsAre(curves[0].tau_s[k], curves[0].adev[k], curves[1].adev[k],
                                                  curves[2].adev[k], curves[0].rel_error[k]));
  for (std::size_t i = 0; i < 3; ++i) {
    const model::NoiseFit f = model::fit_noise(curves[i]);
    EXPECT_EQ(a.fits[i].white_noise_density, f.white_noise_density) << i;
    EXPECT_EQ(a.fits[i].random_walk, f.random_walk) << i;
  }
}

TEST(AllanReport, JsonTermsPerAxisNullWhereNotSeen) {
  const AllanAnalysis a = known_allan();
  const model::Readings r = record(11, 100.0);
  const nlohmann::json j = allan_json(a, r, "dir/imu.csv");
  const auto axes = [&](const char* key) { return j.at(key).dump(); };
  EXPECT_EQ(axes("noise_density"), "[0.0099,0.0101,null]");
  EXPECT_EQ(axes("bias_instability"), "[null,0.002,null]");
  EXPECT_EQ(axes("bias_floor_tau_s"), "[null,20.0,null]");
  EXPECT_EQ(axes("random_walk"), "[null,null,0.0003]");
  EXPECT_EQ(axes("gauss_markov_sd"), "[null,null,0.004]");
  EXPECT_EQ(axes("gauss_markov_tau_s"), "[null,null,5.0]");
  EXPECT_EQ(j.at("units").at("noise_density"), "m/s^2/sqrt(Hz)");
  EXPECT_EQ(j.at("units").at("bias_instability"), "m/s^2");
  EXPECT_EQ(j.at("units").at("random_walk"), "m/s^3/sqrt(Hz)");
  EXPECT_EQ(j.at("units").size(), 6u);
  EXPECT_EQ(j.at("samples"), 11);
  EXPECT_EQ(j.at("sample_rate_hz"), 100.0);
  EXPECT_DOUBLE_EQ(j.at("duration_s").get<double>(), 0.1);
  EXPECT_EQ(j.at("data"), "dir/imu.csv");
  EXPECT_EQ(j.at("accelbench_version"), version());
  EXPECT_TRUE(j.at("convention").is_string());
  EXPECT_EQ(j.size(), 13u);
}

TEST(AllanReport, DurationAndFitLines) {
  EXPECT_EQ(record_duration_s(record(1, 100.0)), 0.0);
  EXPECT_DOUBLE_EQ(record_duration_s(record(101, 100.0)), 1.0);
  // The lines the figure draws: each term alone, as model/allan.hpp reads it.
  EXPECT_DOUBLE_EQ(model::white_noise_adev(0.01, 4.0), 0.005);
  EXPECT_DOUBLE_EQ(model::flicker_floor_adev(0.002), 0.664 * 0.002);
  EXPECT_DOUBLE_EQ(model::random_walk_adev(3e-4, 12.0), 6e-4);
}

TEST(AllanReport, LongestStaticPartIsTheLongestDwell) {
  // Dwells of 3, 8 and 4 s at 100 Hz between wobbling moves of 2 s.
  model::Readings r;
  r.sample_rate_hz = 100.0;
  model::RandomStream rng(5, 0, "test.reports.static");
  std::int64_t k = 0;
  const auto push = [&](const Vec3& f) {
    r.t_ns.push_back(k++ * 10'000'000);
    r.y_mps2.push_back(f + 0.01 * test::normal_vec3(rng));
  };
  const std::vector<Vec3> up = {Vec3::UnitZ(), Vec3::UnitX(), -Vec3::UnitY()};
  const int dwell[3] = {300, 800, 400};
  std::size_t long_begin = 0, long_end = 0;
  for (std::size_t p = 0; p < 3; ++p) {
    if (p > 0)
      for (int i = 1; i <= 200; ++i) {
        const double u = i / 200.0;
        push(9.8 * ((1 - u) * up[p - 1] + u * up[p] + 0.3 * std::sin(u * units::kPi) * Vec3(0.3, -0.5, 0.4))
                       .normalized());
      }
    if (p == 1) long_begin = r.size();
    for (int i = 0; i < dwell[p]; ++i) push(9.8 * up[p]);
    if (p == 1) long_end = r.size();
  }
  const StaticPart s = longest_static_part(r);
  EXPECT_GE(s.interval.begin, long_begin);
  EXPECT_LE(s.interval.end, long_end);
  EXPECT_GT(s.interval.samples, 600u);
  ASSERT_EQ(s.readings.size(), s.interval.samples);
  EXPECT_EQ(s.readings.sample_rate_hz, 100.0);
  EXPECT_EQ(s.readings.t_ns.front(), r.t_ns[s.interval.begin]);
  EXPECT_EQ(s.readings.t_ns.back(), r.t_ns[s.interval.end - 1]);
  EXPECT_EQ(s.readings.y_mps2.back(), r.y_mps2[s.interval.end - 1]);
}

namespace {

constexpr double kDeg = units::kPi / 180.0;

// Specific force at rest for roll r, pitch p (model/inverse.hpp's convention), |f| = g.
Vec3 at_rest(double roll_deg, double pitch_deg) {
  const double r = roll_deg * kDeg, p = pitch_deg * kDeg, g = 9.8;
  return g * Vec3(-std::sin(p), std::sin(r) * std::cos(p), std::cos(r) * std::cos(p));
}

Quat attitude(double roll_deg, double pitch_deg) {
  return Quat(Eigen::AngleAxisd(0.4, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch_deg * kDeg, Vec3::UnitY()) *
              Eigen::AngleAxisd(roll_deg * kDeg, Vec3::UnitX()));
}

struct TiltCase {
  model::LinearCalibration cal;
  std::vector<calib::StaticInterval> intervals;
  TruthTable truth;
};

// Two intervals whose corrected means have tilts (30°, −20°) and (−100°, 45°), the raw means
// y = M f + b of a calibration that is not the identity; the truth sits 1° off in roll in the
// second interval.
TiltCase tilt_case() {
  TiltCase c;
  c.cal.M << 1.01, 0.02, -0.01, 0.0, 0.98, 0.03, 0.01, 0.0, 1.02;
  c.cal.b_mps2 = Vec3(0.2, -0.1, 0.3);
  const double tilts[2][2] = {{30, -20}, {-100, 45}};
  for (int i = 0; i < 2; ++i) {
    calib::StaticInterval iv;
    iv.start_ns = 1'000'000'000 + i * 10'000'000'000LL;
    iv.end_ns = iv.start_ns + 5'000'000'000LL;
    iv.mean_mps2 = c.cal.forward(at_rest(tilts[i][0], tilts[i][1]));
    c.intervals.push_back(iv);
  }
  // Truth rows at 1 s spacing; each interval's midpoint lands on one.
  for (int k = 0; k < 20; ++k) {
    c.truth.t_ns.push_back(k * 1'000'000'000LL);
    c.truth.q_WB.push_back(k < 8 ? attitude(30, -20) : attitude(-99, 45));
  }
  return c;
}

}  // namespace

TEST(TiltReport, ColumnsWithoutTruth) {
  const TiltCase c = tilt_case();
  const TiltReport rep = tilt_report(c.intervals, c.cal);
  ASSERT_EQ(rep.rows.size(), 2u);
  EXPECT_FALSE(rep.with_truth);
  EXPECT_FALSE(rep.rms_before_deg.has_value());
  const auto l = lines_of(tilt_csv(rep));
  ASSERT_EQ(l.size(), 3u);
  EXPECT_EQ(l[0], "interval,start_s,end_s,roll_raw_deg,pitch_raw_deg,roll_cal_deg,pitch_cal_deg");
  const auto r0 = numbers_of(l[1]), r1 = numbers_of(l[2]);
  ASSERT_EQ(r0.size(), 7u);
  EXPECT_EQ(r0[0], 0);
  EXPECT_EQ(r1[0], 1);
  EXPECT_DOUBLE_EQ(r0[1], 1.0);
  EXPECT_DOUBLE_EQ(r0[2], 6.0);
  EXPECT_DOUBLE_EQ(r1[1], 11.0);
  EXPECT_NEAR(r0[5], 30, 1e-9);
  EXPECT_NEAR(r0[6], -20, 1e-9);
  EXPECT_NEAR(r1[5], -100, 1e-9);
  EXPECT_NEAR(r1[6], 45, 1e-9);
  // raw: the tilt of the uncorrected mean
  const model::Tilt raw = model::tilt_of(c.intervals[0].mean_mps2);
  EXPECT_DOUBLE_EQ(r0[3], raw.roll_rad / kDeg);
  EXPECT_DOUBLE_EQ(r0[4], raw.pitch_rad / kDeg);
  EXPECT_GT(std::abs(r0[3] - 30), 0.1);  // the calibration matters

  const nlohmann::json j = tilt_json(rep, "cal/known_pose.json", "known_pose", "sim/imu.csv");
  EXPECT_EQ(j.at("calibration"), "cal/known_pose.json");
  EXPECT_EQ(j.at("method"), "known_pose");
  EXPECT_EQ(j.at("data"), "sim/imu.csv");
  EXPECT_EQ(j.at("intervals"), 2);
  EXPECT_TRUE(j.at("convention").is_string());
  EXPECT_FALSE(j.contains("tilt_error_rms_before_deg"));
  EXPECT_FALSE(j.contains("tilt_error_rms_after_deg"));
}

TEST(TiltReport, ErrorsAgainstTheTruth) {
  const TiltCase c = tilt_case();
  const TiltReport rep = tilt_report(c.intervals, c.cal, &c.truth);
  ASSERT_EQ(rep.rows.size(), 2u);
  const auto l = lines_of(tilt_csv(rep));
  EXPECT_EQ(l[0],
            "interval,start_s,end_s,roll_raw_deg,pitch_raw_deg,roll_cal_deg,pitch_cal_deg,roll_true_deg,"
            "pitch_true_deg,tilt_error_before_deg,tilt_error_after_deg");
  const auto r0 = numbers_of(l[1]), r1 = numbers_of(l[2]);
  ASSERT_EQ(r0.size(), 11u);
  EXPECT_NEAR(r0[7], 30, 1e-9);
  EXPECT_NEAR(r0[8], -20, 1e-9);
  EXPECT_NEAR(r1[7], -99, 1e-9);
  EXPECT_NEAR(r1[8], 45, 1e-9);
  // after: 0 where the truth is the corrected tilt; 1° of roll at 45° pitch is acos(1 - (1 - cos 1°) cos²
  // 45°)
  EXPECT_NEAR(r0[10], 0.0, 1e-6);
  const double expect_after = std::acos(1 - (1 - std::cos(kDeg)) * 0.5) / kDeg;
  EXPECT_NEAR(r1[10], expect_after, 1e-9);
  // before: the angle between the raw and the true up directions
  const Vec3 up_true0 = c.truth.q_WB[0].toRotationMatrix().transpose() * Vec3::UnitZ();
  EXPECT_DOUBLE_EQ(r0[9], model::tilt_error_rad(c.intervals[0].mean_mps2.normalized(), up_true0) / kDeg);
  ASSERT_TRUE(rep.rms_before_deg && rep.rms_after_deg);
  EXPECT_DOUBLE_EQ(*rep.rms_before_deg, std::sqrt((r0[9] * r0[9] + r1[9] * r1[9]) / 2));
  EXPECT_DOUBLE_EQ(*rep.rms_after_deg, std::sqrt((r0[10] * r0[10] + r1[10] * r1[10]) / 2));

  const nlohmann::json j = tilt_json(rep, "c.json", "known_pose", "d.csv");
  EXPECT_EQ(j.at("tilt_error_rms_before_deg").get<double>(), *rep.rms_before_deg);
  EXPECT_EQ(j.at("tilt_error_rms_after_deg").get<double>(), *rep.rms_after_deg);
}

TEST(TiltReport, ZeroMeanHasNoTilt) {
  TiltCase c = tilt_case();
  c.intervals[1].mean_mps2 = Vec3::Zero();
  EXPECT_THROW(tilt_report(c.intervals, c.cal), Error);
}

namespace {

InjectedTruth known_truth() {
  InjectedTruth t;
  t.linear.M << 1.01, 0.02, 0.0, 0.0, 0.99, 0.0, 0.05, 0.0, 1.02;
  t.linear.b_mps2 = Vec3(0.1, 0.2, 0.3);
  t.intrinsic = model::intrinsic_of(t.linear);
  return t;
}

calib::Estimate estimate(const std::string& method, std::vector<std::string> names,
                         std::vector<double> values, std::vector<double> se) {
  calib::Estimate e;
  e.method = method;
  e.names = std::move(names);
  e.values = Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
  const Eigen::VectorXd s =
      Eigen::Map<const Eigen::VectorXd>(se.data(), static_cast<Eigen::Index>(se.size()));
  e.covariance = s.cwiseProduct(s).asDiagonal();
  return e;
}

}  // namespace

TEST(CalibrationReport, ZScoreIsEstimateMinusInjectedOverStdError) {
  const InjectedTruth t = known_truth();
  const calib::Estimate e = estimate("known_pose", {"M00", "M01", "b2", "mystery"},
                                     {1.012, 0.0185, 0.31, 4.0}, {0.001, 0.0005, 0.004, 1.0});
  const auto rows = parameter_rows(e, &t);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].name, "M00");
  EXPECT_EQ(rows[0].value, 1.012);
  EXPECT_DOUBLE_EQ(rows[0].std_error, 0.001);
  EXPECT_EQ(*rows[0].injected, 1.01);
  EXPECT_DOUBLE_EQ(*rows[0].z, (1.012 - 1.01) / 0.001);
  EXPECT_DOUBLE_EQ(*rows[1].z, (0.0185 - 0.02) / 0.0005);
  EXPECT_EQ(*rows[2].injected, 0.3);
  EXPECT_DOUBLE_EQ(*rows[2].z, (0.31 - 0.3) / 0.004);
  EXPECT_NEAR(*rows[2].z, 2.5, 1e-9);
  EXPECT_FALSE(rows[3].injected.has_value());  // the truth does not define it
  EXPECT_FALSE(rows[3].z.has_value());
  EXPECT_EQ(rows[0].unit, "1");
  EXPECT_EQ(rows[2].unit, "m/s^2");
  for (const auto& r : rows) EXPECT_EQ(r.unit, calib::parameter_unit(r.name));
  // Without a truth: estimate, SE and unit only.
  for (const auto& r : parameter_rows(e)) EXPECT_FALSE(r.injected || r.z) << r.name;
}

TEST(CalibrationReport, InjectedValuePerMethod) {
  const InjectedTruth t = known_truth();
  // two_point: k and b of the flipped axis, from the estimate's note or the given axis
  calib::Estimate tp = estimate("two_point", {"k", "b"}, {1.0, 0.0}, {1.0, 1.0});
  tp.notes = {"axis 2: k = (m+ - m-)/(2g), b = (m+ + m-)/2 (source paper, case 1)"};
  auto r = parameter_rows(tp, &t);
  EXPECT_EQ(*r[0].injected, 1.02);
  EXPECT_EQ(*r[1].injected, 0.3);
  r = parameter_rows(tp, &t, 0);
  EXPECT_EQ(*r[0].injected, 1.01);
  EXPECT_EQ(*r[1].injected, 0.1);
  // planar_four: k, b, alpha of an axis with its plane partner
  const calib::Estimate pf = estimate("planar_four", {"k_x", "b_x", "alpha_x", "k_z", "b_z", "alpha_z"},
                                      {1, 0, 0, 1, 0, 0}, {1, 1, 1, 1, 1, 1});
  r = parameter_rows(pf, &t);
  EXPECT_DOUBLE_EQ(*r[0].injected, std::hypot(1.01, 0.0));
  EXPECT_EQ(*r[1].injected, 0.1);
  EXPECT_DOUBLE_EQ(*r[3].injected, std::hypot(1.02, 0.05));
  EXPECT_DOUBLE_EQ(*r[5].injected, std::atan2(0.05, 1.02));
  // orientation_free: the intrinsic set
  const calib::Estimate of =
      estimate("orientation_free", {"gain0", "angle_xy", "angle_yz", "b1"}, {1, 1.5, 1.5, 0}, {1, 1, 1, 1});
  r = parameter_rows(of, &t);
  EXPECT_EQ(*r[0].injected, t.intrinsic.gain(0));
  EXPECT_EQ(*r[1].injected, t.intrinsic.angle_xy_rad);
  EXPECT_EQ(*r[2].injected, t.intrinsic.angle_yz_rad);
  EXPECT_EQ(*r[3].injected, 0.2);
  EXPECT_EQ(r[1].unit, "rad");
}

TEST(CalibrationReport, NoCovarianceGivesNanStdErrorAndZ) {
  const InjectedTruth t = known_truth();
  calib::Estimate e = estimate("known_pose", {"M00", "b0"}, {1.0, 0.1}, {1.0, 1.0});
  e.covariance.resize(0, 0);
  const auto rows = parameter_rows(e, &t);
  EXPECT_TRUE(std::isnan(rows[0].std_error));
  EXPECT_TRUE(std::isnan(*rows[0].z));
  EXPECT_EQ(*rows[1].injected, 0.1);
  // negative rounding on the diagonal is clamped, not a NaN
  e = estimate("known_pose", {"M00"}, {1.0}, {0.0});
  e.covariance(0, 0) = -1e-30;
  EXPECT_EQ(std_errors_of(e)(0), 0.0);
}

TEST(CalibrationReport, SummaryJsonPerMethod) {
  calib::Estimate lin = estimate("known_pose", {"M00"}, {1.0}, {0.1});
  lin.linear = model::LinearCalibration{};
  const calib::Estimate single = estimate("two_point", {"k", "b"}, {1.0, 0.0}, {0.1, 0.1});
  CalibrationRun run;
  run.data = "sim/imu.csv";
  run.format = "euroc";
  run.intervals = 20;
  run.methods = {{"two_point", &single, ""},
                 {"known_pose", &lin, ""},
                 {"planar_four", nullptr, "planar_four: the four positions are needed"}};
  const nlohmann::json j = calibration_json(run);
  EXPECT_EQ(j.at("accelbench_version"), version());
  EXPECT_EQ(j.at("data"), "sim/imu.csv");
  EXPECT_EQ(j.at("format"), "euroc");
  EXPECT_EQ(j.at("intervals"), 20);
  EXPECT_EQ(j.at("detect_failure"), "");
  EXPECT_EQ(j.size(), 6u);
  const auto& m = j.at("methods");
  ASSERT_EQ(m.size(), 3u);
  // each ok method also carries its fit quality and whether it is the primary one (none chosen here)
  nlohmann::json m0 = m[0], m1 = m[1];
  EXPECT_EQ(m0.at("fit_quality"), fit_quality_json(single));
  EXPECT_EQ(m1.at("fit_quality"), fit_quality_json(lin));
  EXPECT_FALSE(m0.at("primary").get<bool>());
  EXPECT_FALSE(m1.at("primary").get<bool>());
  for (auto* x : {&m0, &m1}) x->erase("fit_quality"), x->erase("primary");
  EXPECT_EQ(m0.dump(), R"({"method":"two_point","ok":true,"result":"two_point.json"})");
  EXPECT_EQ(m1.dump(),
            R"({"kalibr":"known_pose.imu.yaml","method":"known_pose","ok":true,"result":"known_pose.json"})");
  EXPECT_EQ(m[2].dump(),
            R"({"failure":"planar_four: the four positions are needed","method":"planar_four","ok":false})");
  EXPECT_EQ(result_file_name("pose_refine"), "pose_refine.json");
  EXPECT_EQ(kalibr_file_name("pose_refine"), "pose_refine.imu.yaml");
}
