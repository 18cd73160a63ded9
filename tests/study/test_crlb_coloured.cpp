// The interval means under the whole noise model: each process's covariance against the sample
// covariance of the means of readings from the real forward model, and the bounds that use it
// against the white-noise bounds where the noise is white.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "accelbench/model/accelerometer.hpp"
#include "accelbench/study/engine/crlb.hpp"
#include "accelbench/study/engine/truth.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "accelbench/study/scenario/scenario.hpp"
#include "calib/synth.hpp"

using namespace accelbench;
using study::CrlbInterval;

namespace {

constexpr double g = units::kStandardGravity_mps2;

struct Span {
  long long a, n;
};

// Ten seconds at rest; intervals of different lengths, two of them one sample apart (the filter
// couples those), the last far away.
const std::vector<Span> kSpans = {{50, 200}, {251, 100}, {600, 300}};

model::MotionSeries rest(double seconds) {
  model::MotionSeries m;
  m.dt_ns = 1'000'000;  // 1 kHz physics
  m.f_B_mps2.assign(static_cast<std::size_t>(std::llround(seconds * 1000.0)), Vec3(0.3, -0.2, g));
  return m;
}

std::vector<CrlbInterval> crlb_intervals(const model::SensorParams& p) {
  std::vector<CrlbInterval> v;
  for (const Span& s : kSpans) {
    CrlbInterval c;
    c.f_B_mps2 = Vec3(0.3, -0.2, g);
    c.samples = static_cast<double>(s.n);
    c.sigma_mps2 = study::white_noise_sigma(p, c.f_B_mps2, 25.0);
    c.start_s = static_cast<double>(s.a) / p.acq.sample_rate_hz;
    c.end_s = static_cast<double>(s.a + s.n - 1) / p.acq.sample_rate_hz;
    v.push_back(c);
  }
  return v;
}

// Per axis, the sample covariance of the interval means over `trials` records of the forward model.
std::array<Eigen::MatrixXd, 3> sample_covariance(const model::SensorParams& p, int trials) {
  const model::MotionSeries m = rest(10.0);
  const auto K = static_cast<Eigen::Index>(kSpans.size());
  std::array<Eigen::MatrixXd, 3> means;
  for (auto& x : means) x = Eigen::MatrixXd::Zero(trials, K);
  for (int t = 0; t < trials; ++t) {
    const model::Readings r = model::simulate_readings(p, m, {77, static_cast<std::uint64_t>(t)});
    for (Eigen::Index k = 0; k < K; ++k) {
      const Span s = kSpans[static_cast<std::size_t>(k)];
      Vec3 sum = Vec3::Zero();
      for (long long j = s.a; j < s.a + s.n; ++j) sum += r.y_mps2[static_cast<std::size_t>(j)];
      for (int i = 0; i < 3; ++i)
        means[static_cast<std::size_t>(i)](t, k) = sum[i] / static_cast<double>(s.n);
    }
  }
  std::array<Eigen::MatrixXd, 3> C;
  for (int i = 0; i < 3; ++i) {
    const Eigen::MatrixXd& x = means[static_cast<std::size_t>(i)];
    const Eigen::MatrixXd d = x.rowwise() - x.colwise().mean();
    C[static_cast<std::size_t>(i)] = d.transpose() * d / static_cast<double>(trials - 1);
  }
  return C;
}

// Every entry within 4 sampling SE of the model: a sample covariance of Gaussian means has
// sd √((C_kk C_ll + C_kl²)/(T − 1)).
void expect_matches(const model::SensorParams& p, int trials, double physics_rate_hz) {
  const auto model_C = study::interval_mean_covariance(p, crlb_intervals(p), physics_rate_hz);
  const auto sample_C = sample_covariance(p, trials);
  for (int i = 0; i < 3; ++i) {
    const Eigen::MatrixXd& M = model_C[static_cast<std::size_t>(i)];
    const Eigen::MatrixXd& S = sample_C[static_cast<std::size_t>(i)];
    for (Eigen::Index k = 0; k < M.rows(); ++k)
      for (Eigen::Index l = k; l < M.cols(); ++l) {
        const double se = std::sqrt((M(k, k) * M(l, l) + M(k, l) * M(k, l)) / (trials - 1));
        EXPECT_NEAR(S(k, l), M(k, l), 4 * se) << "axis " << i << " intervals " << k << ", " << l;
      }
  }
}

model::SensorParams base_sensor() {
  model::SensorParams p;
  p.acq.sample_rate_hz = 100.0;
  return p;
}

}  // namespace

