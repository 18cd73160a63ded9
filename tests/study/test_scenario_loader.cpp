// Scenario loader: conversions to SI, defaults, --set overrides, Monte Carlo draws, and one test
// per class of bad input checking that the message names the file, line and key.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "accelbench/model/linear.hpp"
#include "accelbench/model/misalignment.hpp"
#include "accelbench/study/scenario/draws.hpp"
#include "accelbench/study/scenario/key_path.hpp"
#include "accelbench/study/scenario/loader.hpp"

namespace fs = std::filesystem;
using namespace accelbench;
using namespace accelbench::study;
using ::testing::HasSubstr;

namespace {

const char* kMinimal = R"(name: t
schedule:
  preset: six_position
)";

std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    load_scenario_text(text, "s.yaml", sets);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ScenarioLoader, MinimalScenarioGetsDocumentedDefaults) {
  const Scenario s = load_scenario_text(kMinimal, "s.yaml");
  EXPECT_EQ(s.name, "t");
  EXPECT_EQ(s.seed, 1u);
  EXPECT_EQ(s.schedule.preset, "six_position");
  EXPECT_DOUBLE_EQ(s.schedule.dwell_s, 5.0);
  EXPECT_DOUBLE_EQ(s.rig.physics_rate_hz, 1000.0);
  EXPECT_DOUBLE_EQ(s.rig.gravity_mps2, units::kStandardGravity_mps2);
  EXPECT_DOUBLE_EQ(s.sensor.acq.sample_rate_hz, 100.0);
  EXPECT_TRUE(std::isinf(s.sensor.acq.range_mps2));
  EXPECT_TRUE(s.sensor.det.M_dev.isZero(0.0));
  EXPECT_EQ(s.calibration.methods, (std::vector<std::string>{"known_pose", "orientation_free"}));
  EXPECT_EQ(s.montecarlo.trials, 200);
  // resolved holds every key with its default, in file units
  EXPECT_EQ(s.resolved["sensor"]["noise"]["noise_density_ug_rthz"], nlohmann::json({0.0, 0.0, 0.0}));
  EXPECT_EQ(s.resolved["schedule"]["dwell_s"], 5.0);
  EXPECT_EQ(s.resolved["calibration"]["detector"]["window_s"], 0.5);
}

TEST(ScenarioLoader, ConvertsUnitsToSI) {
  const Scenario s = load_scenario_text(R"(name: u
gravity_mps2: 9.81
schedule: {preset: dodecahedron_20, dwell_s: 3, transition_s: 1.5}
mounting: {lever_arm_m: [0.1, 0, 0.02], rotvec_deg: [0, 0, 90]}
sensor:
  sample_rate_hz: 200
  range_g: 16
  resolution_ug: 61
  bias_mg: [10, -20, 30]
  scale_ppm: 1000
  k2_ug_per_g2: 50
  tb_mg_per_c: 0.2
  timestamp_jitter_us: 20
  noise: {noise_density_ug_rthz: 150, bias_instability_ug: 40, bias_instability_tau_s: 100, random_walk_ug_per_s_rthz: 3,
          turn_on_bias_mg: 5}
)",
                                        "s.yaml");
  const double g = units::kStandardGravity_mps2;
  EXPECT_DOUBLE_EQ(s.rig.gravity_mps2, 9.81);
  EXPECT_DOUBLE_EQ(s.sensor.acq.range_mps2, 16 * g);
  EXPECT_DOUBLE_EQ(s.sensor.acq.resolution_mps2, 61e-6 * g);
  EXPECT_DOUBLE_EQ(s.sensor.det.K0_mps2(1), -20e-3 * g);
  EXPECT_NEAR(s.sensor.det.M_dev(0, 0), 1e-3, 1e-15);
  EXPECT_DOUBLE_EQ(s.sensor.det.K2_per_mps2(2), 50e-6 / g);
  EXPECT_DOUBLE_EQ(s.sensor.det.TB_mps2_per_K(0), 0.2e-3 * g);
  EXPECT_DOUBLE_EQ(s.sensor.acq.timestamp_jitter_s, 20e-6);
  EXPECT_DOUBLE_EQ(s.sensor.noise.noise_density_mps2_rthz(0), 150e-6 * g);
  EXPECT_DOUBLE_EQ(s.sensor.noise.bias_instability_mps2(0), 40e-6 * g);
  EXPECT_DOUBLE_EQ(s.sensor.noise.random_walk_mps3_rthz(0), 3e-6 * g);
  EXPECT_DOUBLE_EQ(s.sensor.noise.turn_on_bias_sd_mps2(2), 5e-3 * g);
  EXPECT_NEAR(s.sensor.det.C_SB_rotvec_rad(2), units::kPi / 2, 1e-15);
  EXPECT_DOUBLE_EQ(s.rig.lever_arm_B_m(0), 0.1);
}

