// Degenerate inputs: each must end in a clear error (or, inside a Monte Carlo run, a trial
// counted as failed with its reason), never in a crash, a silent wrong answer or a hang.
//
// The readings are made by hand (a static triad with M = I, b = 0 and white noise at 100 Hz,
// moved linearly between poses) so each case isolates one defect; the last case runs the real
// Monte Carlo (`run_study`) on a scenario whose noise hides the motion.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/calib/intervals.hpp"
#include "accelbench/model/accelerometer.hpp"
#include "accelbench/model/rng.hpp"
#include "accelbench/model/types.hpp"
#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/engine/pipeline.hpp"
#include "accelbench/study/io/readings.hpp"
#include "accelbench/study/scenario/loader.hpp"

using namespace accelbench;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

constexpr double kRate_hz = 100.0;
constexpr std::int64_t kStep_ns = 10'000'000;
constexpr double kG = units::kStandardGravity_mps2;

struct Synth {
  model::Readings readings;
  std::vector<calib::NominalWindow> windows;
};

/// Rest at each direction for dwell_s, linear moves of move_s between them, white noise sd.
Synth synth(const std::vector<Vec3>& ups, double dwell_s = 3.0, double move_s = 1.0, double sd_mps2 = 0.01,
            std::uint64_t seed = 1) {
  Synth s;
  s.readings.sample_rate_hz = kRate_hz;
  model::RandomStream noise(seed, 0, "degenerate");
  std::int64_t t = 0;
  const auto push = [&](const Vec3& f) {
    s.readings.t_ns.push_back(t);
    s.readings.y_mps2.push_back(f + sd_mps2 * Vec3(noise.normal(), noise.normal(), noise.normal()));
    t += kStep_ns;
  };
  const int n_dwell = static_cast<int>(dwell_s * kRate_hz), n_move = static_cast<int>(move_s * kRate_hz);
  for (std::size_t k = 0; k < ups.size(); ++k) {
    const Vec3 u = ups[k].normalized();
    s.windows.push_back({u, t, t + (n_dwell - 1) * kStep_ns});
    for (int j = 0; j < n_dwell; ++j) push(kG * u);
    if (k + 1 < ups.size())
      for (int j = 1; j <= n_move; ++j) {
        const double a = static_cast<double>(j) / (n_move + 1);
        push(kG * ((1 - a) * u + a * ups[k + 1].normalized()).normalized());
      }
  }
  return s;
}

const std::vector<Vec3> kSix = {Vec3::UnitX(),  -Vec3::UnitX(), Vec3::UnitY(),
                                -Vec3::UnitY(), Vec3::UnitZ(),  -Vec3::UnitZ()};

study::PipelineConfig config(std::vector<std::string> methods) {
  study::PipelineConfig c;
  c.methods = std::move(methods);
  c.detector.window_s = 0.5;
  c.detector.min_interval_s = 1.0;
  c.detector.trim_s = 0.2;
  return c;
}

const study::MethodOutcome& outcome(const study::PipelineResult& r, const std::string& m) {
  const study::MethodOutcome* o = r.find(m);
  if (!o) throw std::logic_error("no outcome for " + m);
  return *o;
}

std::string write_temp(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("accelbench_degenerate_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p.string();
}

}  // namespace

// The synthetic record itself is sound: six positions calibrate.
TEST(Degenerate, ControlSixPositionsCalibrate) {
  const Synth s = synth(kSix);
  const study::PipelineResult r = study::run_pipeline(s.readings, &s.windows, config({"known_pose"}));
  ASSERT_TRUE(r.detect_failure.empty()) << r.detect_failure;
  EXPECT_EQ(r.intervals.size(), 6u);
  EXPECT_TRUE(outcome(r, "known_pose").ok()) << outcome(r, "known_pose").failure;
}

