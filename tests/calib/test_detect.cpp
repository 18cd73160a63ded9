// Static-interval detection: exactly the dwells, never across a transition; clear errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "accelbench/calib/intervals.hpp"
#include "accelbench/model/accelerometer.hpp"
#include "synth.hpp"

namespace accelbench::calib {
namespace {

using test::kG;
using ::testing::HasSubstr;

struct Case {
  const char* name;
  std::vector<Vec3> poses;
  double dwell_s, transition_s, sigma_g;
};

void expect_exact_dwells(const Case& c, std::uint64_t seed) {
  test::SynthSpec spec;
  spec.up_B = c.poses;
  spec.dwell_s = c.dwell_s;
  spec.transition_s = c.transition_s;
  spec.det = test::linear_sensor();
  spec.sigma_mps2 = Vec3::Constant(c.sigma_g * kG);
  spec.seed = seed;
  const test::Synth s = test::synthesize(spec);
  const DetectionReport r = detect_static_report(s.readings, DetectorConfig{});
  SCOPED_TRACE(std::string(c.name) + " dwell " + std::to_string(c.dwell_s) + " s, transition " +
               std::to_string(c.transition_s) + " s, noise " + std::to_string(c.sigma_g) + " g, seed " +
               std::to_string(seed));
  ASSERT_EQ(r.intervals.size(), c.poses.size());
  // The same schedule without noise: the true force at every sample.
  test::SynthSpec clean = spec;
  clean.sigma_mps2.setZero();
  const test::Synth t = test::synthesize(clean);
  for (std::size_t k = 0; k < c.poses.size(); ++k) {
    const StaticInterval& iv = r.intervals[k];
    // One dwell each, never reaching into the middle of a transition ...
    const auto quarter = units::s_to_ns(c.transition_s / 4);
    EXPECT_GE(iv.start_ns, s.static_begin_ns[k] - quarter) << "interval " << k;
    EXPECT_LE(iv.end_ns, s.static_end_ns[k] + quarter) << "interval " << k;
    // ... and no transition sample that matters: the true force averaged over the interval
    // equals the pose's force to within 5 % of the mean's standard error σ/√n (a bias that
    // small costs < 0.3 % of efficiency), or 1e-9 m/s² without noise.
    Vec3 mean = Vec3::Zero();
    for (std::size_t j = iv.begin; j < iv.end; ++j) mean += t.readings.y_mps2[j];
    mean /= static_cast<double>(iv.samples);
    std::size_t mid = 0;
    while (t.readings.t_ns[mid] < (s.windows[k].start_ns + s.windows[k].end_ns) / 2) ++mid;
    const double se = c.sigma_g * kG / std::sqrt(static_cast<double>(iv.samples));
    // The hardest case, 1 s dwells at 0.01 g with 2 s transitions, is held to 0.12 σ/√n, a cost
    // of < 1.5 % of that mean's efficiency. There the onset is slow and the noise high; the edge
    // test, which never cuts a still end (refine_edges), leaves a worst 0.102 and an rms of 0.010
    // over 3,800 intervals (100 seeds of the dodecahedron, six-position and 12-pose tumble).
    const bool hardest = c.sigma_g >= 1e-2 && c.transition_s >= 2.0 && c.dwell_s <= 1.0;
    EXPECT_LE((mean - t.readings.y_mps2[mid]).cwiseAbs().maxCoeff(),
              std::max((hardest ? 0.12 : 0.05) * se, 1e-9))
        << "interval " << k;
    // ... covering most of the dwell.
    const double covered = static_cast<double>(std::min(iv.end_ns, s.windows[k].end_ns) -
                                               std::max(iv.start_ns, s.windows[k].start_ns));
    EXPECT_GT(covered, 0.45 * static_cast<double>(s.windows[k].end_ns - s.windows[k].start_ns))
        << "interval " << k;
  }
  if (c.sigma_g > 0) {
    // The noise floor estimate is the injected sd. Its relative SE: an sd from N samples has
    // 1/√(2N); the median of window variances is ~64 % efficient, so 1/√(2·0.64·N) with N the
    // static samples; allowed at 4 SE.
    double n_static = 0;
    for (const auto& iv : r.intervals) n_static += static_cast<double>(iv.samples);
    const double tol = 4.0 / std::sqrt(2.0 * 0.64 * n_static);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.noise_sd_mps2(i), c.sigma_g * kG, tol * c.sigma_g * kG);
  }
}

// Every dwell of every schedule, at 30 seeds each (1,800 records): a detector that loses one
// dwell in a few hundred records fails here. One whose edge test ignored the noise of the mean
// it compares the ends with lost a 1 s dwell in 8 of 1,200 records.
TEST(DetectStatic, FindsExactlyTheDwells) {
  const std::vector<Vec3> flip = {Vec3::UnitZ(), -Vec3::UnitZ()};
  const std::vector<Vec3> planar = {Vec3::UnitZ(), -Vec3::UnitZ(), -Vec3::UnitX(), Vec3::UnitX()};
  for (const auto& poses : {test::dodecahedron(), test::six_position(), flip, planar, test::tumble(12)})
    for (double dwell : {1.0, 5.0})
      for (double transition : {1.0, 2.0})
        for (double sigma_g : {1e-4, 1e-3, 1e-2})
          for (std::uint64_t seed = 1; seed <= 30; ++seed)
            expect_exact_dwells({"preset", poses, dwell, transition, sigma_g}, seed);
}

TEST(DetectStatic, NoiseFreeRecord) {
  test::SynthSpec spec;
  spec.up_B = test::dodecahedron();
  spec.det = test::linear_sensor();
  const test::Synth s = test::synthesize(spec);
  const auto iv = detect_static(s.readings, DetectorConfig{});
  ASSERT_EQ(iv.size(), 20u);
  for (std::size_t k = 0; k < iv.size(); ++k) {
    EXPECT_GE(iv[k].start_ns, s.static_begin_ns[k]);  // noise-free: not one moving sample
    EXPECT_LE(iv[k].end_ns, s.static_end_ns[k]);
    EXPECT_LT(iv[k].sd_mps2.maxCoeff(), 1e-12);
  }
}

TEST(DetectStatic, IntervalStatisticsArePopulationMeanAndSd) {
  model::Readings r;
  r.sample_rate_hz = 100;
  for (int k = 0; k < 10; ++k) {
    r.t_ns.push_back(k * 10'000'000LL);
    r.y_mps2.emplace_back(k, 2.0 * (k % 2), 1.0);
  }
  const StaticInterval s = summarize(r, 2, 6);  // x = 2, 3, 4, 5
  EXPECT_EQ(s.samples, 4u);
  EXPECT_DOUBLE_EQ(s.mean_mps2.x(), 3.5);
  EXPECT_DOUBLE_EQ(s.sd_mps2.x(), std::sqrt(1.25));  // population sd
  EXPECT_DOUBLE_EQ(s.sd_mps2.y(), 1.0);
  EXPECT_EQ(s.start_ns, 20'000'000);
  EXPECT_EQ(s.end_ns, 50'000'000);
}

void expect_error(const model::Readings& r, const std::string& part, DetectorConfig c = {}) {
  try {
    detect_static(r, c);
    ADD_FAILURE() << "no error, expected one mentioning '" << part << "'";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(part));
  }
}