TEST(ScenarioLoader, MisalignmentAngleFormGivesStatedGainsAndTilts) {
  const Scenario s = load_scenario_text(R"(name: m
schedule: {preset: six_position}
sensor: {scale_ppm: [1000, -2000, 3000], misalignment_deg: [1, -2, 3, 0.5, -0.25, 4]}
)",
                                        "s.yaml");
  const model::LinearCalibration lin = model::linear_part(s.sensor.det);
  // gain_i = 1 + scale_i exactly; row direction has tan(δij) = M(i,j)/M(i,i)
  EXPECT_NEAR(lin.M.row(0).norm(), 1.001, 1e-14);
  EXPECT_NEAR(lin.M.row(1).norm(), 0.998, 1e-14);
  EXPECT_NEAR(std::atan2(lin.M(0, 1), lin.M(0, 0)) * units::kRadToDeg, 1.0, 1e-12);
  EXPECT_NEAR(std::atan2(lin.M(2, 1), lin.M(2, 2)) * units::kRadToDeg, 4.0, 1e-12);
  Vec3 sc;
  Eigen::Matrix<double, 6, 1> ang;
  model::angles_from_M_dev(s.sensor.det.M_dev, sc, ang);
  EXPECT_NEAR(sc(2), 3e-3, 1e-14);
  EXPECT_NEAR(ang(5) * units::kRadToDeg, 4.0, 1e-12);
  EXPECT_NEAR(ang(1) * units::kRadToDeg, -2.0, 1e-12);
}

TEST(ScenarioLoader, FullMatrixForm) {
  const Scenario s = load_scenario_text(R"(name: m
schedule: {preset: six_position}
sensor:
  M: [[1.01, 0.02, 0], [0, 0.99, 0.1], [0.05, 0, 1.0]]
)",
                                        "s.yaml");
  EXPECT_DOUBLE_EQ(s.sensor.det.M_dev(1, 2), 0.1);
  EXPECT_NEAR(s.sensor.det.M_dev(0, 0), 0.01, 1e-15);
  EXPECT_THAT(s.resolved["sensor"]["misalignment_form"].get<std::string>(), HasSubstr("matrix"));
}

TEST(ScenarioLoader, ExplicitPosesInEveryForm) {
  const Scenario s = load_scenario_text(R"(name: p
schedule:
  poses:
    - {up: [0, 0, 1]}
    - {up: [0, 0, -1], yaw_deg: 30}
    - {euler_zyx_deg: [0, 0, 90]}
    - {quaternion: [0.7071067811865476, 0.7071067811865476, 0, 0]}
  spins: [{after_pose: 1, axis: [0, 0, 1], rate_dps: 90, duration_s: 2}]
)",
                                        "s.yaml");
  ASSERT_EQ(s.schedule.poses.size(), 4u);
  EXPECT_TRUE(s.schedule.poses[1].up_B.isApprox(Vec3(0, 0, -1)));
  EXPECT_NEAR(*s.schedule.poses[1].yaw_rad, units::kPi / 6, 1e-15);
  // roll 90°: body y points down, so gravity reaction (up) in body axes is +y
  EXPECT_TRUE(s.schedule.poses[2].up_B.isApprox(Vec3(0, 1, 0), 1e-12))
      << s.schedule.poses[2].up_B.transpose();
  EXPECT_TRUE(s.schedule.poses[3].up_B.isApprox(Vec3(0, 1, 0), 1e-12))
      << s.schedule.poses[3].up_B.transpose();
  ASSERT_EQ(s.schedule.spins.size(), 1u);
  EXPECT_NEAR(s.schedule.spins[0].rate_radps, units::kPi / 2, 1e-15);
}

// ---- bad input: each names file, line/column and key -------------------------------------------