TEST(Degenerate, ScheduleOfOnePose) {
  const Synth s = synth({Vec3::UnitZ()}, 10.0);
  const study::PipelineResult r =
      study::run_pipeline(s.readings, &s.windows, config({"known_pose", "orientation_free"}));
  for (const char* m : {"known_pose", "orientation_free"}) {
    SCOPED_TRACE(m);
    const auto& o = outcome(r, m);
    ASSERT_FALSE(o.ok());
    EXPECT_THAT(o.failure, HasSubstr("1 pose")) << o.failure;
  }
}

TEST(Degenerate, CoplanarPosesFor12ParameterModel) {
  // eight directions, all in the body xy plane: the response along z cannot be told from b_z
  std::vector<Vec3> ups;
  for (int k = 0; k < 8; ++k)
    ups.emplace_back(std::cos(k * units::kPi / 4), std::sin(k * units::kPi / 4), 0.0);
  const Synth s = synth(ups);
  const study::PipelineResult r = study::run_pipeline(s.readings, &s.windows, config({"known_pose"}));
  ASSERT_TRUE(r.detect_failure.empty()) << r.detect_failure;
  ASSERT_EQ(r.intervals.size(), 8u);
  const auto& o = outcome(r, "known_pose");
  ASSERT_FALSE(o.ok());
  EXPECT_THAT(o.failure, HasSubstr("one plane")) << o.failure;
  EXPECT_THAT(o.failure, HasSubstr("undetermined")) << o.failure;
  EXPECT_THAT(o.failure, HasSubstr("M22")) << o.failure;  // the response along the plane's normal
}

TEST(Degenerate, ConstantReadingsOnOneAxis) {
  Synth s = synth(kSix);
  for (auto& y : s.readings.y_mps2) y(1) = 0.25;  // a dead y axis
  const study::PipelineResult r = study::run_pipeline(s.readings, &s.windows, config({"known_pose"}));
  EXPECT_THAT(r.detect_failure, HasSubstr("axis 1"));
  EXPECT_THAT(r.detect_failure, HasSubstr("dead axis"));
  const auto& o = outcome(r, "known_pose");
  ASSERT_FALSE(o.ok());
  EXPECT_THAT(o.failure, HasSubstr("dead axis"));
}

TEST(Degenerate, ReadingsSaturatedInEveryPose) {
  // a ±0.5 g range: in every one of the six positions one axis sees 1 g and is clipped
  Synth s = synth(kSix);
  const double range = 0.5 * kG;
  model::clip_to_range(s.readings, range);
  const study::PipelineResult r =
      study::run_pipeline(s.readings, &s.windows, config({"known_pose", "orientation_free"}));
  EXPECT_THAT(r.detect_failure, HasSubstr("saturated"));
  for (const char* m : {"known_pose", "orientation_free"}) {
    SCOPED_TRACE(m);
    const auto& o = outcome(r, m);
    ASSERT_FALSE(o.ok());
    EXPECT_THAT(o.failure, HasSubstr("saturated"));
  }
}

TEST(Degenerate, DataFileOfOneLine) {
  const std::string header =
      "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m "
      "s^-2],a_RS_S_y [m s^-2],"
      "a_RS_S_z [m s^-2]\n";
  // header only: no data
  const std::string only_header = write_temp("only_header.csv", header);
  try {
    (void)study::read_euroc(only_header);
    ADD_FAILURE() << "a header-only file was read";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("only_header.csv"));
    EXPECT_THAT(e.what(), HasSubstr("no data"));
  }
  // one sample: read, then the detector says the record is shorter than a window
  const std::string one = write_temp("one_row.csv", header + "1000000000,0,0,0,0.1,-0.2,9.8\n");
  const model::Readings r1 = study::read_euroc(one);
  ASSERT_EQ(r1.size(), 1u);
  const study::PipelineResult p = study::run_pipeline(r1, nullptr, config({"orientation_free"}));
  EXPECT_THAT(p.detect_failure, HasSubstr("1 samples"));
  EXPECT_THAT(p.detect_failure, HasSubstr("shorter than one window"));
  EXPECT_FALSE(outcome(p, "orientation_free").ok());
  // the same in imu_tk form
  const model::Readings r2 = study::read_imutk(write_temp("one_row.txt", "0.5 0.1 -0.2 9.8\n"));
  ASSERT_EQ(r2.size(), 1u);
  EXPECT_THROW((void)calib::detect_static(r2, config({}).detector), Error);
}

