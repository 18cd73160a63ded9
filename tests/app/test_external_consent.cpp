// Through the command line: every command that runs a study (run, sweep, regress, slurm)
// refuses a scenario naming an external estimator program unless --allow-external is given,
// with exit 1, before it writes anything, naming the method, the program and the flag; slurm
// passes the consent on to its shards. (run --resume and the signals: tests/shell/interrupt_external.sh.)
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_harness.hpp"

namespace fs = std::filesystem;
using ::testing::HasSubstr;

namespace {

using harness::CliRun;
using harness::q;
CliRun cli(const std::string& args) { return harness::run_cli(args); }
fs::path fresh_dir(const std::string& name) { return harness::fresh_test_dir("consent", name); }

std::string read_text(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

fs::path write_scenario(const fs::path& dir) {
  const fs::path p = dir / "ext.yaml";
  std::ofstream(p)
      << "name: consent\nseed: 3\nschedule: {preset: dodecahedron_20, dwell_s: 3.0, transition_s: 1.0}\n"
         "sensor: {sample_rate_hz: 100, noise: {noise_density_ug_rthz: 1000}}\n"
         "calibration:\n  methods: [known_pose, external:mine]\n  external:\n"
         "    - {name: mine, command: \"my-calibrator --imu {readings} --out {out}\"}\n"
         "montecarlo: {trials: 2}\n";
  return p;
}

void expect_refused(const CliRun& r, const std::string& command) {
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(command + ": the scenario names external estimator programs"));
  EXPECT_THAT(r.output, HasSubstr("'external:mine' runs 'my-calibrator'"));
  EXPECT_THAT(r.output, HasSubstr("--allow-external"));
}

}  // namespace

TEST(ExternalConsentCli, EveryStudyCommandRefusesWithoutTheFlag) {
  const fs::path d = fresh_dir("refuse");
  const std::string s = q(write_scenario(d));
  expect_refused(cli("run " + s + " --out '" + (d / "run").string() + "'"), "run");
  EXPECT_FALSE(fs::exists(d / "run"));
  expect_refused(cli("sweep " + s + " --vary sensor.noise.noise_density_ug_rthz=500:1000:2 --out '" +
                     (d / "sweep").string() + "'"),
                 "sweep");
  EXPECT_FALSE(fs::exists(d / "sweep"));
  expect_refused(cli("regress " + s + " --update --baseline '" + (d / "b.json").string() + "' --out '" +
                     (d / "regress").string() + "'"),
                 "regress");
  EXPECT_FALSE(fs::exists(d / "regress"));
  EXPECT_FALSE(fs::exists(d / "b.json"));
  expect_refused(cli("slurm " + s + " --shards 2 --out '" + (d / "slurm").string() + "'"), "slurm");
  EXPECT_FALSE(fs::exists(d / "slurm"));
  // The external left out: nothing to consent to.
  const auto r = cli("run " + s + " --method known_pose --trials 1 --no-plots --quiet --out '" +
                     (d / "kp").string() + "'");
  EXPECT_EQ(r.code, 0) << r.output;
}

TEST(ExternalConsentCli, SlurmPassesTheConsentToEveryShard) {
  const fs::path d = fresh_dir("slurm");
  const std::string s = q(write_scenario(d));
  const auto r = cli("slurm " + s + " --shards 2 --allow-external --out '" + (d / "study").string() + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(read_text(d / "study" / "slurm" / "array.sbatch"), HasSubstr(" --allow-external "));
  const auto plain = cli("slurm '" + std::string(ACCELBENCH_SOURCE_DIR) +
                         "/scenarios/six_position.yaml' --shards 2 --out '" + (d / "plain").string() + "'");
  ASSERT_EQ(plain.code, 0) << plain.output;
  EXPECT_THAT(read_text(d / "plain" / "slurm" / "array.sbatch"),
              ::testing::Not(HasSubstr("--allow-external")));
}