TEST(ScenarioLoaderErrors, UnknownKeySuggestsNearest) {
  const std::string e = error_of(R"(name: t
schedule: {preset: six_position}
sensor:
  noise:
    noise_densty_ug_rthz: 100
)");
  EXPECT_THAT(e, HasSubstr("s.yaml"));
  EXPECT_THAT(e, HasSubstr("unknown key 'noise_densty_ug_rthz' at sensor.noise (line 5, col 5)"));
  EXPECT_THAT(e, HasSubstr("did you mean 'noise_density_ug_rthz'?"));
}

TEST(ScenarioLoaderErrors, UnknownTopLevelKey) {
  const std::string e = error_of(std::string(kMinimal) + "sensr: {}\n");
  EXPECT_THAT(e, HasSubstr("unknown key 'sensr' at top level (line 4, col 1); did you mean 'sensor'?"));
}

TEST(ScenarioLoaderErrors, WrongType) {
  const std::string e = error_of(std::string(kMinimal) + "sensor:\n  bias_mg: abc\n");
  EXPECT_THAT(e, HasSubstr("sensor.bias_mg (line 5, col 12)"));
  EXPECT_THAT(e, HasSubstr("expected a number"));
  const std::string e2 = error_of(std::string(kMinimal) + "sensor:\n  bias_mg: [1, 2]\n");
  EXPECT_THAT(e2, HasSubstr("sensor.bias_mg (line 5"));
  EXPECT_THAT(e2, HasSubstr("a list of 3"));
  const std::string e3 = error_of(std::string(kMinimal) + "rig:\n  controller: {integral: maybe}\n");
  EXPECT_THAT(e3, HasSubstr("rig.controller.integral (line 5"));
  EXPECT_THAT(e3, HasSubstr("true or false"));
}

TEST(ScenarioLoaderErrors, MissingRequiredKeys) {
  EXPECT_THAT(error_of("schedule: {preset: six_position}\n"), HasSubstr("missing required key 'name'"));
  EXPECT_THAT(error_of("name: x\n"), HasSubstr("missing required key 'schedule'"));
  EXPECT_THAT(error_of("name: x\nschedule: {dwell_s: 3}\n"),
              HasSubstr("schedule (line 2, col 11): missing required key: preset"));
  EXPECT_THAT(error_of("name: x\nschedule: {poses: [{}]}\n"), HasSubstr("schedule.poses[0]"));
}

TEST(ScenarioLoaderErrors, OutOfRange) {
  const std::string e = error_of(std::string(kMinimal) + "sensor:\n  sample_rate_hz: -5\n");
  EXPECT_THAT(e, HasSubstr("sensor.sample_rate_hz (line 5, col 19)"));
  EXPECT_THAT(e, HasSubstr("value -5 out of range: expected > 0"));
  EXPECT_THAT(error_of(std::string(kMinimal) + "sensor: {drop_probability: 0.7}\n"),
              HasSubstr("sensor.drop_probability"));
  EXPECT_THAT(error_of(std::string(kMinimal) + "sensor: {noise: {noise_density_ug_rthz: [1, -2, 3]}}\n"),
              HasSubstr("sensor.noise.noise_density_ug_rthz[1]"));
  // The simulator's own limits, refused at load time with the key and line rather than later.
  EXPECT_THAT(error_of("name: x\nschedule: {preset: six_position, positioning_error_deg: 20}\n"),
              HasSubstr("schedule.positioning_error_deg (line 2"));
  EXPECT_THAT(error_of("name: x\nschedule:\n  preset: six_position\n  spins: [{after_pose: 0, rate_dps: 90, "
                       "duration_s: 2, ramp_s: 0}]\n"),
              HasSubstr("ramp_s"));
}

TEST(ScenarioLoaderErrors, UnknownValues) {
  EXPECT_THAT(error_of("name: x\nschedule: {preset: dodecahedron_2O}\n"),
              HasSubstr("did you mean 'dodecahedron_20'?"));
  EXPECT_THAT(error_of(std::string(kMinimal) + "calibration: {methods: [known_pose, orientation_fre]}\n"),
              HasSubstr("calibration.methods[1] (line 4"));
  EXPECT_THAT(error_of(std::string(kMinimal) + "calibration: {methods: [known_pose, orientation_fre]}\n"),
              HasSubstr("did you mean 'orientation_free'?"));
}

