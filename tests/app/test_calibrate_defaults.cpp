// `accelbench calibrate` as a user runs it on a recording, through the built CLI
// (ACCELBENCH_EXE), on readings synthesised with a known truth (calib/synth.hpp): the default
// method (the model ladder; with known poses every supported method as well and a primary
// result), --schedule faces, a disturbed pose with --robust and --exclude-flagged, a
// nonlinearity giving a misfit and scaled standard errors, the residual table and verdict in
// calibration.json, and --no-plots. Every recording is seeded; the tolerances are from the
// standard errors the run itself reports.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "accelbench/model/linear.hpp"
#include "accelbench/sim/schedule.hpp"
#include "accelbench/study/io/writers.hpp"
#include "calib/synth.hpp"
#include "cli_harness.hpp"

namespace fs = std::filesystem;
using namespace accelbench;
using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;
namespace synth = accelbench::calib::test;

namespace {

using harness::CliRun;
using harness::q;
CliRun run(const std::string& args) { return harness::run_cli(args); }
fs::path out_dir(const std::string& name) { return harness::fresh_test_dir("caldef", name); }

json read_json(const fs::path& p) {
  std::ifstream f(p);
  return json::parse(f);
}

/// A recording of the given directions: dwell 4 s, σ = 0.02 m/s² per sample at 100 Hz.
synth::SynthSpec spec_of(const std::vector<Vec3>& dirs, const model::Deterministic& det, std::uint64_t seed) {
  synth::SynthSpec s;
  s.up_B = dirs;
  s.det = det;
  s.dwell_s = 4.0;
  s.transition_s = 1.5;
  s.sigma_mps2 = Vec3::Constant(0.02);
  s.seed = seed;
  return s;
}

/// Writes imu.csv (and schedule.csv with the dwell windows) into dir.
fs::path write_recording(const fs::path& dir, const synth::Synth& x) {
  study::write_euroc_file((dir / "imu.csv").string(), x.readings);
  sim::NominalSchedule nominal;
  for (const auto& w : x.windows) {
    sim::NominalPose p;
    p.up_B = w.up_B;
    p.dwell_start_ns = w.start_ns;
    p.dwell_end_ns = w.end_ns;
    nominal.poses.push_back(p);
  }
  std::ofstream(dir / "schedule.csv") << study::schedule_csv(nominal);
  return dir / "imu.csv";
}

/// Orthogonal rows (per-axis gain and a mounting rotation): bias_gain is the right rung.
model::Deterministic orthogonal() {
  model::Deterministic d;
  d.K0_mps2 = Vec3(0.05, -0.12, 0.08);
  d.M_dev = Vec3(0.004, -0.006, 0.0075).asDiagonal();
  d.C_SB_rotvec_rad = Vec3(0.01, -0.02, 0.015);
  return d;
}

const json* method_entry(const json& cal, const std::string& m) {
  for (const auto& e : cal["methods"])
    if (e["method"] == m) return &e;
  return nullptr;
}

/// The largest |estimate − truth| / SE over the bias_gain rung's parameters (per-axis gains =
/// row norms of M, biases), with the white covariance (scaled: the primary one).
double max_z_bias_gain(const json& r, const model::Deterministic& det, bool scaled) {
  const model::LinearCalibration t = model::linear_part(det);
  const auto& order = r["covariance"]["order"];
  const auto& cov = scaled ? r["covariance_scaled"]["matrix"] : r["covariance"]["matrix"];
  EXPECT_EQ(order.size(), 6u) << r.dump();
  double worst = 0.0;
  for (std::size_t i = 0; i < order.size(); ++i) {
    const std::string name = order[i];
    const double se = std::sqrt(static_cast<double>(cov[i][i]));
    const double est = r["values"][name]["value"];
    const double truth = name.rfind("gain", 0) == 0 ? t.M.row(static_cast<int>(name[4] - '0')).norm()
                                                    : t.b_mps2(static_cast<int>(name[1] - '0'));
    worst = std::max(worst, std::abs(est - truth) / se);
  }
  return worst;
}

}  // namespace

// ---- the default method ----------------------------------------------------------------------

