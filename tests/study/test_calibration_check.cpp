// The check of a calibration as calibrate reports it (study/io/calibration_check.hpp): the
// primary choice, the residual table against its equations, the compact text, the JSON keys,
// the fit-quality text and the faces' part of calibration.json, from known inputs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "accelbench/calib/faces.hpp"
#include "accelbench/study/io/calibration_check.hpp"
#include "accelbench/study/io/calibration_report.hpp"
#include "accelbench/study/plot/study_plots.hpp"
#include "accelbench/study/sys/quote.hpp"
#include "calib/synth.hpp"

using namespace accelbench;
using namespace accelbench::study;
using ::testing::HasSubstr;
using ::testing::Not;
namespace synth = accelbench::calib::test;

namespace {

calib::Estimate fake(const std::string& method, int parameters, bool misfit, bool ill,
                     bool undetermined = false) {
  calib::Estimate e;
  e.method = method;
  e.values = Eigen::VectorXd::Zero(parameters);
  e.misfit = misfit;
  e.diagnostics.ill_conditioned = ill;
  if (undetermined) e.observability.undetermined = {"K0_x"};
  e.chi2_per_dof = misfit ? 40.0 : 1.0;
  e.chi2_p_value = misfit ? 1e-30 : 0.5;
  e.dof = 10;
  return e;
}

std::size_t count_lines(const std::string& s) {
  std::size_t n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

calib::CalibInput dodecahedron_table(std::uint64_t seed) {
  return synth::noisy_table(synth::orthogonal_sensor(), synth::dodecahedron(), 0.02, 400, seed, 0, true);
}

}  // namespace

TEST(CalibrationCheck, PrimaryIsTheRichestConsistentWellConditionedThenFallsBack) {
  const calib::Estimate a = fake("two_point", 2, false, false), b = fake("known_pose", 12, false, false),
                        c = fake("orientation_free_ladder", 9, false, false),
                        t = fake("ieee1293_tumble", 20, false, false, true);
  // a partial (undetermined) set never wins, a failed method (nullptr) is skipped
  PrimaryChoice p = choose_primary({&a, nullptr, &t, &b, &c});
  EXPECT_EQ(p.index, 3);
  EXPECT_THAT(p.reason, HasSubstr("known_pose: the richest determined, well-conditioned fit consistent"));
  // known_pose misfit: the consistent ladder is primary
  const calib::Estimate bm = fake("known_pose", 12, true, false);
  p = choose_primary({&bm, &c});
  EXPECT_EQ(p.index, 1);
  // every fit misfit: the richest well-conditioned, saying so
  const calib::Estimate cm = fake("orientation_free_ladder", 9, true, false);
  p = choose_primary({&bm, &cm});
  EXPECT_EQ(p.index, 0);
  EXPECT_THAT(p.reason, HasSubstr("no fit is consistent with the noise floor"));
  // ill-conditioned loses to a well-conditioned misfit
  const calib::Estimate bi = fake("known_pose", 12, false, true);
  EXPECT_EQ(choose_primary({&bi, &cm}).index, 1);
  // ties go to the earlier
  const calib::Estimate c2 = fake("orientation_free", 9, false, false);
  EXPECT_EQ(choose_primary({&c2, &c}).index, 0);
  EXPECT_EQ(choose_primary({nullptr}).index, -1);
}

TEST(CalibrationCheck, ResidualRowsFollowTheirEquations) {
  const calib::CalibInput in = dodecahedron_table(4);
  const calib::Estimate e = calib::estimate("known_pose", in);
  std::vector<std::size_t> iv;
  for (std::size_t k = 0; k < in.poses.size(); ++k) iv.push_back(100 + k);  // intervals elsewhere
  const CheckReport r = check_report(e, in, iv, ReadingsUnit::mps2);
  ASSERT_EQ(r.rows.size(), in.poses.size());
  for (std::size_t k : {0u, 7u, 19u}) {
    const auto& p = in.poses[k];
    const Vec3 var = p.sd_mps2.cwiseAbs2() / p.samples;
    const Vec3 u = p.mean_mps2.normalized();
    EXPECT_NEAR(*r.rows[k].before_sigma,
                (p.mean_mps2.norm() - in.gravity_mps2) / std::sqrt(u.cwiseAbs2().dot(var)), 1e-9);
    const Mat3 Mi = e.linear->M.inverse();
    const Vec3 f = Mi * (p.mean_mps2 - e.linear->b_mps2);
    const Vec3 d = (Mi.transpose() * f.normalized());
    EXPECT_NEAR(r.rows[k].after_sigma, (f.norm() - in.gravity_mps2) / std::sqrt(d.cwiseAbs2().dot(var)),
                1e-9);
    EXPECT_EQ(*r.rows[k].interval, 100 + k);
    ASSERT_TRUE(r.rows[k].loo_sigma);
  }
  EXPECT_EQ(r.rows[0].direction, "+z");  // the dodecahedron's first direction
  // the fit is at its noise floor: rms after ≈ 1 σ; before, the biases are ~50 σ
  double ss = 0, ss0 = 0;
  for (const auto& x : r.rows) ss += x.after_sigma * x.after_sigma, ss0 += *x.before_sigma * *x.before_sigma;
  EXPECT_LT(std::sqrt(ss / 20), 2.0);
  EXPECT_GT(std::sqrt(ss0 / 20), 10.0);
  // counts: no raw norm error (a norm in counts is not comparable with g)
  EXPECT_FALSE(check_report(e, in, iv, ReadingsUnit::counts).rows[0].before_sigma);
  const nlohmann::json j = check_json(r);
  EXPECT_EQ(j["residuals"]["rows"].size(), 20u);
  EXPECT_EQ(j["residuals"]["rows"][7]["interval"], 107);
  EXPECT_DOUBLE_EQ(j["residuals"]["rows"][7]["norm_error_after_sigma"].get<double>(), r.rows[7].after_sigma);
  EXPECT_EQ(j["leave_one_out"]["poses"].size(), 20u);
  EXPECT_EQ(j["verdict"]["text"], r.verdict.text);
  EXPECT_EQ(j["verdict"]["limited_by"], r.verdict.limited_by);
}

TEST(CalibrationCheck, TableTextIsCompactAndShowsTheFlagged) {
  calib::CalibInput in = dodecahedron_table(8);
  in.poses[5].mean_mps2 += 0.05 * in.poses[5].up_B.value();  // ~30 σ along its direction
  const calib::Estimate e = calib::estimate("known_pose", in);
  ASSERT_EQ(e.diagnostics.flagged, std::vector<std::size_t>{5});
  const CheckReport r = check_report(e, in, {}, ReadingsUnit::mps2);
  EXPECT_TRUE(r.rows[5].flagged);
  const std::string all = residual_table_text(r, 20);
  EXPECT_EQ(count_lines(all), 1 + 20 + 1);  // header, rows, leave-one-out
  EXPECT_THAT(all, HasSubstr("FLAGGED"));
  const std::string few = residual_table_text(r, 4);
  EXPECT_EQ(count_lines(few), 1 + 4 + 2);
  EXPECT_THAT(few, HasSubstr("FLAGGED"));
  EXPECT_THAT(few, HasSubstr("(4 of 20 poses shown"));
}

TEST(CalibrationCheck, FitQualityTextAndJsonSayWhenTheErrorsAreScaled) {
  calib::CalibInput in = dodecahedron_table(12);
  const calib::Estimate ok = calib::estimate("known_pose", in);
  EXPECT_EQ(std_error_header(ok), "std error");
  EXPECT_THAT(fit_quality_text(ok), Not(HasSubstr("MISFIT")));
  for (auto& p : in.poses) p.mean_mps2(2) += 0.03 * p.up_B->x() * p.up_B->y();  // cross-coupling
  const calib::Estimate bad = calib::estimate("known_pose", in);
  ASSERT_TRUE(bad.misfit);
  EXPECT_EQ(std_error_header(bad), "scaled SE");
  EXPECT_THAT(fit_quality_text(bad), HasSubstr("MISFIT"));
  const nlohmann::json j = fit_quality_json(bad);
  EXPECT_EQ(j["primary_covariance"], "scaled");
  EXPECT_TRUE(j["misfit"].get<bool>());
  EXPECT_DOUBLE_EQ(j["chi2_per_dof"].get<double>(), bad.chi2_per_dof);
  // the parameter rows quote the primary (scaled) error
  const auto rows = parameter_rows(bad);
  EXPECT_NEAR(rows[0].std_error, std::sqrt(bad.covariance_scaled(0, 0)), 1e-15);
  // the ladder: its rungs with the test
  const calib::Estimate lad = calib::estimate("orientation_free_ladder", [&] {
    calib::CalibInput x = dodecahedron_table(12);
    for (auto& p : x.poses) p.up_B.reset();
    return x;
  }());
  EXPECT_THAT(fit_quality_text(lad), HasSubstr("rung bias_gain (6 parameters, 20 directions) SELECTED"));
  EXPECT_EQ(fit_quality_json(lad)["model_selection"]["rungs"].size(), 2u);
}

TEST(CalibrationCheck, ResidualsFigureShowsTheMethodLiterallyAndTheBandsInsideTheFrame) {
  CheckReport r;
  r.method = "known_pose";
  for (std::size_t k = 0; k < 5; ++k) {
    ResidualRow row;
    row.pose = k;
    row.after_sigma = k == 2 ? 6.0 : 0.5;
    row.flagged = k == 2;
    row.before_sigma = 100.0 * static_cast<double>(k);
    r.rows.push_back(row);
  }
  const plot::Figure f = residuals_figure(r, "t");
  ASSERT_EQ(f.panels.size(), 2u);
  const plot::Panel& after = f.panels[0];
  // '_' is a subscript in gnuplot's enhanced text: the name goes through the escape
  EXPECT_NE(after.title.find(gnuplot_enhanced_escape("known_pose")), std::string::npos) << after.title;
  EXPECT_NE(gnuplot_enhanced_escape("known_pose"), "known_pose");
  ASSERT_TRUE(after.xrange && after.yrange);
  EXPECT_LT(after.xrange->first, 0.0);
  EXPECT_GT(after.xrange->second, 4.0);
  EXPECT_LT(after.yrange->first, -3.0);  // the -3 sd line is inside the frame
  EXPECT_GT(after.yrange->second, 6.0);  // and so is the flagged point
  EXPECT_EQ(f.panels[1].xrange, after.xrange);
}

TEST(CalibrationCheck, LeaveOneOutIsSkippedAndSaysSoBeyondItsPoseLimit) {
  // A table of more poses than kMaxLeaveOneOutPoses: the check names why it has no re-fits, the
  // rows stay; at the limit the re-fits are there.
  const auto lin = model::linear_part(calib::test::linear_sensor());
  const std::size_t n = kMaxLeaveOneOutPoses + 1;
  calib::CalibInput in = calib::test::noisy_table(lin, calib::test::fibonacci(static_cast<int>(n)),
                                                  1e-3 * calib::test::kG, 200, 5, 0, true);
  const calib::Estimate e = calib::estimate("known_pose", in);
  const CheckReport big = check_report(e, in, {}, ReadingsUnit::mps2);
  EXPECT_EQ(big.rows.size(), n);
  EXPECT_TRUE(big.loo.poses.empty());
  EXPECT_NE(big.loo_skipped.find("not computed for 101 poses"), std::string::npos) << big.loo_skipped;
  EXPECT_TRUE(check_json(big)["leave_one_out"].contains("skipped"));
  in.poses.pop_back();
  const calib::Estimate e2 = calib::estimate("known_pose", in);
  const CheckReport at = check_report(e2, in, {}, ReadingsUnit::mps2);
  EXPECT_EQ(at.loo.poses.size(), kMaxLeaveOneOutPoses);
  EXPECT_TRUE(at.loo_skipped.empty());
}

TEST(CalibrationCheck, FacesAndPrimaryInCalibrationJson) {
  calib::FaceAssignment a;
  a.count = {2, 1, 0, 0, 1, 1};
  a.missing = {"+y", "-y"};
  a.unassigned = {3};
  a.angle_rad = {0, 0, 0, 40 * units::kDegToRad, 0, 0};
  a.summary = "5 intervals on 4 faces";
  const nlohmann::json f = faces_json(a);
  EXPECT_EQ(f["counts"]["+x"], 2);
  EXPECT_EQ(f["missing"], nlohmann::json({"+y", "-y"}));
  EXPECT_EQ(f["unassigned"][0]["interval"], 3);
  EXPECT_NEAR(f["unassigned"][0]["angle_deg"].get<double>(), 40.0, 1e-9);
  const std::string t = faces_text(a);
  EXPECT_THAT(t, HasSubstr("interval 3 is 40.0 deg from the nearest face"));
  EXPECT_THAT(t, HasSubstr("faces: missing +y -y"));

  const calib::Estimate e = calib::estimate("known_pose", dodecahedron_table(2));
  const CheckReport r = check_report(e, dodecahedron_table(2), {}, ReadingsUnit::mps2);
  CalibrationRun run{"d.csv",
                     "euroc",
                     20,
                     "",
                     {{"known_pose", &e, ""}, {"orientation_free", nullptr, "x"}},
                     ReadingsUnit::mps2,
                     true,
                     {},
                     PrimaryChoice{0, "because"},
                     &a,
                     &r};
  const nlohmann::json j = calibration_json(run);
  EXPECT_EQ(j["primary"]["method"], "known_pose");
  EXPECT_EQ(j["primary"]["reason"], "because");
  EXPECT_TRUE(j["methods"][0]["primary"].get<bool>());
  EXPECT_FALSE(j["methods"][1].contains("primary"));  // failed
  EXPECT_EQ(j["methods"][0]["fit_quality"]["parameters"], 12);
  EXPECT_EQ(j["faces"]["summary"], "5 intervals on 4 faces");
  EXPECT_EQ(j["check"]["residuals"]["rows"].size(), 20u);
}