TEST(ScenarioLoaderErrors, Contradictions) {
  EXPECT_THAT(error_of("name: x\nschedule: {preset: six_position, dwell_s: 0.6}\n"),
              HasSubstr("schedule.dwell_s = 0.6 s is shorter than the detector needs"));
  EXPECT_THAT(error_of(std::string(kMinimal) + "sensor: {sample_rate_hz: 300}\n"),
              HasSubstr("must divide rig.physics_rate_hz"));
  EXPECT_THAT(error_of(std::string(kMinimal) +
                       "sensor:\n  misalignment_deg: [0, 0, 0, 0, 0, 0]\n  M: [[1,0,0],[0,1,0],[0,0,1]]\n"),
              HasSubstr("two misalignment forms at once"));
  EXPECT_THAT(error_of(std::string(kMinimal) + "sensor:\n  noise: {bias_instability_ug: 10}\n"),
              HasSubstr("needs bias_instability_tau_s"));
  EXPECT_THAT(error_of("name: x\nschedule: {preset: six_position, poses: [{up: [0,0,1]}]}\n"),
              HasSubstr("not both"));
  EXPECT_THAT(error_of(std::string(kMinimal) + "mounting: {rotvec_deg: [0,0,1], rpy_deg: [0,0,1]}\n"),
              HasSubstr("not both"));
}

TEST(ScenarioLoaderErrors, SingularMatrixCaughtByParamsValidate) {
  EXPECT_THAT(error_of(std::string(kMinimal) + "sensor:\n  M: [[1,0,0],[1,0,0],[0,0,1]]\n"),
              HasSubstr("non-singular"));
}

TEST(ScenarioLoaderErrors, DuplicateKeyAndBadYaml) {
  EXPECT_THAT(error_of(std::string(kMinimal) + "seed: 3\nseed: 4\n"), HasSubstr("duplicate key 'seed'"));
  EXPECT_THAT(error_of("name: [unclosed\n"), HasSubstr("not valid YAML (line"));
}

TEST(ScenarioLoaderErrors, MissingFile) { EXPECT_THROW(load_scenario("/nonexistent/x.yaml"), Error); }

// ---- --set ---------------------------------------------------------------------------------------

TEST(ScenarioOverrides, SetsScalarsListsAndCreatesSections) {
  const Scenario s = load_scenario_text(kMinimal, "s.yaml",
                                        {"sensor.bias_mg=[1,2,3]", "sensor.noise.noise_density_ug_rthz=200",
                                         "schedule.dwell_s=2.5", "seed=42", "sensor.bias_mg[1]=7"});
  EXPECT_NEAR(s.sensor.det.K0_mps2(0), 1e-3 * units::kStandardGravity_mps2, 1e-15);
  EXPECT_NEAR(s.sensor.det.K0_mps2(1), 7e-3 * units::kStandardGravity_mps2, 1e-15);
  EXPECT_NEAR(s.sensor.noise.noise_density_mps2_rthz(2), 200e-6 * units::kStandardGravity_mps2, 1e-18);
  EXPECT_DOUBLE_EQ(s.schedule.dwell_s, 2.5);
  EXPECT_EQ(s.seed, 42u);
  EXPECT_EQ(s.resolved["seed"], 42);
  EXPECT_EQ(s.resolved["sensor"]["bias_mg"], nlohmann::json({1.0, 7.0, 3.0}));
}

TEST(ScenarioOverrides, IndexIntoScalarWidensIt) {
  const Scenario s =
      load_scenario_text(std::string(kMinimal) + "sensor: {bias_mg: 4}\n", "s.yaml", {"sensor.bias_mg[2]=9"});
  EXPECT_NEAR(s.sensor.det.K0_mps2(0) / units::kMilliG_mps2, 4.0, 1e-12);
  EXPECT_NEAR(s.sensor.det.K0_mps2(2) / units::kMilliG_mps2, 9.0, 1e-12);
}

