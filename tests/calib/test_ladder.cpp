// The orientation-free model ladder: which rung the data determine, and which they need.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/calib/diagnostics.hpp"
#include "synth.hpp"

namespace accelbench::calib {
namespace {

using test::kG;
using ::testing::AllOf;
using ::testing::HasSubstr;

const RungReport& rung(const Ladder& L, const std::string& name) {
  for (const auto& r : L.rungs)
    if (r.rung == name) return r;
  throw Error("no rung " + name);
}

// Truth of the bias_gain parameters for a sensor with orthogonal rows: gains = row norms.
Eigen::VectorXd gain_truth(const model::LinearCalibration& c) {
  Eigen::VectorXd t(6);
  t << c.M.row(0).norm(), c.M.row(1).norm(), c.M.row(2).norm(), c.b_mps2;
  return t;
}

std::vector<Vec3> shuffled_faces_with_repeats() {
  // ±x, ±y, ±z twice (the second time slightly off the face, as by hand), in shuffled order.
  std::vector<Vec3> v = test::six_position();
  for (const Vec3& f : test::six_position())
    v.push_back((f + Vec3(0.01, -0.015, 0.012).cwiseProduct(Vec3::Ones() - f.cwiseAbs())).normalized());
  const int order[12] = {4, 9, 1, 11, 6, 2, 8, 0, 10, 3, 7, 5};
  std::vector<Vec3> out;
  for (int i : order) out.push_back(v[static_cast<std::size_t>(i)]);
  return out;
}

TEST(Ladder, SixFacesWithRepeatsCalibrateWithTheGainRung) {
  const auto truth = test::orthogonal_sensor();
  const CalibInput in = test::noisy_table(truth, shuffled_faces_with_repeats(), 1e-3 * kG, 500, 41, 0, false);
  const Ladder L = orientation_free_ladder(in);
  ASSERT_TRUE(L.selected.model_selection);
  EXPECT_EQ(L.selected.model_selection->selected, "bias_gain");
  EXPECT_EQ(L.selected.model_selection->selected_method, "orientation_free_gain");
  EXPECT_EQ(L.selected.names, (std::vector<std::string>{"gain0", "gain1", "gain2", "b0", "b1", "b2"}));
  // The nine-parameter rung is refused by its direction count (twelve poses, six directions
  // apart from the 1-degree repeats... which are distinct): either way it is reported with why.
  const RungReport& r9 = rung(L, "bias_gain_orthogonality");
  EXPECT_FALSE(r9.selected);
  EXPECT_FALSE(r9.reason.empty());
  // Within 4 SE of the truth (each of 6 parameters: a false alarm below 4e-4).
  const Eigen::VectorXd t = gain_truth(truth), se = L.selected.std_errors();
  for (int j = 0; j < 6; ++j)
    EXPECT_LE(std::abs(L.selected.values(j) - t(j)), 4 * se(j)) << L.selected.names[j];
  EXPECT_TRUE(L.selected.linear.has_value());
  EXPECT_FALSE(L.selected.misfit);
}

TEST(Ladder, EightDirectionsSelectTheGainRungAndRefuseNine) {
  const auto truth = test::orthogonal_sensor();
  const CalibInput in = test::noisy_table(truth, test::fibonacci(8), 1e-3 * kG, 500, 42, 0, false);
  const Ladder L = orientation_free_ladder(in);
  EXPECT_EQ(L.selected.model_selection->selected, "bias_gain");
  const RungReport& r9 = rung(L, "bias_gain_orthogonality");
  EXPECT_FALSE(r9.fitted);
  EXPECT_THAT(r9.reason,
              AllOf(HasSubstr("refused"), HasSubstr("8 distinct directions"), HasSubstr("9 needed")));
  EXPECT_EQ(rung(L, "bias_gain").dof, 2);
  // The same through the uniform entry point.
  EXPECT_TRUE(supports("orientation_free_ladder", in));
  EXPECT_EQ(estimate("orientation_free_ladder", in).model_selection->selected, "bias_gain");
  EXPECT_THAT(estimate("orientation_free_ladder", in).notes,
              ::testing::Contains(HasSubstr("rung bias_gain_orthogonality: refused")));
}

TEST(Ladder, CubeCornersDetermineNoRung) {
  // Eight corners with the axes along the cube's: each axis reads only ±h, so only
  // Σ h_i²/gain_i² = g² is seen, not the gains. The noise breaks that degeneracy at the measured
  // directions only at the level of its own variance, which the check allows for.
  std::vector<Vec3> corners;
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      for (int sz : {-1, 1}) corners.emplace_back(sx, sy, sz);
  model::LinearCalibration aligned = test::orthogonal_sensor();
  aligned.M = Vec3(1.004, 0.994, 1.0075).asDiagonal();
  const CalibInput in = test::noisy_table(aligned, corners, 1e-3 * kG, 500, 43, 0, false);
  try {
    orientation_free_ladder(in);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("no rung is determined"), HasSubstr("bias_gain: refused"),
                                HasSubstr("gain0"), HasSubstr("8 distinct directions")));
  }
  // Turned by 1-2° against the axes (the shared sensor's mounting), the corners determine the
  // gains, badly: the fit is flagged as ill-conditioned with the gains named.
  const Ladder L = orientation_free_ladder(
      test::noisy_table(test::orthogonal_sensor(), corners, 1e-3 * kG, 500, 43, 0, false));
  EXPECT_TRUE(L.selected.diagnostics.ill_conditioned);
  EXPECT_THAT(L.selected.diagnostics.notes,
              ::testing::Contains(AllOf(HasSubstr("ill-conditioned"), HasSubstr("gain0"))));
}

