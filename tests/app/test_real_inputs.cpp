// Recorded files as they come, through the built CLI (ACCELBENCH_EXE): a 16-bit counts file made
// from a simulated trial with a known truth, --rate, imu_tk's calibration file in apply, the gyro
// columns through apply, --no-plots, a byte-order mark, a bursty ten-minute static record, and
// the messages for a directory, binary bytes, an overflowing sample and a pose table with sd = 0.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "accelbench/study/io/readings.hpp"
#include "accelbench/study/io/result.hpp"
#include "accelbench/study/io/writers.hpp"
#include "cli_harness.hpp"

namespace fs = std::filesystem;
using namespace accelbench;
using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

using harness::CliRun;
using harness::q;
CliRun run(const std::string& args) { return harness::run_cli(args); }
fs::path out_dir(const std::string& name) { return harness::fresh_test_dir("real", name); }

// built by appends: GCC 12's -Wrestrict misfires on "'" + std::string at -O2

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}
void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }
json read_json(const fs::path& p) { return json::parse(slurp(p)); }

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> f;
  std::istringstream in(line);
  for (std::string x; std::getline(in, x, ',');) f.push_back(x);
  return f;
}

constexpr double kCountsPerMps2 = 415.0;
constexpr double kOffsetCounts = 33000.0;

/// One simulated trial of the default scenario (20 poses, 100 Hz) and the same readings as an
/// unsigned 16-bit ADC would give them: c = round(33000 + 415 y), in a directory of their own
/// (no injected.yaml beside them).
struct Recorded {
  fs::path dir, imu, schedule, counts;
  study::InjectedTruth truth;
};

const Recorded& recorded() {
  static const Recorded r = [] {
    Recorded x;
    x.dir = out_dir("sim");
    const std::string scenario = std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/seed_3d_dodecahedron.yaml";
    const CliRun sim = run("simulate " + q(scenario) + " --trial 0 --out " + q(x.dir / "sim"));
    EXPECT_EQ(sim.code, 0) << sim.output;
    x.imu = x.dir / "sim" / "imu.csv";
    x.schedule = x.dir / "sim" / "schedule.csv";
    x.truth = study::read_injected_yaml((x.dir / "sim" / "injected.yaml").string());
    fs::create_directories(x.dir / "adc");
    x.counts = x.dir / "adc" / "counts.csv";
    std::string out;
    for (const std::string& l : lines_of(slurp(x.imu))) {
      if (l.empty() || l[0] == '#') {
        out += l + "\n";
        continue;
      }
      const auto f = csv_fields(l);
      out += f[0] + "," + f[1] + "," + f[2] + "," + f[3];
      for (int i = 4; i < 7; ++i) {
        const double c =
            std::clamp(std::round(kOffsetCounts + kCountsPerMps2 * std::stod(f[static_cast<std::size_t>(i)])),
                       0.0, 65535.0);
        out.push_back(',');
        out.append(std::to_string(static_cast<int>(c)));
      }
      out += "\n";
    }
    write(x.counts, out);
    return x;
  }();
  return r;
}

}  // namespace

// ---- counts ----------------------------------------------------------------------------------