TEST(CalibrateDefaults, SixFacesWithARepeatGiveTheBiasGainRungAndSayWhy) {
  const fs::path d = out_dir("six");
  auto dirs = synth::six_position();
  dirs.push_back(dirs[4]);  // +z again
  const fs::path imu = write_recording(d, synth::synthesize(spec_of(dirs, orthogonal(), 11)));
  const CliRun cal = run("calibrate --data " + q(imu) + " --no-plots --out " + q(d / "cal"));
  ASSERT_EQ(cal.code, 0) << cal.output;
  EXPECT_THAT(cal.output, HasSubstr("rung bias_gain (6 parameters, 6 directions) SELECTED"));
  EXPECT_THAT(cal.output, HasSubstr("rung bias_gain_orthogonality (9 parameters, 6 directions)"));
  EXPECT_THAT(cal.output, Not(HasSubstr("FAILED")));
  EXPECT_THAT(cal.output, Not(HasSubstr("undetermined:")));
  // the check names the parameters that rest on one pose (each face seen once or twice)
  EXPECT_THAT(cal.output, ::testing::ContainsRegex("check: gain[0-2], b[0-2] rest on pose [0-9]"));
  const json c = read_json(d / "cal" / "calibration.json");
  ASSERT_EQ(c["methods"].size(), 1u) << c.dump(2);
  const json& m = c["methods"][0];
  EXPECT_EQ(m["method"], "orientation_free_ladder");
  EXPECT_TRUE(m["primary"].get<bool>());
  EXPECT_EQ(c["primary"]["method"], "orientation_free_ladder");
  const json& ms = m["fit_quality"]["model_selection"];
  EXPECT_EQ(ms["selected"], "bias_gain");
  ASSERT_EQ(ms["rungs"].size(), 2u);
  EXPECT_FALSE(ms["rungs"][1]["fitted"].get<bool>());
  EXPECT_THAT(ms["rungs"][1]["reason"].get<std::string>(), HasSubstr("9"));  // needs 9 directions
  const json r = read_json(d / "cal" / "orientation_free_ladder.json");
  EXPECT_EQ(r["fit_quality"]["parameters"], 6);
}

TEST(CalibrateDefaults, NineOrMoreDirectionsSelectTheRungTheDataNeed) {
  // Non-orthogonality of a few mrad: 9-parameter rung. Orthogonal rows: 6-parameter rung.
  model::Deterministic nonorth = orthogonal();
  nonorth.M_dev(0, 1) = 0.004;
  nonorth.M_dev(1, 2) = -0.003;
  nonorth.M_dev(0, 2) = 0.0035;
  for (const bool inject : {true, false}) {
    const fs::path d = out_dir(inject ? "nonorth" : "orth");
    const fs::path imu = write_recording(
        d, synth::synthesize(spec_of(synth::dodecahedron(), inject ? nonorth : orthogonal(), 5)));
    const CliRun cal = run("calibrate --data " + q(imu) + " --no-plots --out " + q(d / "cal"));
    ASSERT_EQ(cal.code, 0) << cal.output;
    const json c = read_json(d / "cal" / "calibration.json");
    const json* m = method_entry(c, "orientation_free_ladder");
    ASSERT_TRUE(m) << c.dump(2);
    const json& ms = (*m)["fit_quality"]["model_selection"];
    EXPECT_EQ(ms["selected"], inject ? "bias_gain_orthogonality" : "bias_gain") << cal.output;
    EXPECT_TRUE(ms["rungs"][1]["fitted"].get<bool>());
    const double p = ms["rungs"][1]["test_p_value"];
    if (inject)
      EXPECT_LT(p, 1e-6);  // three angles of 3-4 mrad against an SE of about 0.1 mrad
    else
      EXPECT_GT(p, 0.01);
    EXPECT_THAT(cal.output, HasSubstr(" test statistic "));
    EXPECT_EQ((*m)["fit_quality"]["parameters"], inject ? 9 : 6);
  }
}

TEST(CalibrateDefaults, KnownPosesRunEveryMethodAndTheLadderAndNameThePrimary) {
  const fs::path d = out_dir("known");
  const fs::path imu =
      write_recording(d, synth::synthesize(spec_of(synth::dodecahedron(), synth::linear_sensor(), 9)));
  const CliRun cal = run("calibrate --data " + q(imu) + " --schedule " + q(d / "schedule.csv") +
                         " --no-plots --out " + q(d / "cal"));
  ASSERT_EQ(cal.code, 0) << cal.output;
  const json c = read_json(d / "cal" / "calibration.json");
  ASSERT_TRUE(method_entry(c, "known_pose"));
  ASSERT_TRUE(method_entry(c, "orientation_free"));
  ASSERT_TRUE(method_entry(c, "orientation_free_ladder"));
  EXPECT_EQ(c["primary"]["method"], "known_pose");  // 12 parameters, consistent
  EXPECT_TRUE((*method_entry(c, "known_pose"))["primary"].get<bool>());
  EXPECT_FALSE((*method_entry(c, "orientation_free_ladder"))["primary"].get<bool>());
  EXPECT_THAT(cal.output, HasSubstr("primary result: known_pose"));
}