TEST(Ladder, NonOrthogonalityIsSelectedWhenPresent) {
  // The shared test sensor has axis angles off 90° by 2-4 mrad: 20 well-spread directions at
  // 1 mg, n = 500 see that at many standard errors.
  const auto truth = model::linear_part(test::linear_sensor());
  const CalibInput in = test::noisy_table(truth, test::fibonacci(20), 1e-3 * kG, 500, 44, 0, false);
  const Ladder L = orientation_free_ladder(in);
  EXPECT_EQ(L.selected.model_selection->selected, "bias_gain_orthogonality");
  EXPECT_EQ(L.selected.method, "orientation_free_ladder");
  const RungReport& r9 = rung(L, "bias_gain_orthogonality");
  EXPECT_EQ(r9.test, "LR");
  EXPECT_LT(r9.test_p_value, kLadderLevel);
  EXPECT_THAT(r9.reason, HasSubstr("selected over bias_gain"));
  // The poorer rung does not fit such a sensor: its misfit is significant.
  ASSERT_TRUE(L.fits[0].has_value());
  EXPECT_TRUE(L.fits[0]->misfit);
  // Selected values are orientation_free's.
  const Estimate of = orientation_free(in);
  for (int j = 0; j < 9; ++j) EXPECT_EQ(L.selected.values(j), of.values(j));
}

TEST(Ladder, OrthogonalSensorKeepsTheGainRungAtTheTestLevel) {
  // With orthogonal axes the LR statistic is χ²(3): over 200 seeded tables its mean is 3 (SE
  // √(6/200) = 0.17, allowed at 4 SE) and rung 9 is chosen in about 1 % of them (at most 8 of
  // 200: P(Bin(200, 0.01) ≥ 9) ≈ 1e-4).
  const auto truth = test::orthogonal_sensor();
  const int T = 200;
  int rich = 0;
  double mean_lr = 0.0;
  for (int t = 0; t < T; ++t) {
    const CalibInput in = test::noisy_table(truth, test::fibonacci(20), 1e-3 * kG, 500, 45,
                                            static_cast<std::uint64_t>(t), false);
    const Ladder L = orientation_free_ladder(in);
    const RungReport& r9 = rung(L, "bias_gain_orthogonality");
    ASSERT_TRUE(r9.fitted);
    ASSERT_EQ(r9.test, "LR");
    mean_lr += r9.test_statistic / T;
    rich += L.selected.model_selection->selected == "bias_gain_orthogonality";
  }
  EXPECT_NEAR(mean_lr, 3.0, 4 * std::sqrt(6.0 / T));
  EXPECT_LE(rich, 8);
}