TEST(RealInputs, CountsFileCalibratesInCountsAndSaysSo) {
  const Recorded& rec = recorded();
  const fs::path d = out_dir("counts");
  const CliRun cal = run("calibrate --data " + q(rec.counts) + " --units counts --schedule " +
                         q(rec.schedule) + " --method known_pose --no-plots --out " + q(d));
  ASSERT_EQ(cal.code, 0) << cal.output;
  // the table: every bias in counts, every scale in counts/(m/s^2); nothing in m/s^2 alone
  for (const std::string& l : lines_of(cal.output)) {
    if (l.rfind("  M", 0) == 0) {
      EXPECT_THAT(l, HasSubstr(" counts/(m/s^2)")) << l;
    }
    if (l.rfind("  b", 0) == 0) {
      EXPECT_THAT(l, HasSubstr(" counts")) << l;
    }
    if (l.find("m/s^2") != std::string::npos) {
      EXPECT_THAT(l, HasSubstr("counts/(m/s^2)")) << l;
    }
  }
  EXPECT_THAT(cal.output, HasSubstr("residual rms"));
  EXPECT_THAT(cal.output, ::testing::ContainsRegex("residual rms [0-9.e+-]+ counts"));

  const json j = read_json(d / "known_pose.json");
  EXPECT_EQ(j["units"]["readings"], "counts");
  EXPECT_EQ(j["units"]["bias"], "counts");
  EXPECT_EQ(j["units"]["M"], "counts/(m/s^2)");
  EXPECT_EQ(j["parameter_units"]["b1"], "counts");
  EXPECT_EQ(j["source"]["input_units"], "counts");
  EXPECT_EQ(j["source"]["readings_unit"], "counts");
  EXPECT_EQ(read_json(d / "calibration.json")["readings_unit"], "counts");
  // the estimate maps m/s^2 to counts: M = 415 M_true, b = 33000 + 415 b_true (within 4 SE)
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) {
      const double est = j["parameters"]["M"][i][k], se = j["std_errors"]["M"][i][k];
      EXPECT_LT(std::abs(est - kCountsPerMps2 * rec.truth.linear.M(i, k)), 4 * se) << "M" << i << k;
    }
    const double est = j["parameters"]["bias"][i], se = j["std_errors"]["bias"][i];
    EXPECT_LT(std::abs(est - (kOffsetCounts + kCountsPerMps2 * rec.truth.linear.b_mps2(i))), 4 * se)
        << "b" << i;
  }

  const std::string kalibr = slurp(d / "known_pose.imu.yaml");
  EXPECT_THAT(kalibr, HasSubstr("Readings y in counts (raw)"));
  EXPECT_THAT(kalibr, HasSubstr("# counts/sqrt(Hz)"));
  EXPECT_THAT(kalibr, HasSubstr("# counts (not a Kalibr key"));
  EXPECT_THAT(kalibr, Not(HasSubstr("nan")));
  EXPECT_THAT(slurp(d / "known_pose.imu_tk.calib"), HasSubstr("# readings_unit: counts"));

  // apply maps the counts to m/s^2 and says so; its output is the specific force
  const CliRun ap = run("apply --calib " + q(d / "known_pose.json") + " --data " + q(rec.counts) +
                        " --units counts --out " + q(d / "corrected.csv"));
  ASSERT_EQ(ap.code, 0) << ap.output;
  EXPECT_THAT(ap.output, HasSubstr("(readings in counts)"));
  EXPECT_THAT(ap.output, HasSubstr("specific force in m/s^2"));
  const model::Readings f = study::read_euroc((d / "corrected.csv").string());
  Vec3 first_second = Vec3::Zero();
  for (std::size_t k = 0; k < 100; ++k) first_second += f.y_mps2[k] / 100.0;
  EXPECT_NEAR(first_second.norm(), 9.80665, 0.05);  // at rest in the first pose
  // a calibration of counts is not applied to readings read as m/s^2
  const CliRun mixed = run("apply --calib " + q(d / "known_pose.json") + " --data " + q(rec.counts) +
                           " --out " + q(d / "mixed.csv"));
  EXPECT_EQ(mixed.code, 1);
  EXPECT_THAT(mixed.output, HasSubstr("maps readings in counts"));
  EXPECT_THAT(mixed.output, HasSubstr("--units counts"));
}

// ---- apply: imu_tk's file, gyro columns ------------------------------------------------------

