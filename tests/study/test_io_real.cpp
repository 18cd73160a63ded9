// Recorded files as they come: raw counts, clocks that are not clean (jitter, bursts, gaps,
// repeated stamps), --rate, imu_tk's calibration file, a byte-order mark, and the messages for a
// directory, binary bytes, an overflowing sample and a pose table with sd = 0.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "accelbench/calib/intervals.hpp"
#include "accelbench/model/linear.hpp"
#include "accelbench/model/rng.hpp"
#include "accelbench/study/io/calibration_report.hpp"
#include "accelbench/study/io/clock.hpp"
#include "accelbench/study/io/readings.hpp"
#include "accelbench/study/io/result.hpp"
#include "accelbench/study/io/writers.hpp"
#include "accelbench/study/sys/atomic_write.hpp"

namespace fs = std::filesystem;
using namespace accelbench;
using namespace accelbench::study;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

fs::path dir_for(const std::string& name) {
  const fs::path d =
      fs::path(ACCELBENCH_BINARY_DIR) / "test_out" / ("real_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
std::string write(const fs::path& d, const std::string& name, const std::string& text) {
  const std::string p = (d / name).string();
  std::ofstream(p, std::ios::binary) << text;
  return p;
}
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}
const std::string kHdr = std::string(kEurocHeader) + "\n";
constexpr double kG = units::kStandardGravity_mps2;

std::vector<std::int64_t> uniform_stamps(std::size_t n, std::int64_t step_ns = 10'000'000,
                                         std::int64_t t0 = 1'000'000'000) {
  std::vector<std::int64_t> t(n);
  for (std::size_t k = 0; k < n; ++k) t[k] = t0 + static_cast<std::int64_t>(k) * step_ns;
  return t;
}

/// Host stamps of a 100 Hz sensor delivered in batches: every 50-500 ms the samples made since
/// the last batch arrive, stamped 2 ms apart (median step 2 ms, true mean rate 100 Hz).
std::vector<std::int64_t> bursty_stamps(std::size_t n, std::uint64_t seed = 1) {
  model::RandomStream rng(seed, 0, "bursty");
  std::vector<std::int64_t> t;
  const std::int64_t t0 = 1'700'000'000'000'000'000;
  std::int64_t host = t0;
  while (t.size() < n) {
    host += static_cast<std::int64_t>((0.05 + 0.45 * rng.uniform()) * 1e9);
    if (!t.empty()) host = std::max(host, t.back() + 2'000'000);  // a batch is read after the last
    const auto made = static_cast<std::size_t>(static_cast<double>(host - t0) * 1e-9 * 100.0) + 1;
    for (std::int64_t j = 0; t.size() < std::min(made, n); ++j) t.push_back(host + j * 2'000'000);
  }
  return t;
}

/// EuRoC text of a static triad at `up` poses (dwell_s each, 2 s linear moves between), white
/// noise 0.02 m/s², at the given stamps (one per sample).
std::string static_poses_csv(const std::vector<std::int64_t>& t, const std::vector<Vec3>& ups,
                             double dwell_s) {
  model::RandomStream noise(3, 0, "noise");
  std::string s = kHdr;
  const auto n_dwell = static_cast<std::size_t>(dwell_s * 100), n_move = std::size_t{200};
  std::size_t k = 0;
  const auto push = [&](const Vec3& f) {
    if (k >= t.size()) return;
    const Vec3 y = f + 0.02 * Vec3(noise.normal(), noise.normal(), noise.normal());
    s += std::to_string(t[k++]) + ",0,0,0," + std::to_string(y(0)) + "," + std::to_string(y(1)) + "," +
         std::to_string(y(2)) + "\n";
  };
  for (std::size_t p = 0; p < ups.size(); ++p) {
    for (std::size_t j = 0; j < n_dwell; ++j) push(kG * ups[p]);
    if (p + 1 < ups.size())
      for (std::size_t j = 1; j <= n_move; ++j) {
        const double a = static_cast<double>(j) / static_cast<double>(n_move + 1);
        push(kG * ((1 - a) * ups[p] + a * ups[p + 1]).normalized());
      }
  }
  return s;
}

calib::Estimate linear_estimate(const Mat3& M, const Vec3& b) {
  calib::Estimate e;
  e.method = "known_pose";
  const auto& n = model::linear_names();
  e.names.assign(n.begin(), n.end());
  model::LinearCalibration c;
  c.M = M;
  c.b_mps2 = b;
  e.values = model::to_vector(c);
  e.covariance = Eigen::MatrixXd::Identity(12, 12) * 1e-2;
  e.linear = c;
  return e;
}

}  // namespace