TEST(DetectStatic, ErrorsSayWhy) {
  test::SynthSpec spec;
  spec.up_B = test::six_position();
  spec.det = test::linear_sensor();
  spec.sigma_mps2 = Vec3::Constant(1e-3);
  test::Synth s = test::synthesize(spec);

  model::Readings shortr = s.readings;
  shortr.y_mps2.resize(20);
  shortr.t_ns.resize(20);
  expect_error(shortr, "shorter than one window");

  model::Readings dead = s.readings;
  for (auto& y : dead.y_mps2) y.y() = 0.25;
  expect_error(dead, "axis 1 reads the constant");

  model::Readings nan = s.readings;
  nan.y_mps2[100].x() = std::numeric_limits<double>::quiet_NaN();
  expect_error(nan, "sample 100 is not finite");

  // Noise so high that the motion is hidden: the whole record looks static but its mean moves.
  test::SynthSpec loud = spec;
  loud.sigma_mps2 = Vec3::Constant(3.0 * kG);
  expect_error(test::synthesize(loud).readings, "hidden in the noise");

  // Dwell shorter than the minimum interval.
  test::SynthSpec brief = spec;
  brief.dwell_s = 0.3;
  brief.rest_s = 0.0;
  expect_error(test::synthesize(brief).readings, "shorter than min_interval_s");

  DetectorConfig bad;
  bad.window_s = -1;
  expect_error(s.readings, "window_s = -1", bad);
}