TEST(RealInputs, ApplyWithImuTkFileEqualsApplyWithJsonAndKeepsGyroColumns) {
  const Recorded& rec = recorded();
  const fs::path d = out_dir("apply");
  ASSERT_EQ(run("calibrate --data " + q(rec.imu) + " --schedule " + q(rec.schedule) +
                " --method known_pose --no-plots --out " + q(d / "cal"))
                .code,
            0);
  ASSERT_TRUE(fs::exists(d / "cal" / "known_pose.imu_tk.calib"));
  const CliRun a = run("apply --calib " + q(d / "cal" / "known_pose.json") + " --data " + q(rec.imu) +
                       " --out " + q(d / "json.csv"));
  const CliRun b = run("apply --calib " + q(d / "cal" / "known_pose.imu_tk.calib") + " --data " + q(rec.imu) +
                       " --out " + q(d / "imutk.csv"));
  ASSERT_EQ(a.code, 0) << a.output;
  ASSERT_EQ(b.code, 0) << b.output;
  EXPECT_THAT(a.output, HasSubstr("gyro columns as in the input"));
  const auto in = lines_of(slurp(rec.imu)), ja = lines_of(slurp(d / "json.csv")),
             jb = lines_of(slurp(d / "imutk.csv"));
  ASSERT_EQ(in.size(), ja.size());
  ASSERT_EQ(in.size(), jb.size());
  EXPECT_EQ(ja[0], in[0]);  // the EuRoC header
  std::size_t gyro_differs = 0, nonzero_gyro = 0;
  double worst = 0;
  for (std::size_t k = 1; k < in.size(); ++k) {
    const auto fi = csv_fields(in[k]), fa = csv_fields(ja[k]), fb = csv_fields(jb[k]);
    ASSERT_EQ(fa.size(), 7u);
    EXPECT_EQ(fa[0], fi[0]);  // timestamps as in the file
    EXPECT_EQ(fb[0], fi[0]);
    for (std::size_t i = 1; i < 4; ++i) {
      gyro_differs += fa[i] != fi[i] || fb[i] != fi[i];  // the gyro text, character for character
      nonzero_gyro += std::stod(fi[i]) != 0.0;
    }
    for (std::size_t i = 4; i < 7; ++i)
      worst = std::max(worst, std::abs(std::stod(fa[i]) - std::stod(fb[i])));
  }
  EXPECT_EQ(gyro_differs, 0u);
  EXPECT_GT(nonzero_gyro, 100u);  // the simulated rates: a pass-through of zeros would not tell
  EXPECT_LT(worst, 1e-12);        // T K = M^-1 up to rounding
  // the bits of the gyro columns as read back
  study::ReadOptions o;
  o.keep_gyro = true;
  const auto r_in = study::read_recording(rec.imu.string(), study::DataFormat::euroc, o);
  const auto r_out = study::read_recording((d / "json.csv").string(), study::DataFormat::euroc, o);
  EXPECT_EQ(r_in.gyro_radps, r_out.gyro_radps);
}

TEST(RealInputs, ApplyWritesTheInverseModelOfTheCalibrationItReads) {
  // Every output row of `apply` against f = M⁻¹ (y − b) computed here from the input row and the
  // calibration JSON's linear block (an LU solve here), to rounding; the
  // correction is far from the identity. Caught when broken: M applied instead of M⁻¹, the bias subtracted
  // after the inverse, M⁻ᵀ, rows shifted by one.
  const Recorded& rec = recorded();
  const fs::path d = out_dir("apply_inverse");
  ASSERT_EQ(run("calibrate --data " + q(rec.imu) + " --schedule " + q(rec.schedule) +
                " --method known_pose --no-plots --out " + q(d / "cal"))
                .code,
            0);
  const CliRun a = run("apply --calib " + q(d / "cal" / "known_pose.json") + " --data " + q(rec.imu) +
                       " --out " + q(d / "out.csv"));
  ASSERT_EQ(a.code, 0) << a.output;
  const auto cal = study::read_result_json((d / "cal" / "known_pose.json").string());
  const model::Readings in = study::read_euroc(rec.imu.string());
  const model::Readings out = study::read_euroc((d / "out.csv").string());
  ASSERT_EQ(in.size(), out.size());
  ASSERT_GT(in.size(), 1000u);
  // Solved here, not through model::corrected_specific_force (what apply calls).
  const Eigen::PartialPivLU<Mat3> lu(cal.linear.M);
  std::vector<Vec3> expect;
  for (const Vec3& y : in.y_mps2) expect.push_back(lu.solve(y - cal.linear.b_mps2));
  double worst = 0;
  for (std::size_t k = 0; k < in.size(); ++k) {
    ASSERT_EQ(out.t_ns[k], in.t_ns[k]) << "row " << k;
    worst = std::max(worst, (out.y_mps2[k] - expect[k]).norm() / (1.0 + expect[k].norm()));
  }
  EXPECT_LT(worst, 1e-14);
  // The correction is not the identity (else the comparison above would say little).
  EXPECT_GT((in.y_mps2[in.size() / 2] - out.y_mps2[in.size() / 2]).norm(), 0.1);
}

// ---- --no-plots, --rate ----------------------------------------------------------------------

TEST(RealInputs, NoPlotsWritesNoFigure) {
  const Recorded& rec = recorded();
  const fs::path d = out_dir("noplots");
  const std::string args =
      "calibrate --data " + q(rec.imu) + " --schedule " + q(rec.schedule) + " --method known_pose";
  ASSERT_EQ(run(args + " --out " + q(d / "with")).code, 0);
  ASSERT_EQ(run(args + " --no-plots --out " + q(d / "without")).code, 0);
  EXPECT_TRUE(fs::exists(d / "with" / "intervals.dat"));
  for (const auto& e : fs::directory_iterator(d / "without"))
    EXPECT_THAT(e.path().filename().string(), Not(HasSubstr("intervals"))) << e.path();
  EXPECT_TRUE(fs::exists(d / "without" / "known_pose.json"));
}