// ---- --schedule faces ------------------------------------------------------------------------

TEST(CalibrateDefaults, ScheduleFacesGivesKnownPoseTwelveParametersFromShuffledFaces) {
  const fs::path d = out_dir("faces");
  const std::vector<Vec3> f = synth::six_position();
  const std::vector<Vec3> dirs = {f[4], f[1], f[2], f[5], f[0], f[3], f[4]};  // +z -x +y -z +x -y +z
  const model::Deterministic det = synth::linear_sensor();
  const fs::path imu = write_recording(d, synth::synthesize(spec_of(dirs, det, 21)));
  const CliRun cal = run("calibrate --data " + q(imu) + " --schedule faces --no-plots --out " + q(d / "cal"));
  ASSERT_EQ(cal.code, 0) << cal.output;
  EXPECT_THAT(cal.output, HasSubstr("faces: 7 intervals on 6 faces"));
  const json c = read_json(d / "cal" / "calibration.json");
  EXPECT_EQ(c["faces"]["counts"]["+z"], 2);
  EXPECT_TRUE(c["faces"]["missing"].empty());
  ASSERT_TRUE(method_entry(c, "known_pose"));
  ASSERT_TRUE((*method_entry(c, "known_pose"))["ok"].get<bool>()) << c.dump(2);
  const json r = read_json(d / "cal" / "known_pose.json");
  EXPECT_EQ(r["fit_quality"]["parameters"], 12);
  const model::LinearCalibration t = model::linear_part(det);
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) {
      const double est = r["parameters"]["M"][i][k], se = r["std_errors"]["M"][i][k];
      EXPECT_LT(std::abs(est - t.M(i, k)), 4 * se) << "M" << i << k;
    }
    const double est = r["parameters"]["bias"][i], se = r["std_errors"]["bias"][i];
    EXPECT_LT(std::abs(est - t.b_mps2(i)), 4 * se) << "b" << i;
  }
  // two_point and planar_four ran on the pooled faces too
  EXPECT_TRUE((*method_entry(c, "two_point"))["ok"].get<bool>());
}

TEST(CalibrateDefaults, ScheduleFacesReportsMissingFaces) {
  const fs::path d = out_dir("faces_missing");
  const std::vector<Vec3> f = synth::six_position();
  const fs::path imu =
      write_recording(d, synth::synthesize(spec_of({f[0], f[1], f[4], f[5]}, orthogonal(), 4)));
  const CliRun cal = run("calibrate --data " + q(imu) + " --schedule faces --no-plots --out " + q(d / "cal"));
  EXPECT_THAT(cal.output, HasSubstr("faces: missing +y -y"));
  const json c = read_json(d / "cal" / "calibration.json");
  EXPECT_EQ(c["faces"]["missing"], json({"+y", "-y"}));
}

// ---- a disturbed pose ------------------------------------------------------------------------

namespace {

/// The dodecahedron recording with pose 7's dwell shifted by 0.03 m/s² along its direction
/// (about 25 noise sd of its mean: a bump, or a pose resting on a crumb).
fs::path disturbed_recording(const fs::path& d) {
  synth::Synth x = synth::synthesize(spec_of(synth::dodecahedron(), orthogonal(), 17));
  const auto& w = x.windows[7];
  for (std::size_t k = 0; k < x.readings.size(); ++k)
    if (x.readings.t_ns[k] >= w.start_ns - 500'000'000 && x.readings.t_ns[k] <= w.end_ns + 500'000'000)
      x.readings.y_mps2[k] += 0.03 * w.up_B;
  return write_recording(d, x);
}

}  // namespace

