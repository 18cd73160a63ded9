// Accuracy regression: the rules on synthetic figures, and a real run against the committed
// baseline that passes with the real estimators and fails with a degraded one.
#include <gtest/gtest.h>

#include <filesystem>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/study/engine/summary_json.hpp"
#include "accelbench/study/scale/regress.hpp"

using namespace accelbench;
namespace fs = std::filesystem;

namespace {
nlohmann::ordered_json entry(double rmse, double bias, double sd, int failures, int trials = 200) {
  nlohmann::ordered_json p = {{"rmse", rmse}, {"mean_error", bias}, {"sd_error", sd}};
  nlohmann::ordered_json m = {{"trials", trials}, {"failures", failures}, {"parameters", {{"b0", p}}}};
  return {{"seed", 1}, {"trials", trials}, {"methods", {{"known_pose", m}}}};
}
nlohmann::ordered_json baseline_of(const nlohmann::ordered_json& e) { return {{"scenarios", {{"s", e}}}}; }
nlohmann::ordered_json current_of(const nlohmann::ordered_json& e) { return {{"s", e}}; }
}  // namespace

TEST(Regress, RulesFollowTheSamplingError) {
  // N = 200: RMSE may grow by 3/√400 = 15 %; |bias| by 3·sd/√200 = 0.212 sd; failures from 0 by
  // 3·√(200·0.005·0.995) ≈ 2.99.
  const auto base = baseline_of(entry(1.0, 0.0, 1.0, 0));
  EXPECT_TRUE(study::compare_with_baseline(base, current_of(entry(1.14, 0.0, 1.0, 0)), 3).ok);
  auto r = study::compare_with_baseline(base, current_of(entry(1.16, 0.0, 1.0, 0)), 3);
  ASSERT_FALSE(r.ok);
  EXPECT_EQ(r.worse[0].metric, "rmse");
  EXPECT_NE(r.table.find("b0"), std::string::npos);
  EXPECT_TRUE(study::compare_with_baseline(base, current_of(entry(1.0, -0.2, 1.0, 0)), 3).ok);
  r = study::compare_with_baseline(base, current_of(entry(1.0, -0.22, 1.0, 0)), 3);
  ASSERT_FALSE(r.ok);
  EXPECT_EQ(r.worse[0].metric, "|bias|");
  EXPECT_TRUE(study::compare_with_baseline(base, current_of(entry(1.0, 0.0, 1.0, 2)), 3).ok);
  r = study::compare_with_baseline(base, current_of(entry(1.0, 0.0, 1.0, 3)), 3);
  ASSERT_FALSE(r.ok);
  EXPECT_EQ(r.worse[0].metric, "failures");
  // Better is never worse; a looser sigma passes what a tight one flags.
  EXPECT_TRUE(study::compare_with_baseline(base, current_of(entry(0.5, 0.0, 0.5, 0)), 3).ok);
  EXPECT_TRUE(study::compare_with_baseline(base, current_of(entry(1.16, 0.0, 1.0, 0)), 4).ok);
  // A method that disappeared is worse; a different trial count cannot be compared.
  auto gone = entry(1.0, 0.0, 1.0, 0);
  gone["methods"] = nlohmann::ordered_json::object();
  EXPECT_FALSE(study::compare_with_baseline(base, current_of(gone), 3).ok);
  EXPECT_THROW(study::compare_with_baseline(base, current_of(entry(1.0, 0.0, 1.0, 0, 100)), 3), Error);
}

namespace {
/// known_pose whose b0 is off by 0.003 m/s² (about 3 CRLB sd at this noise): a small bug.
class DegradedKnownPose final : public study::Estimator {
 public:
  std::string name() const override { return "known_pose"; }
  calib::Estimate estimate(const calib::CalibInput& in) const override {
    calib::Estimate e = calib::estimate("known_pose", in);
    e.values[e.index("b0")] += 0.003;
    return e;
  }
};

/// A committed baseline's studies, written to a clean directory of the test's own.
study::RegressOptions committed_baseline(const std::vector<std::string>& scenarios,
                                         const std::string& baseline, int threads) {
  study::RegressOptions o;
  for (const auto& s : scenarios)
    o.scenarios.push_back(std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/" + s + ".yaml");
  o.baseline_path = std::string(ACCELBENCH_SOURCE_DIR) + "/tests/baselines/" + baseline;
  o.threads = threads;
  // Per test: ctest runs these tests in parallel processes.
  o.out_dir = (fs::path(ACCELBENCH_BINARY_DIR) / "test_scratch" / "regress" /
               ::testing::UnitTest::GetInstance()->current_test_info()->name())
                  .string();
  // A clean directory: one left by another build's run is another version's outputs, which
  // regress refuses to replace without --force (as it should).
  fs::remove_all(o.out_dir);
  return o;
}

study::RegressOptions committed() {
  return committed_baseline({"seed_3d_dodecahedron"}, "regress_dodecahedron.json", 2);
}
}  // namespace

TEST(ParallelRegress, CommittedBaselinePassesWithTheRealEstimators) {
  const auto r = study::run_regress(committed());
  EXPECT_TRUE(r.ok) << r.table;
}

TEST(ParallelRegress, DegradedEstimatorFails) {
  study::Registry reg;
  reg.add(std::make_shared<DegradedKnownPose>());
  auto o = committed();
  o.registry = &reg;
  const auto r = study::run_regress(o);
  ASSERT_FALSE(r.ok);
  bool b0 = false;
  for (const auto& w : r.worse) b0 = b0 || (w.method == "known_pose" && w.parameter == "b0");
  EXPECT_TRUE(b0) << r.table;
}

namespace {
study::RegressOptions estimators_baseline(const std::vector<std::string>& sets) {
  auto o = committed_baseline({"seed_1d_flip", "seed_2d_planar", "ieee_tumble_12", "temperature_ramp",
                               "thermal_chamber", "spin_size_effect"},
                              "regress_estimators.json", 1);
  o.sets = sets;
  return o;
}
}  // namespace

// The baseline of the estimators beyond the dodecahedron (two_point, planar_four, the tumble,
// known_pose_thermal, spin_size_effect and the linear methods of those scenarios): the build
// that wrote it passes, and a 0.4 s longer trim of every static interval (~16 % fewer samples)
// is caught. Broken variants this catches: a baseline without per-trial errors (no paired
// verdict), an estimator whose accuracy fell by several per cent.
TEST(RegressBaselines, EstimatorsBaselinePassesUnchangedAndCatchesALongerTrim) {
  const auto same = study::run_regress(estimators_baseline({}));
  EXPECT_TRUE(same.ok) << same.table;
  EXPECT_TRUE(same.worse.empty()) << same.table;
  const auto trimmed = study::run_regress(estimators_baseline({"calibration.detector.trim_s=0.6"}));
  EXPECT_FALSE(trimmed.ok) << trimmed.table;
  EXPECT_FALSE(trimmed.worse.empty()) << trimmed.table;
}