TEST(CrlbColoured, WhiteNoiseIsSigmaSquaredOverN) {
  model::SensorParams p = base_sensor();
  p.noise.noise_density_mps2_rthz = Vec3(2e-3, 3e-3, 1e-3);
  const auto ivs = crlb_intervals(p);
  const auto C = study::interval_mean_covariance(p, ivs);
  for (int i = 0; i < 3; ++i)
    for (std::size_t k = 0; k < ivs.size(); ++k)
      for (std::size_t l = 0; l < ivs.size(); ++l)
        EXPECT_DOUBLE_EQ(C[i](k, l),
                         k == l ? ivs[k].sigma_mps2[i] * ivs[k].sigma_mps2[i] / ivs[k].samples : 0.0);
  expect_matches(p, 2000, 1000.0);
}

TEST(CrlbColoured, AntialiasFilteredWhiteNoiseMatchesTheForwardModel) {
  model::SensorParams p = base_sensor();
  p.noise.noise_density_mps2_rthz = Vec3(2e-3, 3e-3, 1e-3);
  p.acq.antialias_order = 2;
  p.acq.antialias_bandwidth_hz = 8.0;  // low: the correlation spans several output samples
  const auto C = study::interval_mean_covariance(p, crlb_intervals(p), 1000.0);
  EXPECT_GT(C[0](0, 1), 0.0);  // the adjacent intervals are coupled by the filter ...
  EXPECT_EQ(C[0](0, 2), 0.0);  // ... the far one is not
  expect_matches(p, 2000, 1000.0);
  EXPECT_THROW(study::interval_mean_covariance(p, crlb_intervals(p)), Error);  // no physics rate
}

TEST(CrlbColoured, GaussMarkovMatchesTheForwardModel) {
  model::SensorParams p = base_sensor();
  p.noise.noise_density_mps2_rthz = Vec3::Constant(1e-4);
  p.noise.bias_instability_mps2 = Vec3(1e-3, 2e-3, 5e-4);
  p.noise.bias_instability_tau_s = Vec3(3.0, 0.5, 20.0);
  expect_matches(p, 3000, 1000.0);
}

TEST(CrlbColoured, RandomWalkMatchesTheForwardModel) {
  model::SensorParams p = base_sensor();
  p.noise.noise_density_mps2_rthz = Vec3::Constant(1e-4);
  p.noise.random_walk_mps3_rthz = Vec3(1e-3, 3e-4, 2e-3);
  expect_matches(p, 3000, 1000.0);
}

TEST(CrlbColoured, QuantizationAddsLsbSquaredOverTwelvePerSample) {
  // σ = LSB: the rounding error is uniform and independent of the signal (it acts as noise).
  // The LSB²/12 is a twelfth of σ², so the diagonal is pooled over the intervals and axes: its
  // ratio to the model has SE √(2 / (T · 9)), 0.5 % at T = 4000, against the 8 % the term adds.
  model::SensorParams p = base_sensor();
  p.noise.noise_density_mps2_rthz = Vec3::Constant(1e-3);
  p.acq.resolution_mps2 = 1e-3 * std::sqrt(100.0);
  const int T = 4000;
  const auto M = study::interval_mean_covariance(p, crlb_intervals(p));
  const auto S = sample_covariance(p, T);
  double ratio = 0.0;
  for (int i = 0; i < 3; ++i)
    for (Eigen::Index k = 0; k < 3; ++k) ratio += S[i](k, k) / M[i](k, k) / 9.0;
  EXPECT_NEAR(ratio, 1.0, 4 * std::sqrt(2.0 / (T * 9.0)));
  expect_matches(p, 2000, 1000.0);
}

TEST(CrlbColoured, EveryProcessTogetherMatchesTheForwardModel) {
  model::SensorParams p = base_sensor();
  p.noise.noise_density_mps2_rthz = Vec3(1e-3, 2e-3, 5e-4);
  p.noise.bias_instability_mps2 = Vec3(5e-4, 1e-3, 3e-4);
  p.noise.bias_instability_tau_s = Vec3(3.0, 1.0, 10.0);
  p.noise.random_walk_mps3_rthz = Vec3(3e-4, 1e-4, 5e-4);
  p.acq.antialias_order = 2;
  p.acq.antialias_bandwidth_hz = 20.0;
  p.acq.resolution_mps2 = 2e-3;
  expect_matches(p, 2000, 1000.0);
}

TEST(CrlbColoured, OverlappingIntervalsWithCoupledNoiseAreRefused) {
  model::SensorParams p = base_sensor();
  p.noise.noise_density_mps2_rthz = Vec3::Constant(1e-3);
  std::vector<CrlbInterval> ivs(2);
  for (auto& c : ivs) {
    c.f_B_mps2 = Vec3(0, 0, g);
    c.samples = 100;
    c.sigma_mps2 = Vec3::Constant(0.01);
  }
  EXPECT_NO_THROW(study::interval_mean_covariance(p, ivs));  // white: the times do not matter
  p.noise.random_walk_mps3_rthz = Vec3::Constant(1e-4);
  EXPECT_THROW(study::interval_mean_covariance(p, ivs), Error);
}