TEST(Ladder, MisfitMakesTheTestAnFTest) {
  // A sensor with a second-order term: the 9-parameter fit has a significant misfit, so the
  // ladder scales Δχ² by χ²/dof instead of trusting the white-noise χ².
  const auto lin = test::orthogonal_sensor();
  const auto model = [&](const Vec3& f) {
    Vec3 y = lin.forward(f);
    y(0) += 3e-4 * f(0) * f(0);
    return y;
  };
  const CalibInput in =
      test::noisy_table(model, test::fibonacci(20), Vec3::Constant(1e-3 * kG), 500, 46, 0, false);
  const Ladder L = orientation_free_ladder(in);
  ASSERT_TRUE(L.fits[1].has_value());
  ASSERT_TRUE(L.fits[1]->misfit);
  EXPECT_EQ(rung(L, "bias_gain_orthogonality").test, "F");
}

TEST(Ladder, ExclusionIsDecidedOnceAndTheRungsCompareOnTheSamePoses) {
  // Six faces three times, one +y repeat knocked 20 σ along its face normal (the radius). With
  // two repeats nothing could tell which of them is off; with three the odd one is found,
  // excluded, and the ladder's rungs are then fitted to the same seventeen poses.
  const auto truth = test::orthogonal_sensor();
  std::vector<Vec3> dirs;
  for (int r = 0; r < 3; ++r)
    for (const Vec3& f : test::six_position()) dirs.push_back(f);
  CalibInput in = test::noisy_table(truth, dirs, 1e-3 * kG, 500, 49, 0, false);
  in.poses[8].mean_mps2 +=
      20 * 1e-3 * kG / std::sqrt(500.0) * (in.poses[8].mean_mps2 - truth.b_mps2).normalized();
  const Ladder plain = orientation_free_ladder(in);
  EXPECT_TRUE(plain.selected.misfit);
  EXPECT_EQ(plain.selected.diagnostics.flagged, std::vector<std::size_t>{8});
  EXPECT_TRUE(plain.selected.diagnostics.tied_with_flagged.empty());
  {
    // With the third +y repeat gone, the two left are equally far off: said, not guessed at.
    CalibInput two = in;
    two.poses.erase(two.poses.begin() + 14);
    const Ladder t = orientation_free_ladder(two);
    ASSERT_EQ(t.selected.diagnostics.flagged.size(), 1u);
    std::vector<std::size_t> pair = {t.selected.diagnostics.flagged[0]};
    pair.insert(pair.end(), t.selected.diagnostics.tied_with_flagged.begin(),
                t.selected.diagnostics.tied_with_flagged.end());
    std::sort(pair.begin(), pair.end());
    EXPECT_EQ(pair, (std::vector<std::size_t>{2, 8}));
    EXPECT_THAT(t.selected.diagnostics.notes, ::testing::Contains(HasSubstr("cannot be told")));
  }
  in.exclude_flagged = true;
  const Ladder L = orientation_free_ladder(in);
  EXPECT_EQ(L.selected.model_selection->selected, "bias_gain");
  EXPECT_EQ(L.selected.diagnostics.excluded_poses, std::vector<std::size_t>{8});
  EXPECT_EQ(L.selected.dof, 17 - 6);
  EXPECT_FALSE(L.selected.misfit);
  EXPECT_THAT(L.selected.diagnostics.notes, ::testing::Contains(HasSubstr("excluded pose(s) 8")));
  // Pose indices in the diagnostics are the input's: the last one is pose 17.
  EXPECT_EQ(L.selected.diagnostics.intervals.back().pose, 17u);
  ASSERT_TRUE(L.fits[0].has_value());
  EXPECT_EQ(L.fits[0]->diagnostics.excluded_poses, std::vector<std::size_t>{8});
}

