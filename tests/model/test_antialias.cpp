// The anti-alias filter's exact output autocovariance (model/antialias.hpp) against the sensor
// model's own filtered and decimated noise.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "accelbench/model/accelerometer.hpp"
#include "accelbench/model/antialias.hpp"

using namespace accelbench;

namespace {

TEST(Antialias, WithoutFilterTheNoiseIsWhiteAtTheSampleRateExactly) {
  model::Acquisition acq;
  acq.sample_rate_hz = 250;
  const auto g = model::antialias_autocovariance(acq, 1000, 4);
  ASSERT_EQ(g.size(), 5u);
  EXPECT_EQ(g[0], 250.0);
  for (std::size_t h = 1; h < g.size(); ++h) EXPECT_EQ(g[h], 0.0);
}

// 200,000 output samples of the sensor model's white noise (density N) through its order-2
// filter at 1 kHz, decimated by 5. The sample autocovariance γ̂(h) = Σ x_t x_{t+h} / n (zero
// mean known) has Bartlett's variance (1/n) Σ_k [γ(k)² + γ(k+h) γ(k−h)], evaluated with the
// exact γ; every lag 0..5 on each axis within 4.5 of its SE (18 comparisons).
TEST(Antialias, MatchesTheSampleAutocovarianceOfTheSensorModel) {
  for (int order : {1, 2}) {
    model::SensorParams p;
    p.acq.sample_rate_hz = 200;
    p.acq.antialias_order = order;
    p.acq.antialias_bandwidth_hz = 60;
    const double N = 2e-3;
    p.noise.noise_density_mps2_rthz = Vec3::Constant(N);
    model::MotionSeries m;
    m.f_B_mps2.assign(1'000'000, Vec3::Zero());
    const auto r = model::simulate_readings(p, m, {7, 0});
    const std::size_t n = r.size();
    const std::size_t L = 80;
    const auto g = model::antialias_autocovariance(p.acq, 1000, L);
    for (std::size_t h = 0; h <= 5; ++h) {
      double var = 0.0;
      for (long k = -static_cast<long>(L - 6); k <= static_cast<long>(L - 6); ++k) {
        const auto at = [&](long j) { return g[static_cast<std::size_t>(std::abs(j))] * N * N; };
        var += at(k) * at(k) + at(k + static_cast<long>(h)) * at(k - static_cast<long>(h));
      }
      const double se = std::sqrt(var / static_cast<double>(n));
      for (int i = 0; i < 3; ++i) {
        double s = 0.0;
        for (std::size_t t = 0; t + h < n; ++t) s += r.y_mps2[t][i] * r.y_mps2[t + h][i];
        EXPECT_NEAR(s / static_cast<double>(n), g[h] * N * N, 4.5 * se)
            << "order " << order << " lag " << h << " axis " << i;
      }
    }
    // Correlated, and less variance than white noise at f_s: what the estimator must undo.
    EXPECT_GT(g[1] / g[0], 0.05) << order;
    EXPECT_LT(g[0], 200.0 * (order == 2 ? 0.95 : 1.2)) << order;
  }
}

TEST(Antialias, InvalidFiltersAreRefusedByField) {
  const auto refused = [](model::AntialiasFilter f, double fs, const std::string& what) {
    try {
      model::validate(f, fs);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  refused({3, 40, 1000}, 100, "order 3");
  refused({2, 0, 1000}, 100, "bandwidth 0");
  refused({2, 600, 1000}, 100, "below half");
  refused({2, 40, 0}, 100, "physics rate 0");
  refused({2, 40, 1050}, 100, "not a whole multiple");
  refused({2, 20, 50}, 100, "not a whole multiple");
  EXPECT_NO_THROW(model::validate({2, 40, 1000}, 100));
  EXPECT_NO_THROW(model::validate({0, 0, 0}, 100));
}

}  // namespace