TEST(ScenarioOverrides, UnknownKeyNamesTheOverride) {
  const std::string e = error_of(kMinimal, {"sensor.noise.noise_densty_ug_rthz=3"});
  EXPECT_THAT(e, HasSubstr("unknown key 'noise_densty_ug_rthz' at sensor.noise (from --set "
                           "'sensor.noise.noise_densty_ug_rthz=3')"));
  EXPECT_THAT(e, HasSubstr("did you mean 'noise_density_ug_rthz'?"));
  const std::string e2 = error_of(kMinimal, {"schedule.dwell_s=abc"});
  EXPECT_THAT(e2, HasSubstr("schedule.dwell_s (from --set 'schedule.dwell_s=abc'): expected a number"));
}

TEST(ScenarioOverrides, ParserRejectsMalformedExpressions) {
  for (const char* bad : {"", "=3", "sensor", "sensor.=1", ".a=1", "a..b=1", "a[=1", "a[x]=1", "a[1=1",
                          "1a=2", "a b=1", "[0]=1"}) {
    EXPECT_THROW(parse_set_override(bad), Error) << bad;
  }
  const SetOverride o = parse_set_override("schedule.poses[12].up=[0,0,1]");
  ASSERT_EQ(o.elements.size(), 4u);
  EXPECT_EQ(o.elements[2].index, 12u);
  EXPECT_EQ(o.path, "schedule.poses[12].up");
  EXPECT_EQ(o.value_text, "[0,0,1]");
  EXPECT_EQ(parse_set_override("a=b=c").value_text, "b=c");
  EXPECT_THAT(error_of(kMinimal, {"seed="}), HasSubstr("missing value"));
  EXPECT_THAT(error_of(kMinimal, {"name.x=1"}), HasSubstr("not a map"));
  EXPECT_THAT(error_of(kMinimal, {"sensor.bias_mg[5]=1"}), HasSubstr("index 5 out of range"));
  EXPECT_THAT(error_of(kMinimal, {"name[0]=1"}), HasSubstr("not a list"));
}

TEST(EditDistance, Basics) {
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
  EXPECT_EQ(nearest_key("dwel_s", {"dwell_s", "transition_s"}), "dwell_s");
  EXPECT_EQ(nearest_key("zzzzzzzz", {"dwell_s", "transition_s"}), "");
}

// ---- Monte Carlo draws ----------------------------------------------------------------------------

TEST(ScenarioDraws, NormalUniformFixedPerAxis) {
  const Scenario s =
      load_scenario_text(std::string(kMinimal) + R"(sensor: {bias_mg: [1, 2, 3], scale_ppm: [100, 200, 300]}
montecarlo:
  trials: 10
  draw:
    sensor.bias_mg: {dist: normal, mean: [0, 10, 20], sd: 5}
    sensor.scale_ppm[1]: {dist: uniform, low: -1000, high: 1000}
    sensor.misalignment_deg[3]: {dist: fixed, value: 2}
)",
                         "s.yaml");
  ASSERT_EQ(s.montecarlo.draws.size(), 5u);
  EXPECT_EQ(s.montecarlo.draws[1].key, "sensor.bias_mg[1]");
  EXPECT_DOUBLE_EQ(s.montecarlo.draws[1].a, 10e-3 * units::kStandardGravity_mps2);
  EXPECT_DOUBLE_EQ(s.montecarlo.draws[1].b, 5e-3 * units::kStandardGravity_mps2);
  const model::SensorParams p3a = sensor_for_trial(s, 3), p3b = sensor_for_trial(s, 3),
                            p4 = sensor_for_trial(s, 4);
  EXPECT_EQ(p3a.det.K0_mps2, p3b.det.K0_mps2);       // same trial, same draw
  EXPECT_NE(p3a.det.K0_mps2(0), p4.det.K0_mps2(0));  // another trial, another draw
  Vec3 sc;
  Eigen::Matrix<double, 6, 1> ang;
  model::angles_from_M_dev(p3a.det.M_dev, sc, ang);
  EXPECT_NEAR(sc(0), 100e-6, 1e-15);  // untouched axes keep their scale
  EXPECT_NEAR(sc(2), 300e-6, 1e-15);
  EXPECT_GE(sc(1), -1000e-6);
  EXPECT_LE(sc(1), 1000e-6);
  EXPECT_NEAR(ang(3) * units::kRadToDeg, 2.0, 1e-12);
}