TEST(CalibrateDefaults, DisturbedPoseIsFlaggedNamedAndRobustOrExclusionRecover) {
  const fs::path d = out_dir("disturbed");
  const fs::path imu = disturbed_recording(d);
  const CliRun plain = run("calibrate --data " + q(imu) + " --no-plots --out " + q(d / "plain"));
  ASSERT_EQ(plain.code, 0) << plain.output;
  const json c = read_json(d / "plain" / "calibration.json");
  // the check names the interval: pose 7 (orientation-free: pose k is interval k)
  const json& rows = c["check"]["residuals"]["rows"];
  ASSERT_EQ(rows.size(), 20u) << c.dump(2);
  std::vector<int> flagged;
  for (const auto& r : rows)
    if (r["flagged"].get<bool>()) flagged.push_back(r["interval"]);
  EXPECT_EQ(flagged, std::vector<int>{7}) << plain.output;
  bool printed = false;  // the table's row of pose 7, interval 7, says FLAGGED
  std::istringstream lines(plain.output);
  for (std::string l; std::getline(lines, l);) {
    std::istringstream f(l);
    std::string pose, interval;
    f >> pose >> interval;
    if (pose == "7" && interval == "7" && l.find("FLAGGED") != std::string::npos) printed = true;
  }
  EXPECT_TRUE(printed) << plain.output;
  EXPECT_THAT(plain.output, HasSubstr("interval(s) 7"));
  // the plain fit is pulled away beyond 3 white-noise SE (its misfit makes the scaled SE primary,
  // and those do hold the truth); robust and exclusion bring it back within 3 white SE
  const json pr = read_json(d / "plain" / "orientation_free_ladder.json");
  EXPECT_TRUE(pr["fit_quality"]["misfit"].get<bool>());
  EXPECT_GT(max_z_bias_gain(pr, orthogonal(), false), 3.0);
  EXPECT_LT(max_z_bias_gain(pr, orthogonal(), true), 3.0);
  for (const std::string opt : {"--robust huber", "--exclude-flagged"}) {
    const fs::path o = d / (opt == "--robust huber" ? "huber" : "excl");
    const CliRun cal = run("calibrate --data " + q(imu) + " " + opt + " --no-plots --out " + q(o));
    ASSERT_EQ(cal.code, 0) << cal.output;
    const json r = read_json(o / "orientation_free_ladder.json");
    ASSERT_EQ(r["fit_quality"]["model_selection"]["selected"], "bias_gain") << cal.output;
    EXPECT_LT(max_z_bias_gain(r, orthogonal(), false), 3.0) << opt;
    if (opt == "--exclude-flagged") {
      EXPECT_EQ(r["fit_quality"]["excluded_poses"], json({7}));
      EXPECT_THAT(cal.output, HasSubstr("EXCLUDED"));
    } else {
      EXPECT_THAT(cal.output, HasSubstr("robust loss huber"));
    }
  }
}

// ---- a nonlinearity: misfit and scaled standard errors --------------------------------------

TEST(CalibrateDefaults, NonlinearityGivesMisfitScaledErrorsAndTheTruthWithinThemLeft) {
  const fs::path d = out_dir("nonlinear");
  const model::Deterministic det = synth::linear_sensor();
  synth::Synth x = synth::synthesize(spec_of(synth::dodecahedron(), det, 23));
  // z picks up a cross-coupling of x and y: 0.003 y_x y_y / g (about 0.03 u_x u_y m/s²). Over
  // the dodecahedron (a spherical 5-design) u_x u_y is orthogonal to 1 and u, so the linear
  // model's parameters are not biased by it: it shows only in the residuals.
  const double g = synth::kG;
  for (auto& y : x.readings.y_mps2) y(2) += 0.003 * y(0) * y(1) / g;
  const fs::path imu = write_recording(d, x);
  const CliRun cal = run("calibrate --data " + q(imu) + " --schedule " + q(d / "schedule.csv") +
                         " --method known_pose --no-plots --out " + q(d / "cal"));
  ASSERT_EQ(cal.code, 0) << cal.output;
  const json r = read_json(d / "cal" / "known_pose.json");
  EXPECT_TRUE(r["fit_quality"]["misfit"].get<bool>());
  EXPECT_GT(r["fit_quality"]["chi2_per_dof"].get<double>(), 10.0);
  EXPECT_EQ(r["fit_quality"]["primary_covariance"], "scaled");
  ASSERT_TRUE(r.contains("covariance_scaled"));
  EXPECT_THAT(cal.output, HasSubstr("scaled SE"));
  {  // the printed row of M00 quotes the scaled SE
    std::istringstream lines(cal.output);
    bool seen = false;
    for (std::string l; std::getline(lines, l);) {
      std::istringstream f(l);
      std::string name;
      double value = 0, se = 0;
      if (!(f >> name >> value >> se) || name != "M00") continue;
      const double scaled = std::sqrt(r["covariance_scaled"]["matrix"][0][0].get<double>());
      EXPECT_NEAR(se, scaled, 1e-3 * scaled) << l;
      seen = true;
    }
    EXPECT_TRUE(seen) << cal.output;
  }
  EXPECT_THAT(cal.output, HasSubstr("MISFIT"));
  EXPECT_THAT(cal.output, HasSubstr("nonlinearity or cross-coupling"));
  const model::LinearCalibration t = model::linear_part(det);
  const auto& order = r["covariance_scaled"]["order"];
  const auto& cs = r["covariance_scaled"]["matrix"];
  const auto& cw = r["covariance"]["matrix"];
  const double chi2_dof = r["fit_quality"]["chi2_per_dof"];
  for (std::size_t i = 0; i < order.size(); ++i) {
    const std::string n = order[i];
    const double truth = n[0] == 'M' ? t.M(n[1] - '0', n[2] - '0') : t.b_mps2(n[1] - '0');
    const double err = std::abs(r["values"][n]["value"].get<double>() - truth);
    EXPECT_LT(err, 3 * std::sqrt(cs[i][i].get<double>())) << n;
    EXPECT_NEAR(cs[i][i].get<double>(), chi2_dof * cw[i][i].get<double>(), 1e-9 * cs[i][i].get<double>())
        << n;
  }
}