// ---- clocks ----------------------------------------------------------------------------------

TEST(ClockStats, UniformStampsAreACleanClock) {
  const ClockStats s = clock_stats(uniform_stamps(1001));
  EXPECT_EQ(s.stamps, 1001u);
  EXPECT_DOUBLE_EQ(s.span_s, 10.0);
  EXPECT_DOUBLE_EQ(s.mean_rate_hz, 100.0);
  EXPECT_DOUBLE_EQ(s.median_rate_hz, 100.0);
  EXPECT_DOUBLE_EQ(s.median_step_s, 0.01);
  EXPECT_EQ(s.jitter_s, 0.0);
  EXPECT_EQ(s.gaps, 0u);
  EXPECT_EQ(s.burst_fraction, 0.0);
  EXPECT_EQ(s.duplicates + s.backwards, 0u);
  EXPECT_FALSE(s.bursty());
  EXPECT_TRUE(s.warnings().empty());
  EXPECT_DOUBLE_EQ(s.sample_rate_hz(), 100.0);
  EXPECT_EQ(clock_json(s).at("clean"), true);
  EXPECT_DOUBLE_EQ(median_rate_hz(uniform_stamps(3)), 100.0);
  EXPECT_EQ(median_rate_hz(uniform_stamps(1)), 0.0);
}

TEST(ClockStats, JitterIsTheRobustSdOfTheSteps) {
  model::RandomStream rng(7, 0, "jitter");
  std::vector<std::int64_t> t = uniform_stamps(20001);
  for (auto& x : t) x += static_cast<std::int64_t>(std::llround(0.5e6 * rng.normal()));  // 0.5 ms sd
  const ClockStats s = clock_stats(t);
  // a step is the difference of two stamps: sd sqrt(2) * 0.5 ms
  EXPECT_NEAR(s.jitter_s, std::sqrt(2.0) * 0.5e-3, 0.03e-3);
  EXPECT_NEAR(s.median_rate_hz, 100.0, 0.1);
  EXPECT_TRUE(s.warnings().empty()) << s.warnings().front();  // 7 % of the step: still clean
  // more jitter: 2 ms sd -> 28 % of the step
  model::RandomStream rng2(8, 0, "jitter");
  std::vector<std::int64_t> u = uniform_stamps(20001);
  for (auto& x : u) x += static_cast<std::int64_t>(std::llround(2e6 * rng2.normal()));
  const ClockStats j = clock_stats(u);
  // The robust sd of 20,000 steps has an sd of 0.027 ms here (400 seeds): 0.1 ms is 3.7 of them.
  EXPECT_NEAR(j.jitter_s, std::sqrt(2.0) * 2e-3, 0.1e-3);
  // The warning gives the jitter measured, and its share of the step.
  EXPECT_THAT(j.warnings(), ::testing::Contains(
                                ::testing::AllOf(HasSubstr(fmt::format("jitter {:.3g} ms", j.jitter_s * 1e3)),
                                                 HasSubstr("% of the median step"))));
}

