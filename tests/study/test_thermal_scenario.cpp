// The thermal-chamber keys: the steps temperature profile and known_pose_thermal's options.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "accelbench/model/accelerometer.hpp"
#include "accelbench/study/engine/pipeline.hpp"
#include "accelbench/study/scenario/loader.hpp"

using namespace accelbench;
using namespace accelbench::study;
using ::testing::HasSubstr;

namespace {

std::string error_of(const std::string& text) {
  try {
    load_scenario_text(text, "s.yaml", {});
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

const char* kSteps = R"(name: c
schedule: {preset: six_position}
sensor:
  theta0_c: 20
  temperature: {profile: steps, start_c: 25, settle_tau_s: 10, steps: [[5, 45], [50, 5]]}
calibration: {methods: [known_pose_thermal], theta0_c: 30, thermal_quadratic: true}
)";

}  // namespace

TEST(ThermalScenario, StepsProfileFollowsTheSetPointsToFirstOrder) {
  const Scenario s = load_scenario_text(kSteps, "s.yaml");
  const auto& tp = s.sensor.temperature;
  ASSERT_EQ(tp.kind, model::TemperatureProfile::Kind::steps);
  EXPECT_DOUBLE_EQ(tp.settle_tau_s, 10.0);
  EXPECT_DOUBLE_EQ(model::temperature_at(tp, 4.9), 25.0);  // before the first step
  // 10 s after the first step: 45 + (25 − 45) e^{-1}
  EXPECT_NEAR(model::temperature_at(tp, 15.0), 45.0 - 20.0 * std::exp(-1.0), 1e-12);
  // the second step starts where the first had got to at t = 50 s
  const double at50 = 45.0 - 20.0 * std::exp(-4.5);
  EXPECT_NEAR(model::temperature_at(tp, 60.0), 5.0 + (at50 - 5.0) * std::exp(-1.0), 1e-12);
  model::TemperatureProfile instant = tp;
  instant.settle_tau_s = 0.0;
  EXPECT_DOUBLE_EQ(model::temperature_at(instant, 5.0), 45.0);
  EXPECT_EQ(s.resolved["sensor"]["temperature"]["steps"], nlohmann::json::parse("[[5.0,45.0],[50.0,5.0]]"));
}

TEST(ThermalScenario, CalibrationKeysReachThePipeline) {
  const Scenario s = load_scenario_text(kSteps, "s.yaml");
  EXPECT_EQ(s.calibration.methods, std::vector<std::string>{"known_pose_thermal"});
  const PipelineConfig c = pipeline_config(s);
  ASSERT_TRUE(c.theta0_c.has_value());
  EXPECT_DOUBLE_EQ(*c.theta0_c, 30.0);
  EXPECT_TRUE(c.thermal_quadratic);
  // Default: the sensor's theta0_c; and a scenario without the keys resolves as before.
  const Scenario d =
      load_scenario_text("name: d\nschedule: {preset: six_position}\nsensor: {theta0_c: 21}\n", "d.yaml");
  EXPECT_DOUBLE_EQ(*pipeline_config(d).theta0_c, 21.0);
  EXPECT_FALSE(d.resolved["calibration"].contains("theta0_c"));
  EXPECT_FALSE(d.resolved["sensor"]["temperature"].contains("settle_tau_s"));
}

TEST(ThermalScenario, BadStepsNameTheKey) {
  const std::string head = "name: c\nschedule: {preset: six_position}\nsensor:\n  temperature: ";
  EXPECT_THAT(error_of(head + "{profile: steps}\n"), HasSubstr("profile: steps needs steps"));
  EXPECT_THAT(error_of(head + "{profile: steps, steps: [[5, 45], [5, 30]]}\n"),
              HasSubstr("sensor.temperature.steps[1]"));
  EXPECT_THAT(error_of(head + "{profile: steps, steps: [[5, 45], [5, 30]]}\n"), HasSubstr("must increase"));
  EXPECT_THAT(error_of(head + "{profile: steps, steps: [[-1, 45]]}\n"), HasSubstr("must be >= 0 s"));
  EXPECT_THAT(error_of(head + "{profile: steps, steps: [[1, -300]]}\n"), HasSubstr("set point"));
  EXPECT_THAT(error_of(head + "{profile: steps, steps: [[1, 20]], settle_tau_s: -1}\n"),
              HasSubstr("settle_tau_s"));
  EXPECT_THAT(error_of(head + "{profile: ramp, ramp_c_per_s: 1, settle_tau_s: 3}\n"),
              HasSubstr("settle_tau_s needs profile: steps"));
  EXPECT_THAT(error_of(head + "{profile: table, table: [[0, 1]], steps: [[1, 2]]}\n"),
              HasSubstr("steps needs profile: steps"));
  EXPECT_THAT(error_of("name: c\nschedule: {preset: six_position}\ncalibration: {theta0_c: hot}\n"),
              HasSubstr("calibration.theta0_c"));
}

TEST(ThermalScenario, ShippedThermalScenariosLoad) {
  for (const char* f : {"thermal_chamber.yaml", "temperature_ramp.yaml"}) {
    const Scenario s = load_scenario(std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/" + f);
    EXPECT_NE(std::find(s.calibration.methods.begin(), s.calibration.methods.end(), "known_pose_thermal"),
              s.calibration.methods.end())
        << f;
  }
}