TEST(DetectStatic, TimestampGapSplitsAnInterval) {
  test::SynthSpec spec;
  spec.up_B = {Vec3::UnitZ(), -Vec3::UnitZ()};
  spec.dwell_s = 10.0;
  spec.rest_s = 0.0;
  spec.det = test::linear_sensor();
  spec.sigma_mps2 = Vec3::Constant(1e-3);
  test::Synth s = test::synthesize(spec);
  // Remove 2 s from the middle of the first dwell.
  model::Readings r;
  r.sample_rate_hz = 100;
  for (std::size_t j = 0; j < s.readings.size(); ++j) {
    const double t = units::ns_to_s(s.readings.t_ns[j]);
    if (t >= 4.0 && t < 6.0) continue;
    r.t_ns.push_back(s.readings.t_ns[j]);
    r.y_mps2.push_back(s.readings.y_mps2[j]);
  }
  const auto iv = detect_static(r, DetectorConfig{});
  ASSERT_EQ(iv.size(), 3u);
  EXPECT_LT(iv[0].end_ns, units::s_to_ns(4.0));
  EXPECT_GE(iv[1].start_ns, units::s_to_ns(6.0));
}

// Two poses with nothing between them (a step in the readings, as from a knock, or a file with
// the moves cut out): every window across the step is moving, so the two dwells are two
// intervals, never one whose mean is halfway between the poses.
TEST(DetectStatic, StepBetweenTwoPosesIsTwoIntervals) {
  test::SynthSpec spec;
  spec.up_B = {Vec3::UnitX(), Vec3::UnitY()};
  spec.dwell_s = 5.0;
  spec.transition_s = 0.0;
  spec.rest_s = 0.0;
  spec.det = test::linear_sensor();
  spec.sigma_mps2 = Vec3::Constant(1e-2);
  const test::Synth s = test::synthesize(spec);
  const auto iv = detect_static(s.readings, DetectorConfig{});
  ASSERT_EQ(iv.size(), 2u);
  const model::LinearCalibration lin = model::linear_part(test::linear_sensor());
  for (std::size_t k = 0; k < 2; ++k) {
    const Vec3 f_truth = lin.forward(kG * spec.up_B[k]);
    // within 5 standard errors of the pose's true mean reading on every axis
    EXPECT_LT((iv[k].mean_mps2 - f_truth).cwiseAbs().maxCoeff(),
              5.0 * 1e-2 / std::sqrt(static_cast<double>(iv[k].samples)))
        << "interval " << k;
    EXPECT_LT(iv[k].sd_mps2.maxCoeff(), 1.5e-2) << "interval " << k << " straddles the step";
  }
}

// A triad clipped in every pose (range ±0.5 g: the axis along gravity reads the range): the
// clipped axis carries no noise, which must not collapse the noise floor; the detector finds
// the dwells and then refuses them because they hold clipped readings, saying so.
TEST(DetectStatic, ClippedInEveryPoseSaysSaturated) {
  test::SynthSpec spec;
  spec.up_B = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ(), -Vec3::UnitX(), -Vec3::UnitY(), -Vec3::UnitZ()};
  spec.det = test::linear_sensor();
  spec.sigma_mps2 = Vec3::Constant(1e-2);
  test::Synth s = test::synthesize(spec);
  const double range = 0.5 * kG;
  model::clip_to_range(s.readings, range);
  // all six dwells found (the floor did not collapse), each refused for its clipped axis
  expect_error(s.readings, "all 6 static intervals hold readings saturated");
}

}  // namespace
}  // namespace accelbench::calib