TEST(GainRung, StandardErrorsMatchScatter) {
  // Seeded Monte Carlo as for the other estimators: T = 200 tables, sd of the errors against the
  // rms reported SE (ratio SE 1/√(2T), allowed at 4 SE), mean error at 4 SE, mean NEES of χ²(6).
  const auto truth = test::orthogonal_sensor();
  const Eigen::VectorXd t = gain_truth(truth);
  const int T = 200;
  Eigen::MatrixXd err(T, 6);
  Eigen::VectorXd se2 = Eigen::VectorXd::Zero(6);
  double nees = 0.0;
  for (int k = 0; k < T; ++k) {
    const Estimate e = orientation_free_gain(test::noisy_table(truth, test::fibonacci(10), 2e-3 * kG, 200, 47,
                                                               static_cast<std::uint64_t>(k), false));
    const Eigen::VectorXd d = e.values - t;
    err.row(k) = d.transpose();
    se2 += e.covariance.diagonal();
    nees += d.dot(e.covariance.ldlt().solve(d)) / T;
  }
  EXPECT_NEAR(nees, 6.0, 4.0 * std::sqrt(12.0 / T));
  for (int j = 0; j < 6; ++j) {
    const double mean = err.col(j).mean();
    const double sd = std::sqrt((err.col(j).array() - mean).square().sum() / (T - 1));
    EXPECT_NEAR(sd / std::sqrt(se2(j) / T), 1.0, 4.0 / std::sqrt(2.0 * T)) << j;
    EXPECT_NEAR(mean, 0.0, 4.0 * sd / std::sqrt(T)) << j;
  }
}

TEST(GainRung, SixSingleFacesRestOnEachPose) {
  // Six faces once: six equations for six parameters, nothing left to check, and each axis's
  // gain and bias rest on its two faces.
  const CalibInput in =
      test::noisy_table(test::orthogonal_sensor(), test::six_position(), 1e-3 * kG, 500, 48, 0, false);
  const Estimate e = orientation_free_gain(in);
  EXPECT_EQ(e.dof, 0);
  EXPECT_TRUE(std::isnan(e.chi2_per_dof));
  ASSERT_TRUE(e.diagnostics.available);
  std::vector<std::string> on_pose0;
  for (const auto& inf : e.diagnostics.influential)
    if (inf.pose == 0 && inf.undetermined_without) on_pose0.push_back(inf.parameter);
  // Pose 0 is +x: gain0 and b0 are undetermined without it.
  EXPECT_THAT(on_pose0, ::testing::IsSupersetOf({"gain0", "b0"}));
  EXPECT_THAT(e.diagnostics.notes,
              ::testing::Contains(AllOf(HasSubstr("rest on pose 0"), HasSubstr("gain0"))));
}

TEST(GainRung, MethodNamesAndSupport) {
  EXPECT_EQ(method_names().size(), 6u);  // `all` runs the same set as before
  const auto& ext = extended_method_names();
  EXPECT_NE(std::find(ext.begin(), ext.end(), "orientation_free_gain"), ext.end());
  EXPECT_NE(std::find(ext.begin(), ext.end(), "orientation_free_ladder"), ext.end());
  EXPECT_FALSE(needs_known_poses("orientation_free_gain"));
  EXPECT_TRUE(needs_known_poses("known_pose"));
  CalibInput five;
  five.poses.resize(5);
  EXPECT_FALSE(supports("orientation_free_gain", five));
}

}  // namespace
}  // namespace accelbench::calib