TEST(RealInputs, RateReplacesRepeatedStamps) {
  const Recorded& rec = recorded();
  const fs::path d = out_dir("rate");
  // the same readings stamped by a clock of 1 s resolution: every stamp repeats 100 times
  std::string text;
  for (const std::string& l : lines_of(slurp(rec.imu))) {
    if (l[0] == '#') {
      text += l + "\n";
      continue;
    }
    const auto comma = l.find(',');
    const long long t = std::stoll(l.substr(0, comma));
    text += std::to_string(t / 1'000'000'000 * 1'000'000'000) + l.substr(comma) + "\n";
  }
  write(d / "coarse.csv", text);
  const std::string base = "calibrate --data " + q(d / "coarse.csv") + " --schedule " + q(rec.schedule) +
                           " --method known_pose --no-plots";
  const CliRun no = run(base + " --out " + q(d / "no"));
  EXPECT_EQ(no.code, 1);
  EXPECT_THAT(no.output, HasSubstr("coarse.csv:3: timestamp 0 ns is not after the previous one"));
  EXPECT_THAT(no.output, HasSubstr("--rate HZ"));
  const CliRun yes = run(base + " --rate 100 --out " + q(d / "yes"));
  ASSERT_EQ(yes.code, 0) << yes.output;
  EXPECT_THAT(yes.output, HasSubstr("duplicate stamp(s)"));
  EXPECT_THAT(yes.output, HasSubstr("stamps replaced by first + index/rate at 100 Hz (--rate)"));
  const json j = read_json(d / "yes" / "known_pose.json");
  EXPECT_EQ(j["source"]["timing"], "rate_option");
  EXPECT_EQ(j["source"]["sample_rate_hz"], 100.0);
  EXPECT_GT(j["source"]["clock"]["duplicates"].get<int>(), 13000);
  EXPECT_EQ(j["source"]["clock"]["clean"], false);
  // the original stamps were index/100 Hz: the same estimate
  ASSERT_EQ(run("calibrate --data " + q(rec.imu) + " --schedule " + q(rec.schedule) +
                " --method known_pose --no-plots --out " + q(d / "orig"))
                .code,
            0);
  EXPECT_EQ(j["parameters"], read_json(d / "orig" / "known_pose.json")["parameters"]);
}

// ---- bursty stamps ---------------------------------------------------------------------------

TEST(RealInputs, BurstyTenMinuteStaticRecordGivesItsStaticInterval) {
  const fs::path d = out_dir("bursty");
  // a 100 Hz sensor at rest for 10 minutes, host stamps in batches every 50-500 ms, 2 ms apart
  std::string text = std::string(study::kEurocHeader) + "\n";
  std::uint64_t lcg = 12345;
  const auto uniform = [&] {
    lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(lcg >> 11) / 9007199254740992.0;
  };
  const auto normal = [&] {  // Box-Muller
    return std::sqrt(-2 * std::log(1 - uniform())) * std::cos(2 * 3.14159265358979 * uniform());
  };
  const long long t0 = 1'700'000'000'000'000'000LL;
  long long host = t0, last = 0;
  std::size_t k = 0;
  const std::size_t n = 60000;
  while (k < n) {
    host = std::max(host + static_cast<long long>((0.05 + 0.45 * uniform()) * 1e9), last + 2'000'000);
    const auto made = std::min(n, static_cast<std::size_t>(static_cast<double>(host - t0) * 1e-7) + 1);
    for (long long j = 0; k < made; ++k, ++j) {
      last = host + j * 2'000'000;
      text += std::to_string(last) + ",0,0,0," + std::to_string(0.3 + 0.02 * normal()) + "," +
              std::to_string(-0.2 + 0.02 * normal()) + "," + std::to_string(9.8 + 0.02 * normal()) + "\n";
    }
  }
  write(d / "bursty.csv", text);
  const CliRun a = run("allan --data " + q(d / "bursty.csv") + " --longest-static --out " + q(d / "allan"));
  ASSERT_EQ(a.code, 0) << a.output;
  EXPECT_THAT(a.output, HasSubstr("warning: the stamps are not a clean sampling clock: bursty stamps"));
  EXPECT_THAT(a.output, HasSubstr("re-timed to a uniform grid at their mean rate"));
  const json j = read_json(d / "allan" / "allan.json");
  EXPECT_NEAR(j["sample_rate_hz"].get<double>(), 100.0, 0.5);  // not the median step's 500 Hz
  EXPECT_GT(j["samples"].get<int>(), 59000);                   // the whole record is one interval
  EXPECT_EQ(j["timing"], "bursty_retimed");
  EXPECT_EQ(j["clock"]["clean"], false);
  EXPECT_NEAR(j["noise_density"][0].get<double>(), 0.02 / std::sqrt(100.0), 0.0004);
}