TEST(ScenarioDraws, DrawSampleMomentsMatchTheDistribution) {
  // 2000 trials of N(10 mg, 5 mg): the sample mean's sd is 5/√2000 = 0.11 mg; 4σ = 0.45 mg.
  const Scenario s =
      load_scenario_text(std::string(kMinimal) +
                             "montecarlo:\n  draw:\n    sensor.bias_mg[0]: {dist: normal, mean: 10, sd: 5}\n",
                         "s.yaml");
  double sum = 0, sum2 = 0;
  const int n = 2000;
  for (int t = 0; t < n; ++t) {
    const double v = sensor_for_trial(s, static_cast<std::uint64_t>(t)).det.K0_mps2(0) / units::kMilliG_mps2;
    sum += v;
    sum2 += v * v;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 10.0, 0.45);
  // sd of the sample sd ≈ σ/√(2n) = 0.079 mg; 4σ = 0.32 mg
  EXPECT_NEAR(sd, 5.0, 0.32);
}

TEST(ScenarioDraws, BadDrawsAreErrors) {
  EXPECT_THAT(error_of(std::string(kMinimal) +
                       "montecarlo: {draw: {sensor.bias_mgg: {dist: normal, mean: 0, sd: 1}}}\n"),
              HasSubstr("did you mean 'sensor.bias_mg'?"));
  EXPECT_THAT(
      error_of(std::string(kMinimal) + "montecarlo: {draw: {sensor.bias_mg: {dist: normal, mean: 0}}}\n"),
      HasSubstr("needs 'sd'"));
  EXPECT_THAT(error_of(std::string(kMinimal) +
                       "montecarlo:\n  draw:\n    sensor.bias_mg[3]: {dist: fixed, value: 1}\n"),
              HasSubstr("out of range"));
  EXPECT_THAT(error_of(std::string(kMinimal) +
                       "montecarlo: {draw: {sensor.bias_mg: {dist: uniform, low: 2, high: 1}}}\n"),
              HasSubstr("must be >= low"));
}

// ---- every shipped scenario loads ---------------------------------------------------------------

TEST(ShippedScenarios, AllLoadAndDescribeThemselves) {
  int n = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(ACCELBENCH_SOURCE_DIR) / "scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    Scenario s;
    ASSERT_NO_THROW(s = load_scenario(entry.path().string()));
    EXPECT_FALSE(s.description.empty());
    ++n;
  }
  EXPECT_GE(n, 1);
}

TEST(ScenarioLoader, OtherMisalignmentConventionsAgreeWithTheModel) {
  const Scenario m =
      load_scenario_text(std::string(kMinimal) +
                             "sensor:\n  misalignment_matlab_pct: [[101, 2, 0], [0, 99, 1], [0.5, 0, 100]]\n",
                         "s.yaml");
  EXPECT_NEAR(m.sensor.det.M_dev(0, 1), 0.02, 1e-15);
  EXPECT_NEAR(m.sensor.det.M_dev(1, 1), -0.01, 1e-15);
  const Scenario t = load_scenario_text(
      std::string(kMinimal) +
          "sensor:\n  imutk: {mis_yz: 0.01, mis_zy: -0.02, mis_zx: 0.005, scale: [1.01, 0.98, 1.0]}\n",
      "s.yaml");
  // imu_tk: calibrated = T K raw, so M_S = (T K)^-1
  Mat3 T;
  T << 1, -0.01, -0.02, 0, 1, -0.005, 0, 0, 1;
  const Mat3 K = Vec3(1.01, 0.98, 1.0).asDiagonal();
  EXPECT_TRUE((Mat3::Identity() + t.sensor.det.M_dev).isApprox((T * K).inverse(), 1e-14));
  const Scenario k = load_scenario_text(
      std::string(kMinimal) + "sensor:\n  kalibr_M: [[1.01, 0, 0], [0.02, 0.99, 0], [0.01, -0.03, 1.0]]\n",
      "s.yaml");
  EXPECT_NEAR(k.sensor.det.M_dev(2, 1), -0.03, 1e-15);
  EXPECT_THAT(error_of(std::string(kMinimal) + "sensor:\n  kalibr_M: [[1, 0.1, 0], [0, 1, 0], [0, 0, 1]]\n"),
              HasSubstr("lower-triangular"));
  EXPECT_THAT(error_of(std::string(kMinimal) +
                       "sensor:\n  scale_ppm: 5\n  kalibr_M: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n"),
              HasSubstr("already holds the scale"));
}