TEST(CrlbColoured, WhiteNoiseBoundsEqualTheWhiteNoiseBounds) {
  model::SensorParams p = base_sensor();
  p.noise.noise_density_mps2_rthz = Vec3(2e-3, 3e-3, 1e-3);
  p.noise.noise_orientation_coeff = Vec3(0.1, 0.0, 0.2);
  model::LinearCalibration truth;
  truth.M << 1.006, 0.044, -0.07,  //
      0.12, 0.988, 0.026,          //
      -0.056, 0.087, 1.021;
  truth.b_mps2 = Vec3(-0.739, 0.404, 0.785);
  std::vector<CrlbInterval> ivs;
  double t = 1.0;
  for (const Vec3& d : calib::test::dodecahedron()) {
    CrlbInterval c;
    c.f_B_mps2 = g * d;
    c.samples = 300 + 10 * static_cast<double>(ivs.size());
    c.sigma_mps2 = study::white_noise_sigma(p, c.f_B_mps2, 25.0);
    c.start_s = t;
    c.end_s = t + (c.samples - 1) / 100.0;
    t = c.end_s + 2.0;
    ivs.push_back(c);
  }
  EXPECT_FALSE(study::noise_is_coloured(p));
  const auto a = study::crlb_known_pose(ivs), b = study::crlb_known_pose_noise(p, ivs);
  ASSERT_TRUE(a && b);
  EXPECT_LE((*a - *b).norm(), 1e-10 * a->norm());
  const auto c = study::crlb_orientation_free(truth, ivs),
             d = study::crlb_orientation_free_noise(truth, p, ivs);
  ASSERT_TRUE(c && d);
  EXPECT_LE((*c - *d).norm(), 1e-10 * c->norm());

  // Coloured noise: the bound grows (a common bias drift is not averaged away by more poses).
  p.noise.bias_instability_mps2 = Vec3::Constant(2e-4);
  p.noise.bias_instability_tau_s = Vec3::Constant(100.0);
  p.noise.random_walk_mps3_rthz = Vec3::Constant(1e-5);
  const auto e = study::crlb_known_pose_noise(p, ivs);
  const auto f = study::crlb_orientation_free_noise(truth, p, ivs);
  ASSERT_TRUE(e && f);
  for (int j = 0; j < 12; ++j) EXPECT_GT((*e)(j, j), (*a)(j, j)) << j;
  for (int j = 0; j < 9; ++j) EXPECT_GT((*f)(j, j), (*c)(j, j)) << j;
}

TEST(CrlbColoured, TheLinearMethodsModelTheNoiseAndQuantizationWhereItIsNoise) {
  model::SensorParams p = base_sensor();
  p.noise.noise_density_mps2_rthz = Vec3::Constant(1e-3);  // 0.01 m/s² a sample at 100 Hz
  p.noise.bias_instability_mps2 = Vec3::Constant(1e-4);
  p.noise.bias_instability_tau_s = Vec3::Constant(10.0);
  p.noise.random_walk_mps3_rthz = Vec3::Constant(1e-5);
  p.acq.antialias_order = 2;
  p.acq.antialias_bandwidth_hz = 20.0;
  p.acq.resolution_mps2 = 1e-3;
  study::Scenario sc;
  sc.sensor = p;
  for (const char* m : {"known_pose", "orientation_free", "known_pose_gls", "orientation_free_gls"})
    EXPECT_TRUE(study::method_caveats(m, sc).empty()) << m;
  EXPECT_FALSE(study::method_caveats("pose_refine", sc).empty());
  // An LSB above the filtered per-sample sd (≈ 0.0067 m/s² through the 20 Hz filter): a bias, not noise.
  sc.sensor.acq.resolution_mps2 = 0.008;
  ASSERT_EQ(study::method_caveats("known_pose", sc).size(), 1u);
  EXPECT_NE(study::method_caveats("known_pose", sc)[0].find("quantization"), std::string::npos);
}

TEST(CrlbColoured, AScenarioWithColouredNoiseDefaultsToTheGlsFits) {
  const std::string base = "name: t\nschedule: {preset: dodecahedron_20}\n";
  EXPECT_EQ(study::load_scenario_text(base, "t.yaml").calibration.methods,
            (std::vector<std::string>{"known_pose", "orientation_free"}));
  const auto sc = study::load_scenario_text(base + "sensor: {resolution_mg: 0.5}\n", "t.yaml");
  EXPECT_EQ(sc.calibration.methods, (std::vector<std::string>{"known_pose_gls", "orientation_free_gls"}));
  EXPECT_EQ(sc.resolved["calibration"]["methods"],
            nlohmann::json({"known_pose_gls", "orientation_free_gls"}));
  const auto listed = study::load_scenario_text(
      base + "sensor: {resolution_mg: 0.5}\ncalibration: {methods: [known_pose]}\n", "t.yaml");
  EXPECT_EQ(listed.calibration.methods, std::vector<std::string>{"known_pose"});
}