TEST(Degenerate, TimestampGapLongerThanADwell) {
  // six positions with 3 s dwells; the samples of the fourth dwell (and its moves) are missing
  Synth s = synth(kSix);
  const std::int64_t gap_from = s.windows[3].start_ns - kStep_ns * 50,
                     gap_to = s.windows[3].end_ns + kStep_ns * 50;
  model::Readings cut;
  cut.sample_rate_hz = s.readings.sample_rate_hz;
  for (std::size_t j = 0; j < s.readings.size(); ++j)
    if (s.readings.t_ns[j] < gap_from || s.readings.t_ns[j] > gap_to) {
      cut.t_ns.push_back(s.readings.t_ns[j]);
      cut.y_mps2.push_back(s.readings.y_mps2[j]);
    }
  const study::PipelineResult r = study::run_pipeline(cut, &s.windows, config({"known_pose"}));
  EXPECT_THAT(r.detect_failure, HasSubstr("gap"));
  EXPECT_THAT(r.detect_failure, HasSubstr("pose 3"));  // the pose that was never recorded
  EXPECT_FALSE(outcome(r, "known_pose").ok());
  // without a schedule there is nothing to miss: the detector splits at the gap and goes on
  const study::PipelineResult free = study::run_pipeline(cut, nullptr, config({"orientation_free"}));
  EXPECT_TRUE(free.detect_failure.empty()) << free.detect_failure;
  EXPECT_EQ(free.intervals.size(), 5u);
}

// A scenario whose white noise (10 g per sample) hides the moves: the detector finds no static
// interval, says so, and `run` counts every trial of every method as failed with that reason.
TEST(Degenerate, NoiseSoHighNoStaticIntervalIsFound) {
  const study::Scenario sc = study::load_scenario_text(R"(name: drowned
seed: 5
schedule: {preset: six_position, dwell_s: 2.0, transition_s: 1.0, initial_rest_s: 1.0}
sensor:
  sample_rate_hz: 100
  noise: {noise_density_ug_rthz: 1.0e6}
calibration:
  methods: [known_pose, orientation_free]
  detector: {window_s: 0.5, min_interval_s: 1.0, trim_s: 0.2}
montecarlo: {trials: 4}
)",
                                                       "drowned.yaml");
  const fs::path out = fs::temp_directory_path() / ("accelbench_drowned_" + std::to_string(::getpid()));
  study::RunOptions opt;
  opt.out_dir = out.string();
  opt.plots = false;
  const study::RunResult r = study::run_study(sc, opt);
  EXPECT_TRUE(r.complete);
  EXPECT_EQ(r.trials_done, 4u);
  for (const char* m : {"known_pose", "orientation_free"}) {
    SCOPED_TRACE(m);
    const auto& mj = r.summary["methods"][m];
    EXPECT_EQ(mj["failures"].get<int>(), 4);
    ASSERT_TRUE(mj["failure_reasons"].is_object());
    bool said = false;
    for (const auto& [reason, count] : mj["failure_reasons"].items())
      said = said || reason.find("no static interval") != std::string::npos;
    EXPECT_TRUE(said) << mj["failure_reasons"].dump();
  }
  std::ifstream csv(out / "trials.csv");
  std::string line, all;
  while (std::getline(csv, line)) all += line + "\n";
  EXPECT_THAT(all, HasSubstr("failed"));
  EXPECT_THAT(all, HasSubstr("no static interval"));
  fs::remove_all(out);
}
