// The detector computes its window variances block by block, and computes them twice for a
// record longer than max_stored_windows instead of keeping three doubles a window: on a seeded recording
// (eight poses, linear moves, a 2 s timestamp gap inside the third dwell) it finds what the stored-variance
// detector found, to the bit (the figures below were printed by that detector).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

#include "accelbench/calib/intervals.hpp"

using namespace accelbench;

namespace {

model::Readings seeded_recording() {
  std::uint64_t s = 0x2545f4914f6cdd1dULL;
  const auto uniform = [&] {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (static_cast<double>(s >> 11) + 0.5) / 9007199254740992.0;
  };
  const auto normal = [&] {
    return std::sqrt(-2.0 * std::log(uniform())) * std::cos(6.283185307179586 * uniform());
  };
  const Vec3 up[6] = {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}, {0, 0, -1}, {-1, 0, 0}, {0.6, 0, 0.8}};
  const std::size_t dwell = 4000, move = 600, n = 8 * (dwell + move);
  model::Readings r;
  r.sample_rate_hz = 200.0;
  std::int64_t t = 1'000'000'000;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t cycle = k / (dwell + move), in = k % (dwell + move);
    const Vec3& u0 = up[cycle % 6];
    const Vec3& u1 = up[(cycle + 1) % 6];
    const double f = in < dwell ? 0.0 : static_cast<double>(in - dwell + 1) / static_cast<double>(move + 1);
    const Vec3 g = 9.80665 * ((1 - f) * u0 + f * u1).normalized();
    const double nx = normal(), ny = normal(), nz = normal();  // in this order
    r.y_mps2.emplace_back(g(0) + 0.02 * nx, g(1) + 0.03 * ny, g(2) + 0.02 * nz);
    t += k == 11000 ? 2'000'000'000 : 5'000'000;  // a 2 s gap inside the third dwell
    r.t_ns.push_back(t);
  }
  return r;
}

// FNV-1a over the bits of the doubles.
struct BitHash {
  std::uint64_t h = 1469598103934665603ULL;
  void add(double d) {
    std::uint64_t b = 0;
    std::memcpy(&b, &d, sizeof b);
    for (int i = 0; i < 8; ++i) {
      h ^= (b >> (8 * i)) & 255u;
      h *= 1099511628211ULL;
    }
  }
};

}  // namespace

// Both ways of the second pass: the variances kept from the first (the default for a record
// this short) and computed again (max_stored_windows below the record's windows).
class DetectStatic : public ::testing::TestWithParam<std::size_t> {};

TEST_P(DetectStatic, StreamedWindowStatisticsFindWhatStoredOnesFound) {
  const model::Readings r = seeded_recording();
  calib::DetectorConfig config;
  config.max_stored_windows = GetParam();
  const calib::DetectionReport rep = calib::detect_static_report(r, config);
  const std::vector<std::pair<std::size_t, std::size_t>> expected = {
      {50, 3951},     {4647, 8554},   {9247, 10950},  {11050, 13150}, {13847, 17754},
      {18448, 22352}, {23046, 26954}, {27645, 31553}, {32248, 36151}};
  ASSERT_EQ(rep.intervals.size(), expected.size());
  BitHash h;
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(rep.intervals[k].begin, expected[k].first) << "interval " << k;
    EXPECT_EQ(rep.intervals[k].end, expected[k].second) << "interval " << k;
    for (int i = 0; i < 3; ++i) {
      h.add(rep.intervals[k].mean_mps2(i));
      h.add(rep.intervals[k].sd_mps2(i));
    }
  }
  for (int i = 0; i < 3; ++i) h.add(rep.noise_sd_mps2(i));
  h.add(rep.static_fraction);
  h.add(rep.threshold);
  EXPECT_EQ(rep.static_fraction, 0.85103948121304596);
  EXPECT_EQ(h.h, 17851108726690291034ULL) << "means, sds, noise floor or threshold changed in some bit";
}

INSTANTIATE_TEST_SUITE_P(KeptOrRecomputed, DetectStatic,
                         ::testing::Values(calib::DetectorConfig{}.max_stored_windows, std::size_t{1000}));
