// `accelbench simulate --trial t` and trial t of `accelbench run` are one function
// (study::simulate_trial): the readings simulate writes are those of simulate_trial, bit for
// bit, and calibrating them gives the very estimates run records for trial t.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "accelbench/model/accelerometer.hpp"
#include "accelbench/study/engine/trial.hpp"
#include "accelbench/study/io/readings.hpp"
#include "accelbench/study/scenario/loader.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kScenario = std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/seed_3d_dodecahedron.yaml";

fs::path fresh_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("accelbench_trial_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

int cli(const std::string& args) {
  const std::string cmd = std::string("'") + ACCELBENCH_EXE + "' " + args + " >/dev/null 2>&1";
  return std::system(cmd.c_str());
}

void expect_same_bits(const accelbench::model::Readings& a, const accelbench::model::Readings& b) {
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 1000u);
  std::size_t differing = 0;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (a.t_ns[k] != b.t_ns[k] || a.y_mps2[k] != b.y_mps2[k]) ++differing;
  EXPECT_EQ(differing, 0u) << "of " << a.size() << " samples";
}

TEST(Trial, SimulateWritesTheReadingsOfSimulateTrial) {
  const fs::path dir = fresh_dir("sim");
  ASSERT_EQ(cli("simulate '" + kScenario + "' --trial 0 --out '" + dir.string() + "'"), 0);
  const auto written = accelbench::study::read_euroc((dir / "imu.csv").string());

  const auto sc = accelbench::study::load_scenario(kScenario);
  const auto truth = accelbench::study::simulate_truth(sc);
  const auto trial = accelbench::study::simulate_trial(sc, truth, 0);
  expect_same_bits(written, trial.readings);
  // The decimated motion it samples gives the bits of the full 1 kHz truth.
  expect_same_bits(trial.readings,
                   accelbench::model::simulate_readings(trial.params, truth.sim.truth.motion, trial.key));
  // Another trial draws other noise: the comparison above can tell trials apart.
  const auto other = accelbench::study::simulate_trial(sc, truth, 1);
  EXPECT_NE(other.readings.y_mps2[0], trial.readings.y_mps2[0]);
  fs::remove_all(dir);
}

TEST(Trial, RunRecordsTheEstimatesOfTheReadingsSimulateWrites) {
  const fs::path dir = fresh_dir("run");
  ASSERT_EQ(cli("run '" + kScenario + "' --trials 1 --threads 1 --no-plots --quiet --out '" +
                (dir / "run").string() + "'"),
            0);
  ASSERT_EQ(cli("simulate '" + kScenario + "' --trial 0 --out '" + (dir / "sim").string() + "'"), 0);
  ASSERT_EQ(cli("calibrate --data '" + (dir / "sim" / "imu.csv").string() + "' --schedule '" + kScenario +
                "' --method known_pose --out '" + (dir / "cal").string() + "'"),
            0);

  std::map<std::string, double> recorded;  // trial 0's known_pose estimates in trials.csv
  std::ifstream csv(dir / "run" / "trials.csv");
  std::string line;
  while (std::getline(csv, line)) {
    std::stringstream ss(line);
    std::string trial, method, parameter, status, truth_v, estimate;
    std::getline(ss, trial, ',');
    std::getline(ss, method, ',');
    std::getline(ss, parameter, ',');
    std::getline(ss, status, ',');
    std::getline(ss, truth_v, ',');
    std::getline(ss, estimate, ',');
    if (trial == "0" && method == "known_pose" && status == "ok")
      recorded[parameter] = std::strtod(estimate.c_str(), nullptr);
  }
  ASSERT_EQ(recorded.size(), 12u);

  std::ifstream js(dir / "cal" / "known_pose.json");
  const auto result = nlohmann::json::parse(js);
  for (const auto& [name, value] : recorded) {
    ASSERT_TRUE(result["values"].contains(name)) << name;
    EXPECT_EQ(result["values"][name]["value"].get<double>(), value) << name;  // the same bits
  }
  fs::remove_all(dir);
}

}  // namespace