// ---- the check: residual table, leave-one-out, verdict, figure -------------------------------

TEST(CalibrateDefaults, ResidualTableAndVerdictInCalibrationJsonAndFigureUnlessNoPlots) {
  const fs::path d = out_dir("check");
  const fs::path imu =
      write_recording(d, synth::synthesize(spec_of(synth::dodecahedron(), synth::linear_sensor(), 3)));
  const std::string args = "calibrate --data " + q(imu) + " --schedule " + q(d / "schedule.csv");
  const CliRun with = run(args + " --out " + q(d / "with"));
  ASSERT_EQ(with.code, 0) << with.output;
  const CliRun without = run(args + " --no-plots --out " + q(d / "without"));
  ASSERT_EQ(without.code, 0) << without.output;
  const json c = read_json(d / "without" / "calibration.json");
  ASSERT_TRUE(c.contains("check")) << c.dump(2);
  EXPECT_EQ(c["check"]["method"], c["primary"]["method"]);
  const json& rows = c["check"]["residuals"]["rows"];
  ASSERT_EQ(rows.size(), 20u);
  double ss_before = 0, ss_after = 0;
  for (const auto& r : rows) {
    ss_before += std::pow(r["norm_error_before_sigma"].get<double>(), 2);
    ss_after += std::pow(r["norm_error_after_sigma"].get<double>(), 2);
    EXPECT_TRUE(r["leave_one_out_sigma"].is_number());
    EXPECT_FALSE(r["flagged"].get<bool>());
  }
  // calibrated: norm errors at the noise floor (rms ~ 1 σ); raw: the bias alone is ~ 100 σ
  EXPECT_LT(std::sqrt(ss_after / 20), 2.0);
  EXPECT_GT(std::sqrt(ss_before / 20), 20.0);
  EXPECT_EQ(c["check"]["leave_one_out"]["poses"].size(), 20u);
  EXPECT_TRUE(c["check"]["verdict"]["consistent_with_noise"].get<bool>());
  EXPECT_EQ(c["check"]["verdict"]["limited_by"], "noise");
  EXPECT_FALSE(c["check"]["verdict"]["text"].get<std::string>().empty());
  EXPECT_THAT(without.output, HasSubstr("verdict: " + c["check"]["verdict"]["text"].get<std::string>()));
  EXPECT_THAT(without.output, HasSubstr("leave-one-pose-out prediction error"));
  // the figure's data and script with plots; nothing named residuals without
  EXPECT_TRUE(fs::exists(d / "with" / "residuals.dat"));
  EXPECT_TRUE(fs::exists(d / "with" / "residuals.gp"));
  for (const auto& e : fs::directory_iterator(d / "without"))
    EXPECT_THAT(e.path().filename().string(), Not(HasSubstr("residuals"))) << e.path();
  // a re-run into the same directory replaces its own outputs, the figure included
  const CliRun again = run(args + " --out " + q(d / "with"));
  EXPECT_EQ(again.code, 0) << again.output;
}