TEST(ClockStats, BurstyStampsUseTheMeanRate) {
  const ClockStats s = clock_stats(bursty_stamps(60000));
  EXPECT_NEAR(s.median_step_s, 0.002, 1e-12);  // the spacing inside a batch
  EXPECT_NEAR(s.mean_rate_hz, 100.0, 0.5);     // what the sensor really does
  EXPECT_GT(s.burst_fraction, 0.8);
  EXPECT_TRUE(s.bursty());
  EXPECT_NEAR(s.sample_rate_hz(), s.mean_rate_hz, 0.0);
  EXPECT_GT(s.gaps, 1000u);
  EXPECT_GT(s.longest_gap_s, 0.04);
  ASSERT_FALSE(s.warnings().empty());
  EXPECT_THAT(s.warnings()[0], HasSubstr("bursty"));
  EXPECT_EQ(clock_json(s).at("clean"), false);
}

TEST(ClockStats, GapsCountedAndLongestGiven) {
  std::vector<std::int64_t> t;
  for (std::int64_t k = 0; k < 10000; ++k)
    if (k % 2000 != 1000 || k == 0) t.push_back(k * 10'000'000);  // drop one sample in five places
  for (std::int64_t k = 10000; k < 12000; ++k) t.push_back(k * 10'000'000 + 2'000'000'000);  // a 2 s hole
  const ClockStats s = clock_stats(t);
  EXPECT_EQ(s.gaps, 6u);
  EXPECT_NEAR(s.longest_gap_s, 2.01, 1e-12);
  EXPECT_DOUBLE_EQ(s.median_rate_hz, 100.0);
  EXPECT_FALSE(s.bursty());
  ASSERT_EQ(s.warnings().size(), 1u);  // longer than 10 steps
  EXPECT_THAT(s.warnings()[0], HasSubstr("6 gap(s)"));
  // single dropped samples alone (0.05 % of the steps, 2 steps long) are a clean clock
  t.resize(10000 - 5);
  EXPECT_TRUE(clock_stats(t).warnings().empty());
}

TEST(ClockStats, DuplicateAndBackwardStamps) {
  std::vector<std::int64_t> t = uniform_stamps(100);
  t[10] = t[9];
  t[50] = t[48];
  const ClockStats s = clock_stats(t);
  EXPECT_EQ(s.duplicates, 1u);
  EXPECT_EQ(s.backwards, 1u);
  const auto w = s.warnings();
  ASSERT_GE(w.size(), 2u);
  EXPECT_THAT(w[0], HasSubstr("1 duplicate"));
  EXPECT_THAT(w[1], HasSubstr("go back in time"));
}

TEST(ClockRetime, RateOptionReplacesTheStampsEvenWhenTheyRepeat) {
  const fs::path d = dir_for("rate");
  // a logger that stamps in whole seconds: many repeats, and one step back
  const std::string p =
      write(d, "dup.csv",
            kHdr +
                "5000000000,0,0,0,0,0,9.8\n5000000000,0,0,0,0,0,9.8\n5000000000,0,0,0,0,0,9.8\n"
                "6000000000,0,0,0,0,0,9.8\n4000000000,0,0,0,0,0,9.8\n");
  EXPECT_THAT(error_of([&] { read_euroc(p); }), HasSubstr("dup.csv:3: timestamp 5000000000 ns is not after"));
  EXPECT_THAT(error_of([&] { read_euroc(p); }), HasSubstr("--rate HZ"));
  ReadOptions o;
  o.rate_hz = 3.0;  // a step of 333,333,333.3 ns
  const Recording r = read_recording(p, DataFormat::euroc, o);
  ASSERT_EQ(r.readings.size(), 5u);
  EXPECT_EQ(r.timing, Timing::rate_option);
  EXPECT_EQ(r.readings.sample_rate_hz, 3.0);
  const std::vector<std::int64_t> want = {5'000'000'000, 5'333'333'333, 5'666'666'667, 6'000'000'000,
                                          6'333'333'333};
  EXPECT_EQ(r.readings.t_ns, want);
  EXPECT_EQ(r.clock.duplicates, 2u);  // of the file's stamps
  EXPECT_EQ(r.clock.backwards, 1u);
  o.rate_hz = -1;
  EXPECT_THAT(error_of([&] { read_recording(p, DataFormat::euroc, o); }),
              HasSubstr("expected a sample rate"));
  std::vector<std::int64_t> big = {9'000'000'000'000'000'000, 0, 0};
  EXPECT_THAT(error_of([&] { retime_uniform(big, 1e-9); }), HasSubstr("largest ns timestamp"));
}

// A ten-minute static record (three poses) with host stamps in bursts: re-timed at the mean rate
// its static intervals are found, each nearly as long as its pose.
TEST(ClockRetime, BurstyStaticRecordYieldsItsStaticIntervals) {
  const fs::path d = dir_for("bursty");
  const std::vector<Vec3> ups = {Vec3::UnitZ(), Vec3::UnitX(), -Vec3::UnitY()};
  const std::vector<std::int64_t> t = bursty_stamps(3 * 19800 + 2 * 200);
  const std::string p = write(d, "bursty.csv", static_poses_csv(t, ups, 198.0));
  ReadOptions o;
  o.retime_bursty = true;
  const Recording r = read_recording(p, DataFormat::euroc, o);
  EXPECT_TRUE(r.clock.bursty());
  EXPECT_EQ(r.timing, Timing::bursty_retimed);
  EXPECT_NEAR(r.readings.sample_rate_hz, 100.0, 0.5);
  EXPECT_EQ(r.readings.t_ns.front(), t.front());  // the origin is the file's first stamp
  const auto iv = calib::detect_static(r.readings, calib::DetectorConfig{});
  ASSERT_EQ(iv.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_GT(iv[k].samples, 19000u) << k;
    EXPECT_LT((iv[k].mean_mps2 - kG * ups[k]).norm(), 0.01) << k;
  }
  // Without re-timing the rate is still the mean one (not the median step's 500 Hz).
  const Recording kept = read_recording(p, DataFormat::euroc);
  EXPECT_EQ(kept.timing, Timing::file);
  EXPECT_EQ(kept.readings.t_ns, t);
  EXPECT_NEAR(kept.readings.sample_rate_hz, 100.0, 0.5);
}

// ---- counts ------------------------------------------------------------------------------

TEST(CountsUnits, RawNumbersKeptAndLabelled) {
  const fs::path d = dir_for("counts");
  const std::string p =
      write(d, "c.csv", kHdr + "0,0.1,0.2,0.3,33012,32950,37070\n10000000,0,0,0,33013,32951,37071\n");
  const InputUnits u = parse_input_units("counts");
  EXPECT_EQ(u.unit, ReadingsUnit::counts);
  EXPECT_EQ(u.scale, 1.0);
  const Recording r = read_recording(p, DataFormat::euroc, read_options_for("counts"));
  EXPECT_EQ(r.unit, ReadingsUnit::counts);
  EXPECT_EQ(r.readings.y_mps2[1], Vec3(33013, 32951, 37071));  // no conversion
  EXPECT_STREQ(unit_label(r.unit), "counts");
  EXPECT_THAT(error_of([] { unit_scale_mps2("counts"); }), HasSubstr("no scale to m/s^2"));
  EXPECT_THAT(error_of([] { parse_input_units("count"); }), HasSubstr("did you mean 'counts'?"));
  EXPECT_EQ(read_options_for("g").unit_mps2, kG);
}

TEST(CountsUnits, ResultKalibrAndTableSayCounts) {
  // 16-bit counts: 415 counts per m/s^2, offset near 33,000 counts
  calib::Estimate e = linear_estimate(415.0 * Mat3::Identity(), Vec3(33000, 32990, 33010));
  calib::StaticInterval iv;
  iv.samples = 100;
  iv.mean_mps2 = Vec3(33000, 33000, 37070);
  iv.sd_mps2 = Vec3(8, 8, 8);
  e.intervals = {iv};
  ResultSource src("c.csv", "euroc", "counts", 100.0, kG);
  src.unit = ReadingsUnit::counts;
  const nlohmann::json j = result_json(e, src);
  EXPECT_EQ(j["units"]["readings"], "counts");
  EXPECT_EQ(j["units"]["bias"], "counts");
  EXPECT_EQ(j["units"]["M"], "counts/(m/s^2)");
  EXPECT_EQ(j["units"]["residual_rms"], "counts");
  EXPECT_EQ(j["parameter_units"]["M00"], "counts/(m/s^2)");
  EXPECT_EQ(j["parameter_units"]["b2"], "counts");
  EXPECT_EQ(j["source"]["readings_unit"], "counts");
  EXPECT_THAT(j.dump(), Not(HasSubstr("\"m/s^2\"")));
  for (const ParameterRow& r : parameter_rows(e, nullptr, -1, ReadingsUnit::counts))
    EXPECT_THAT(r.unit, ::testing::AnyOf("counts", "counts/(m/s^2)")) << r.name;
  EXPECT_EQ(parameter_unit_in("angle_xy", ReadingsUnit::counts), "rad");
  EXPECT_EQ(parameter_unit_in("K2_x", ReadingsUnit::counts), "1/(m/s^2)");
  EXPECT_EQ(parameter_unit_in("b0", ReadingsUnit::mps2), "m/s^2");
  const std::string y = kalibr_imu_yaml(e, 100.0, ReadingsUnit::counts);
  EXPECT_THAT(y, HasSubstr("M in counts per m/s^2, bias in counts"));
  EXPECT_THAT(y, HasSubstr("accelerometer_noise_density: 0.8  # counts/sqrt(Hz)"));  // 8 / sqrt(100)
  EXPECT_THAT(y, HasSubstr("  # counts (not a Kalibr key"));
  EXPECT_THAT(y, Not(HasSubstr("m/s^2/sqrt(Hz)")));
  EXPECT_THAT(imu_tk_calibration(*e.linear, ReadingsUnit::counts, "known_pose"),
              HasSubstr("# readings_unit: counts"));
}

TEST(KalibrFragment, NoNanForWhatWasNotEstimated) {
  calib::Estimate e = linear_estimate(Mat3::Identity() * 1.01, Vec3(0.1, 0.2, 0.3));
  for (const double rate : {0.0, 100.0}) {  // a table (no rate, no intervals) and a time series
    const std::string y = kalibr_imu_yaml(e, rate);
    EXPECT_THAT(y, Not(HasSubstr("nan"))) << y;
    EXPECT_THAT(y, Not(HasSubstr("\n  accelerometer_random_walk:")));
    EXPECT_THAT(y, HasSubstr("Not estimated, so left out: accelerometer_random_walk"));
    EXPECT_THAT(y, HasSubstr("accelerometer_noise_density (no sample rate or no static intervals)"));
  }
}

// ---- imu_tk's calibration file -----------------------------------------------------------

TEST(ImuTkCalibration, RoundTripAndImuTkLayout) {
  const fs::path d = dir_for("imutk_calib");
  model::LinearCalibration c;
  c.M << 1.006, 0.044, -0.07, 0.12, 0.988, 0.026, -0.056, 0.087, 1.021;
  c.b_mps2 = Vec3(0.11, -0.27, 0.35);
  const std::string text = imu_tk_calibration(c, ReadingsUnit::mps2, "known_pose");
  const std::string p = write(d, "known_pose.imu_tk.calib", text);
  // As imu_tk's CalibratedTriad_::load reads it: 21 numbers with >>, row-major T, K, then B.
  std::istringstream in(text);
  double v[21];
  for (double& x : v) ASSERT_TRUE(in >> x);
  Mat3 T, K;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) T(i, j) = v[3 * i + j], K(i, j) = v[9 + 3 * i + j];
  const Vec3 B(v[18], v[19], v[20]);
  EXPECT_EQ(T.diagonal(), Vec3::Ones());
  EXPECT_EQ(K(0, 1) + K(0, 2) + K(1, 0) + K(1, 2) + K(2, 0) + K(2, 1), 0.0);
  EXPECT_EQ(B, c.b_mps2);
  const Vec3 y(0.3, -9.1, 2.2);
  EXPECT_LT((T * K * (y - B) - c.M.inverse() * (y - c.b_mps2)).norm(), 1e-14);

  const CalibrationFile back = read_calibration(p);
  EXPECT_EQ(back.format, "imu_tk");
  EXPECT_EQ(back.method, "known_pose");
  EXPECT_TRUE(back.unit_known);
  EXPECT_EQ(back.unit, ReadingsUnit::mps2);
  EXPECT_EQ(back.linear.b_mps2, c.b_mps2);
  EXPECT_LT((back.linear.M - c.M).cwiseAbs().maxCoeff(), 1e-15);
  // written again from what was read: the same numbers (to the last bits of M⁻¹'s rounding)
  std::istringstream again(imu_tk_calibration(back.linear, back.unit, back.method));
  for (int i = 0; i < 21; ++i) {
    double x = 0;
    ASSERT_TRUE(again >> x);
    EXPECT_NEAR(x, v[i], 4e-16 * std::max(1.0, std::abs(v[i]))) << i;
  }
}

TEST(ImuTkCalibration, AxesSwappedByTheMountingHaveNoImuTkForm) {
  model::LinearCalibration c;
  c.M << 0, 1, 0, -1, 0, 0, 0, 0, 1;  // sensor x along body y: M^-1 has zeros on its diagonal
  EXPECT_THAT(error_of([&] { imu_tk_calibration(c, ReadingsUnit::mps2, "known_pose"); }),
              HasSubstr("zero diagonal"));
  const calib::Estimate e = linear_estimate(c.M, Vec3::Zero());
  CalibrationRun run;
  run.methods = {{"known_pose", &e, ""}, {"pose_refine", &e, ""}};
  run.imu_tk_files = true;
  run.no_imu_tk = {"known_pose"};
  const nlohmann::json j = calibration_json(run);
  EXPECT_FALSE(j["methods"][0].contains("imu_tk"));
  EXPECT_EQ(j["methods"][1]["imu_tk"], "pose_refine.imu_tk.calib");
}

TEST(ImuTkCalibration, ReadsImuTksOwnFileAndRejectsOthers) {
  const fs::path d = dir_for("imutk_own");
  // what imu_tk's save writes (Eigen's stream format, 6 significant digits), no comments
  const std::string p =
      write(d, "acc.calib",
            "        1  0.00930757 -0.00144413\n        0          1   0.0185458\n        0          0  "
            "        1\n\n  0.00240188           0           0\n          0  0.00239674           0\n   "
            "       0           0  0.00241349\n\n 33123.1\n 32960.4\n 33270.9\n\n");
  const CalibrationFile f = read_calibration(p);
  EXPECT_FALSE(f.unit_known);
  EXPECT_EQ(f.method, "imu_tk");
  EXPECT_NEAR(f.linear.M(0, 0), 1.0 / 0.00240188, 1e-6);
  EXPECT_EQ(f.linear.b_mps2, Vec3(33123.1, 32960.4, 33270.9));
  const std::string short_file = write(d, "short.calib", "1 0 0\n0 1 0\n");
  EXPECT_THAT(error_of([&] { read_calibration(short_file); }), HasSubstr("6 numbers, expected 21"));
  const std::string junk = write(d, "junk.calib", "1 0 0 x\n");
  EXPECT_THAT(error_of([&] { read_calibration(junk); }),
              HasSubstr("junk.calib:1: not an imu_tk calibration: 'x'"));
  const std::string zero = write(d, "zero.calib", "1 0 0 0 1 0 0 0 1\n0 0 0 0 1 0 0 0 1\n0 0 0\n");
  EXPECT_THAT(error_of([&] { read_calibration(zero); }), HasSubstr("not invertible"));
}

// ---- byte-order mark ---------------------------------------------------------------------

TEST(ByteOrderMark, AcceptedAtTheStartOfEveryDataFile) {
  const fs::path d = dir_for("bom");
  const std::string bom = "\xEF\xBB\xBF";
  const auto e = read_euroc(write(d, "e.csv", bom + kHdr + "0,0,0,0,1,2,3\n10000000,0,0,0,1,2,3\n"));
  EXPECT_EQ(e.size(), 2u);
  const auto e2 =
      read_euroc(write(d, "e2.csv", bom + "0,0,0,0,1,2,3\r\n10000000,0,0,0,1,2,3\r\n"));  // no header
  EXPECT_EQ(e2.t_ns[0], 0);
  EXPECT_EQ(read_imutk(write(d, "i.txt", bom + "0 1 2 3\n0.01 1 2 3\n")).size(), 2u);
  const std::string table = write(d, "t.csv", bom + "gx,gy,gz,x,y,z\n0,0,1,0,0,1\n");
  EXPECT_EQ(read_pose_table(table).size(), 1u);
  EXPECT_EQ(detect_data_format(table), DataFormat::table);
  EXPECT_EQ(detect_data_format(write(d, "h.csv", bom + kHdr + "0,0,0,0,1,2,3\n")), DataFormat::euroc);
  sim::NominalSchedule n;
  n.poses.push_back({Vec3(0, 0, 1), Quat::Identity(), 0, 10});
  EXPECT_EQ(read_schedule_csv(write(d, "s.csv", bom + schedule_csv(n))).size(), 1u);
  // only at the start: elsewhere it is a malformed field
  EXPECT_THAT(
      error_of([&] { read_euroc(write(d, "mid.csv", kHdr + "0,0,0,0,1,2,3\n" + bom + "1,0,0,0,1,2,3\n")); }),
      HasSubstr(
          "mid.csv:3: field 1 (#timestamp [ns]) is not an integer nanosecond timestamp: '\\xef\\xbb\\xbf1'"));
}

// ---- messages ----------------------------------------------------------------------------

TEST(ReaderMessages, ADirectoryIsCalledADirectory) {
  const fs::path d = dir_for("dir");
  fs::create_directories(d / "mav0" / "imu0");
  write(d / "mav0" / "imu0", "data.csv", kHdr + "0,0,0,0,1,2,3\n");
  const std::string m = error_of([&] { detect_data_format(d.string()); });
  EXPECT_THAT(m, HasSubstr(d.string() + ": is a directory, not a data file"));
  EXPECT_THAT(m, HasSubstr("did you mean '" + (d / "mav0" / "imu0" / "data.csv").string() + "'?"));
  EXPECT_THAT(m, Not(HasSubstr("empty")));
  EXPECT_THAT(error_of([&] { read_euroc((d / "mav0").string()); }), HasSubstr("is a directory"));
  EXPECT_THAT(error_of([&] { read_pose_table(d.string()); }), HasSubstr("is a directory"));
  EXPECT_THAT(error_of([&] { read_calibration(d.string()); }), HasSubstr("is a directory"));
}

TEST(ReaderMessages, BinaryBytesAreEscapedAndTruncated) {
  const fs::path d = dir_for("binary");
  std::string bytes =
      "\x7f"
      "ELF\x02\x01\x01";
  bytes += std::string("\x00\x00\x00\xff\xfe", 5) + std::string(200, 'A') + ",1,2,3,4,5,6\n";
  const std::string p = write(d, "bin.csv", bytes);
  for (const std::string& m : {error_of([&] { read_euroc(p); }), error_of([&] { detect_data_format(p); }),
                               error_of([&] { read_imutk(p); }), error_of([&] { read_pose_table(p); })}) {
    EXPECT_THAT(m, HasSubstr("bin.csv:1"));
    EXPECT_EQ(m.find('\0'), std::string::npos) << m;
    EXPECT_EQ(m.find('\xff'), std::string::npos) << m;
    EXPECT_LT(m.size(), 400u) << m;
  }
  EXPECT_THAT(error_of([&] { read_euroc(p); }),
              HasSubstr("'\\x7fELF\\x02\\x01\\x01\\x00\\x00\\x00\\xff\\xfeAAAA"));
  EXPECT_THAT(error_of([&] { read_euroc(p); }), HasSubstr("AAA...'"));
  EXPECT_THAT(error_of([&] { detect_data_format(p); }), HasSubstr("looks like a binary file"));
  // a line with no end in sight is not text
  const std::string longline = write(d, "long.csv", std::string((1u << 20) + 10, '7'));
  EXPECT_THAT(error_of([&] { read_euroc(longline); }),
              HasSubstr("long.csv:1: line longer than 1048576 bytes"));
}

TEST(ReaderMessages, OverflowingSampleNamesFileLineAndField) {
  const fs::path d = dir_for("overflow");
  const std::string p = write(d, "big.csv", kHdr + "0,0,0,0,1,2,3\n10000000,0,0,0,1,1e308,3\n");
  EXPECT_THAT(error_of([&] { read_euroc(p); }),
              HasSubstr("big.csv:3: field 6 (a_RS_S_y [m s^-2]) is out of range: '1e308'"));
  EXPECT_THAT(error_of([&] { read_euroc(p, read_options_for("g")); }),
              HasSubstr("after the conversion to m/s^2"));
  const std::string q = write(d, "huge.txt", "0 1 2 3\n0.01 1 2 1e999\n");
  EXPECT_THAT(error_of([&] { read_imutk(q); }),
              HasSubstr("huge.txt:2: field 4 (az) is out of range (beyond the largest double): '1e999'"));
  const std::string t = write(d, "t.csv", "gx,gy,gz,x,y,z\n0,0,1,0,0,1e300\n");
  EXPECT_THAT(error_of([&] { read_pose_table(t); }), HasSubstr("t.csv:2: field 6 (z) is out of range"));
  // an underflow is a (tiny) number, not an error
  const std::string u = write(d, "tiny.txt", "0 1 2 3\n0.01 1 2 1e-400\n");
  EXPECT_EQ(read_imutk(u).y_mps2[1](2), 0.0);
}

TEST(ReaderMessages, PoseTableWithZeroSdNamesTheRow) {
  const fs::path d = dir_for("sd0");
  const std::string p = write(d, "t.csv",
                              "gx,gy,gz,x,y,z,n,sd_x,sd_y,sd_z\n0,0,1,0,0,9.8,100,0.01,0.01,0.01\n"
                              "0,0,-1,0,0,-9.8,100,0.01,0,0.01\n");
  const std::string m = error_of([&] { read_pose_table(p); });
  EXPECT_THAT(m, HasSubstr("t.csv:3: pose row 2: sd_y is 0: a standard deviation must be > 0"));
  EXPECT_THAT(m, Not(HasSubstr("no sd")));
  ReadOptions skip;
  skip.skip_bad_lines = true;
  ReadReport rep;
  EXPECT_EQ(read_pose_table(p, skip, &rep).size(), 1u);
  EXPECT_EQ(rep.skipped, 1u);
}

TEST(StreamingReader, ReservesFromTheFileSizeAndReadsEveryLine) {
  const fs::path d = dir_for("stream");
  model::Readings r;
  for (int k = 0; k < 200000; ++k) {  // ~ 8 MB: several buffers, lines across their ends
    r.t_ns.push_back(k * 5'000'000LL);
    r.y_mps2.push_back(Vec3(1e-3 * k, -0.5 + 1.0 / (k + 3), 9.80665 + k * 1e-9));
  }
  const std::string p = (d / "imu.csv").string();
  write_euroc_file(p, r);
  EXPECT_EQ(read_file(p), euroc_csv(r));  // the streamed writer writes the same text
  const model::Readings back = read_euroc(p);
  ASSERT_EQ(back.size(), r.size());
  EXPECT_EQ(back.t_ns, r.t_ns);
  EXPECT_EQ(back.y_mps2, r.y_mps2);
  EXPECT_DOUBLE_EQ(back.sample_rate_hz, 200.0);
  // The reserve is the file's line count within a few per cent: no doubling of the arrays.
  EXPECT_GE(back.y_mps2.capacity(), r.size());
  EXPECT_LT(static_cast<double>(back.y_mps2.capacity()), 1.1 * static_cast<double>(r.size()));
}