// ---- byte-order mark, messages ---------------------------------------------------------------

TEST(RealInputs, ByteOrderMarkAccepted) {
  const Recorded& rec = recorded();
  const fs::path d = out_dir("bom");
  write(d / "imu.csv", "\xEF\xBB\xBF" + slurp(rec.imu));
  const CliRun r = run("calibrate --data " + q(d / "imu.csv") + " --schedule " + q(rec.schedule) +
                       " --method known_pose --no-plots --out " + q(d / "cal"));
  ASSERT_EQ(r.code, 0) << r.output;
  write(d / "case1.csv",
        "\xEF\xBB\xBFgx,gy,gz,x,y,z\r\n0,0,1,0,0,0.930700255\r\n0,0,-1,0,0,-1.081450567\r\n");
  const CliRun t =
      run("calibrate --data " + q(d / "case1.csv") + " --units g --method two_point --out " + q(d / "t"));
  ASSERT_EQ(t.code, 0) << t.output;
  EXPECT_NEAR(read_json(d / "t" / "two_point.json")["parameters"]["k"].get<double>(), 1.006075411, 1e-9);
}

TEST(RealInputs, MessagesForDirectoryBinaryOverflowAndZeroSd) {
  const fs::path d = out_dir("messages");
  fs::create_directories(d / "mav0" / "imu0");
  write(d / "mav0" / "imu0" / "data.csv", "0,0,0,0,1,2,3\n");
  const CliRun dir = run("allan --data " + q(d / "mav0") + " --out " + q(d / "o"));
  EXPECT_EQ(dir.code, 1);
  EXPECT_THAT(dir.output, HasSubstr("mav0: is a directory, not a data file; did you mean"));
  EXPECT_THAT(dir.output, Not(HasSubstr("empty")));

  static const char kBinaryLine[] = "\x00\x01\x02\xff\xfe,1,2,3,4,5,6\n";
  write(d / "bin.csv", std::string(kBinaryLine, sizeof kBinaryLine - 1));  // keep the NUL bytes
  const CliRun bin = run("calibrate --data " + q(d / "bin.csv") + " --format euroc --out " + q(d / "o"));
  EXPECT_EQ(bin.code, 1);
  EXPECT_THAT(bin.output,
              HasSubstr("bin.csv:1: field 1 (#timestamp [ns]) is not an integer nanosecond timestamp: "
                        "'\\x00\\x01\\x02\\xff\\xfe'"));
  EXPECT_EQ(bin.output.find('\0'), std::string::npos);
  EXPECT_EQ(bin.output.find('\xff'), std::string::npos);
  const CliRun detect = run("calibrate --data " + q(d / "bin.csv") + " --out " + q(d / "o"));
  EXPECT_THAT(detect.output, HasSubstr("looks like a binary file"));

  write(d / "big.txt", "0 0 0 9.8\n0.01 0 1e308 9.8\n");
  const CliRun big = run("allan --data " + q(d / "big.txt") + " --units g --out " + q(d / "o"));
  EXPECT_EQ(big.code, 1);
  EXPECT_THAT(big.output, HasSubstr("big.txt:2: field 3 (ay) is out of range: '1e308'"));

  write(d / "sd0.csv",
        "gx,gy,gz,x,y,z,n,sd_x,sd_y,sd_z\n0,0,1,0,0,9.8,100,0.01,0.01,0.01\n"
        "0,0,-1,0,0,-9.8,100,0,0.01,0.01\n");
  const CliRun sd = run("calibrate --data " + q(d / "sd0.csv") + " --out " + q(d / "o"));
  EXPECT_EQ(sd.code, 1);
  EXPECT_THAT(sd.output, HasSubstr("sd0.csv:3: pose row 2: sd_x is 0"));
  EXPECT_THAT(sd.output, Not(HasSubstr("no noise information")));
}
