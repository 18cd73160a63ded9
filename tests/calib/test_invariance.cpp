// Unit and offset invariance: the same recording with every reading y' = 10^k y + c gives the
// same calibration mapped back (M' = 10^k M, b' = 10^k b + c), for every estimator that fits
// means, at 1e-9 of each parameter's scale (1 for gains, M entries and angles, the 1 g radius
// for biases). The input g stays in m/s², so with raw counts M is in counts per m/s².
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/calib/intervals.hpp"
#include "accelbench/calib/parameters.hpp"
#include "synth.hpp"

namespace accelbench::calib {
namespace {

using test::kG;
using ::testing::HasSubstr;

// A parameter of an estimate on readings a y + c, mapped back to the units of y.
double mapped_back(const Estimate& e, std::size_t j, double a, const Vec3& c) {
  const std::string& n = e.names[j];
  const double v = e.values(static_cast<Eigen::Index>(j));
  const std::string unit = parameter_unit(n);
  if (unit == "m/s^2") return (v - c(n.back() - '0')) / a;
  if (unit == "1") return v / a;
  return v;
}

double scale_of(const std::string& name) { return parameter_unit(name) == "m/s^2" ? kG : 1.0; }

void expect_same(const std::string& method, const CalibInput& si, const std::string& label) {
  const Estimate ref = estimate(method, si);
  const Eigen::VectorXd se_ref = ref.std_errors();
  for (int k = -3; k <= 4; ++k) {
    const double a = std::pow(10.0, k);
    const double R = a * kG;  // the 1 g radius in the new unit
    for (const Vec3& c_radii : {Vec3(0, 0, 0), Vec3(100, -100, 50), Vec3(-7, 3, 100)}) {
      const Vec3 c = R * c_radii;
      SCOPED_TRACE(method + " " + label + ": k = " + std::to_string(k) +
                   ", c = " + std::to_string(c_radii(0)) + ", " + std::to_string(c_radii(1)) + ", " +
                   std::to_string(c_radii(2)) + " radii");
      const Estimate e = estimate(method, test::transformed(si, a, c));
      ASSERT_EQ(e.names, ref.names);
      for (std::size_t j = 0; j < e.names.size(); ++j) {
        const double back = mapped_back(e, j, a, c), want = ref.values(static_cast<Eigen::Index>(j));
        EXPECT_LE(std::abs(back - want), 1e-9 * std::max(std::abs(want), scale_of(e.names[j])))
            << e.names[j] << ": " << back << " vs " << want;
        // Standard errors scale like the parameter (no offset); the information is evaluated at
        // the solution, so they agree to the same order.
        const double se =
            e.std_errors()(static_cast<Eigen::Index>(j)) / (parameter_unit(e.names[j]) == "rad" ? 1.0 : a);
        EXPECT_NEAR(se, se_ref(static_cast<Eigen::Index>(j)), 1e-7 * se_ref(static_cast<Eigen::Index>(j)))
            << e.names[j];
      }
      EXPECT_NEAR(e.chi2, ref.chi2, 1e-6 * std::max(1.0, ref.chi2));
      if (ref.model_selection) {
        ASSERT_TRUE(e.model_selection.has_value());
        EXPECT_EQ(e.model_selection->selected, ref.model_selection->selected);
      }
    }
  }
}

std::vector<Vec3> six_faces_twice() {
  auto v = test::six_position();
  const auto w = test::six_position();
  v.insert(v.end(), w.rbegin(), w.rend());
  return v;
}

TEST(Invariance, KnownPose) {
  const auto truth = model::linear_part(test::linear_sensor());
  expect_same("known_pose", test::noisy_table(truth, test::dodecahedron(), 1e-3 * kG, 500, 21, 0, true),
              "dodecahedron");
  expect_same("known_pose", test::noisy_table(truth, six_faces_twice(), 1e-3 * kG, 500, 22, 0, true),
              "six faces x2");
}

TEST(Invariance, OrientationFree) {
  const auto truth = model::linear_part(test::linear_sensor());
  expect_same("orientation_free",
              test::noisy_table(truth, test::dodecahedron(), 1e-3 * kG, 500, 23, 0, false), "dodecahedron");
  expect_same("orientation_free", test::noisy_table(truth, test::fibonacci(12), 1e-3 * kG, 500, 24, 0, false),
              "fibonacci 12");
}

TEST(Invariance, BiasGainRungAndLadder) {
  const auto truth = test::orthogonal_sensor();
  const CalibInput faces = test::noisy_table(truth, six_faces_twice(), 1e-3 * kG, 500, 25, 0, false);
  expect_same("orientation_free_gain", faces, "six faces x2");
  expect_same("orientation_free_ladder", faces, "six faces x2");
  const CalibInput eight = test::noisy_table(truth, test::fibonacci(8), 1e-3 * kG, 500, 26, 0, false);
  expect_same("orientation_free_gain", eight, "fibonacci 8");
  const auto skew = model::linear_part(test::linear_sensor());
  expect_same("orientation_free_ladder",
              test::noisy_table(skew, test::fibonacci(20), 1e-3 * kG, 500, 27, 0, false), "fibonacci 20");
}

TEST(Invariance, RawCountsWithMidScaleOffset) {
  // An unsigned 16-bit sensor: 415 counts per m/s², mid-scale offset ~33,000 counts.
  const auto truth = model::linear_part(test::linear_sensor());
  const CalibInput si = test::noisy_table(truth, test::dodecahedron(), 1e-3 * kG, 500, 28, 0, false);
  const Vec3 offset(33012.0, 32950.0, 33101.0);
  const CalibInput counts = test::transformed(si, 415.0, offset);
  const Estimate ref = orientation_free(si);
  const Estimate e = orientation_free(counts);  // refused before: directions taken about the origin
  for (std::size_t j = 0; j < e.names.size(); ++j)
    EXPECT_LE(std::abs(mapped_back(e, j, 415.0, offset) - ref.values(static_cast<Eigen::Index>(j))),
              1e-9 * std::max(std::abs(ref.values(static_cast<Eigen::Index>(j))), scale_of(e.names[j])))
        << e.names[j];
  EXPECT_NEAR(e.value("gain0"), 415.0 * ref.value("gain0"), 1e-9 * 415.0);
  // Six faces in counts: the count of directions is taken about the data's centre too, so the
  // refusal names the real reason, and the ladder calibrates with the 6-parameter rung.
  const CalibInput faces = test::transformed(
      test::noisy_table(truth, six_faces_twice(), 1e-3 * kG, 500, 29, 0, false), 415.0, offset);
  try {
    orientation_free(faces);
    FAIL() << "six faces cannot determine nine parameters";
  } catch (const Error& err) {
    EXPECT_THAT(err.what(), HasSubstr("6 distinct directions"));
    EXPECT_THAT(err.what(), ::testing::Not(HasSubstr("do not determine the ellipsoid")));
  }
  const Ladder L = orientation_free_ladder(faces);
  EXPECT_EQ(L.selected.model_selection->selected, "bias_gain");
  EXPECT_NEAR(L.selected.value("b2"), offset(2) + 415.0 * truth.b_mps2(2), 5 * L.selected.std_errors()(5));
}

// The static-interval detector on the same recording in other units and with an offset: readings
// 10^k y + c (k = -3..4, |c| up to 100 radii of the data's gravity sphere, signs mixed) give the
// same intervals, sample for sample, and their means and sd mapped back to 1e-9 of g.
TEST(Invariance, StaticIntervalsDoNotDependOnUnitOrOffset) {
  test::SynthSpec spec;
  spec.up_B = test::dodecahedron();
  spec.det = test::linear_sensor();
  spec.sigma_mps2 = Vec3::Constant(2e-3 * kG);
  spec.seed = 7;
  const model::Readings y = test::synthesize(spec).readings;
  const DetectorConfig cfg;
  const std::vector<StaticInterval> ref = detect_static(y, cfg);
  ASSERT_GE(ref.size(), spec.up_B.size());
  for (int k = -3; k <= 4; ++k) {
    const double a = std::pow(10.0, k);
    for (const Vec3& c_g : {Vec3(0, 0, 0), Vec3(100, -100, 57), Vec3(-3, 0.5, 100)}) {
      const Vec3 c = c_g * kG * a;
      SCOPED_TRACE("k = " + std::to_string(k) + ", offset " + std::to_string(c_g(0)) + " g-radii");
      model::Readings z = y;
      for (auto& v : z.y_mps2) v = a * v + c;
      const std::vector<StaticInterval> got = detect_static(z, cfg);
      ASSERT_EQ(got.size(), ref.size());
      for (std::size_t i = 0; i < ref.size(); ++i) {
        EXPECT_EQ(got[i].begin, ref[i].begin) << i;
        EXPECT_EQ(got[i].end, ref[i].end) << i;
        EXPECT_LE(((got[i].mean_mps2 - c) / a - ref[i].mean_mps2).norm(), 1e-9 * kG) << i;
        EXPECT_LE((got[i].sd_mps2 / a - ref[i].sd_mps2).norm(), 1e-9 * kG) << i;
      }
    }
  }
}

}  // namespace
}  // namespace accelbench::calib
