// Paired accuracy regression: the statistics on exact cases, the false-alarm rate and the power
// of the gate on seeded comparisons drawn from the committed baseline's per-trial errors, broken
// pairing, hostile baselines, and real studies against the committed baseline (a detector trim
// of 0.1 s more is caught; a schedule change breaks pairing).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "accelbench/calib/stats.hpp"
#include "accelbench/study/engine/summary_json.hpp"
#include "accelbench/study/scale/paired.hpp"
#include "accelbench/study/scale/regress.hpp"

using namespace accelbench;
using json = nlohmann::ordered_json;
namespace fs = std::filesystem;

namespace {

const std::string kBaseline =
    std::string(ACCELBENCH_SOURCE_DIR) + "/tests/baselines/regress_dodecahedron.json";

/// rows[p][t] of one method → its baseline entry (summary figures from the rows).
json method_entry(const std::vector<std::string>& names, const std::vector<std::vector<double>>& rows,
                  const std::vector<double>& truth_sum) {
  const std::size_t N = truth_sum.size();
  json ps = json::object(), te = json::object();
  for (std::size_t p = 0; p < names.size(); ++p) {
    double s = 0, s2 = 0;
    json row = json::array();
    for (double e : rows[p]) {
      s += e;
      s2 += e * e;
      row.push_back(e);
    }
    const double n = static_cast<double>(N), mean = s / n;
    ps[names[p]] = {{"rmse", std::sqrt(s2 / n)},
                    {"mean_error", mean},
                    {"sd_error", std::sqrt(std::max(0.0, (s2 - n * mean * mean) / (n - 1)))}};
    te[names[p]] = row;
  }
  json ts = json::array();
  for (double v : truth_sum) ts.push_back(v);
  return {{"trials", N}, {"failures", 0}, {"parameters", ps}, {"trial_errors", te}, {"truth_sum", ts}};
}

struct Method {
  std::string name;
  std::vector<std::string> params;
  std::vector<std::vector<double>> rows;  // [p][t]
  std::vector<double> mean;               // [p]
};

/// The committed baseline's per-trial errors, per method.
std::vector<Method> committed_errors() {
  const json b = study::read_summary(kBaseline);
  std::vector<Method> out;
  for (const auto& [m, mj] : b["scenarios"]["seed_3d_dodecahedron"]["methods"].items()) {
    Method me{m, {}, {}, {}};
    for (const auto& [p, row] : mj.at("trial_errors").items()) {
      me.params.push_back(p);
      me.rows.push_back(row.get<std::vector<double>>());
      double sum = 0;
      for (double e : me.rows.back()) sum += e;
      me.mean.push_back(sum / static_cast<double>(me.rows.back().size()));
    }
    out.push_back(me);
  }
  return out;
}

json wrap_baseline(const json& methods, std::size_t N) {
  return {{"scenarios", {{"s", {{"seed", 1}, {"trials", N}, {"methods", methods}}}}}};
}
json wrap_current(const json& methods, std::size_t N) {
  return {{"s", {{"seed", 1}, {"trials", N}, {"methods", methods}}}};
}

/// One seeded comparison: baseline trials resampled from the committed errors, current trials
/// μ + ρ (x − μ) + √(1 − ρ²) (x′ − μ) (x′ another resample, μ the committed mean) scaled by
/// `loss`: under loss = 1 a null with the same mean and variance, the correlation ρ between the two studies
/// and the committed errors' correlation between parameters of one trial.
study::RegressResult synthetic(const std::vector<Method>& ms, std::uint64_t seed, double rho, double loss,
                               const study::PairedGate& gate) {
  std::mt19937_64 rng(seed);
  const std::size_t N = ms.front().rows.front().size();
  std::uniform_int_distribution<std::size_t> pick(0, N - 1);
  json base = json::object(), cur = json::object();
  for (const auto& m : ms) {
    std::vector<std::vector<double>> b(m.params.size(), std::vector<double>(N)), c = b;
    for (std::size_t t = 0; t < N; ++t) {
      const std::size_t i = pick(rng), j = pick(rng);
      for (std::size_t p = 0; p < m.params.size(); ++p) {
        b[p][t] = m.rows[p][i];
        const double mu = m.mean[p];  // about the mean: the mix keeps mean and variance
        c[p][t] = loss * (mu + rho * (m.rows[p][i] - mu) + std::sqrt(1 - rho * rho) * (m.rows[p][j] - mu));
      }
    }
    const std::vector<double> truth(N, 1.0);
    base[m.name] = method_entry(m.params, b, truth);
    cur[m.name] = method_entry(m.params, c, truth);
  }
  return study::compare_with_baseline(wrap_baseline(base, N), wrap_current(cur, N), 3, gate);
}

bool combined_flagged(const study::RegressResult& r) {
  for (const auto& w : r.worse)
    if (w.parameter == "(all)") return true;
  return false;
}

}  // namespace

TEST(PairedStats, IdenticalErrorsChangeNothing) {
  const std::vector<std::vector<double>> e = {{1, -2, 3, 0.5}, {0.1, 0.2, -0.3, 0.4}};
  const auto m = study::compare_paired({"a", "b"}, e, e);
  EXPECT_EQ(m.n, 4u);
  EXPECT_EQ(m.log_mse_ratio, 0.0);
  EXPECT_EQ(m.se_log_mse_ratio, 0.0);
  EXPECT_EQ(m.median_correlation, 1.0);
}

TEST(PairedStats, ScaledErrorsGiveTheLogRatioAndTheFloorPassesRoundingSizedChanges) {
  const std::vector<std::vector<double>> e = {{1, -2, 3, 0.5, -1}, {0.1, 0.2, -0.3, 0.4, 0.0}};
  auto scaled = e;
  for (auto& row : scaled)
    for (double& v : row) v *= 1.02;
  const auto m = study::compare_paired({"a", "b"}, e, scaled);
  EXPECT_NEAR(m.log_mse_ratio, 2 * std::log(1.02), 1e-12);
  EXPECT_NEAR(m.se_log_mse_ratio, 0.0, 1e-12);
  EXPECT_TRUE(study::paired_rmse_worse(m.log_mse_ratio, m.se_log_mse_ratio, 3.5, 0.005));
  // 0.2 %: certain (SE 0) but below the 0.5 % floor; without the floor it is flagged.
  EXPECT_FALSE(study::paired_rmse_worse(2 * std::log(1.002), 0.0, 3.5, 0.005));
  EXPECT_TRUE(study::paired_rmse_worse(2 * std::log(1.002), 0.0, 3.5, 0.0));
  // A failed trial (NaN) in either study leaves that trial out of every parameter.
  auto failed = scaled;
  failed[1][2] = std::nan("");
  EXPECT_EQ(study::compare_paired({"a", "b"}, e, failed).n, 4u);
}

TEST(PairedStats, ThresholdsSplitTheFamilyWiseRate) {
  EXPECT_NEAR(calib::stats::normal_upper_quantile(0.025), 1.959964, 1e-6);
  EXPECT_NEAR(calib::stats::normal_upper_quantile(1e-3), 3.090232, 1e-6);
  // Two methods with 12 + 9 parameters: α/2 over 2 combined tests, α/2 over 3·21 + 2 others.
  const auto z = study::paired_thresholds(1e-3, 2, 21);
  EXPECT_NEAR(z.z_combined, calib::stats::normal_upper_quantile(2.5e-4), 1e-12);
  EXPECT_NEAR(z.z_parameter, calib::stats::normal_upper_quantile(0.5e-3 / 65), 1e-12);
}

// 400 seeded no-change comparisons with the correlation a small harmless change leaves (0.98,
// as a detector trim of 0.1 s more does): at α = 1e-3 the expected count is ≤ 0.4, and 4 or
// more would have probability < 1e-3 if the rate were 1e-3. At α = 0.1 without the floor the
// rate is measurable: the combined tests alone carry α/2 (rate ≈ 0.05 ± 0.011, 3 SE bounds),
// the whole family at most α (Bonferroni) + 3 SE.
TEST(PairedGate, FalseAlarmRateOnReseededNullComparisons) {
  const auto ms = committed_errors();
  ASSERT_EQ(ms.size(), 2u);
  const int K = 400;
  int alarms = 0, loose_any = 0, loose_combined = 0;
  study::PairedGate loose;
  loose.alpha = 0.1;
  loose.min_change = 0.0;
  for (int k = 0; k < K; ++k) {
    const auto r = synthetic(ms, 1000 + k, 0.98, 1.0, {});
    ASSERT_FALSE(r.pairing_broken) << r.table;
    alarms += !r.ok;
    const auto l = synthetic(ms, 1000 + k, 0.98, 1.0, loose);
    loose_any += !l.ok;
    loose_combined += combined_flagged(l);
  }
  RecordProperty("alarms", alarms);
  RecordProperty("loose_any", loose_any);
  RecordProperty("loose_combined", loose_combined);
  EXPECT_LE(alarms, 3);
  const double se = std::sqrt(0.05 * 0.95 / K);
  EXPECT_NEAR(loose_combined / double(K), 0.05, 3 * se);
  EXPECT_LE(loose_any / double(K), 0.1 + 3 * std::sqrt(0.1 * 0.9 / K));
}

// The power figure of docs/studies.md: a 3 % RMSE loss at the correlation of a 0.1 s longer trim
// is caught in at least 95 % of comparisons (400: bound 0.95 − 3 SE).
TEST(PairedGate, PowerAtTheDocumentedLoss) {
  const auto ms = committed_errors();
  const int K = 400;
  int caught = 0;
  for (int k = 0; k < K; ++k) caught += combined_flagged(synthetic(ms, 5000 + k, 0.98, 1.03, {}));
  RecordProperty("caught", caught);
  EXPECT_GE(caught / double(K), 0.95 - 3 * std::sqrt(0.95 * 0.05 / K));
}

TEST(PairedGate, IndependentDrawsBreakPairing) {
  const auto ms = committed_errors();
  // ρ = 0: the current study's draws share nothing with the baseline's.
  const auto r = synthetic(ms, 7, 0.0, 1.0, {});
  EXPECT_TRUE(r.pairing_broken);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.table.find("pairing broken"), std::string::npos) << r.table;
  EXPECT_NE(r.table.find("median correlation"), std::string::npos) << r.table;
}

TEST(PairedGate, ChangedTruthBreaksPairing) {
  const auto ms = committed_errors();
  const std::size_t N = ms[0].rows[0].size();
  json base = json::object(), cur = json::object();
  std::vector<double> truth(N, 1.0);
  base[ms[0].name] = method_entry(ms[0].params, ms[0].rows, truth);
  truth[17] = 1.001;  // trial 17 drew another sensor
  cur[ms[0].name] = method_entry(ms[0].params, ms[0].rows, truth);
  const auto r = study::compare_with_baseline(wrap_baseline(base, N), wrap_current(cur, N), 3);
  EXPECT_TRUE(r.pairing_broken);
  EXPECT_NE(r.table.find("truth of trial 17"), std::string::npos) << r.table;
}

TEST(PairedGate, FormatOneBaselineIsComparedUnpairedWithANote) {
  json p = {{"rmse", 1.0}, {"mean_error", 0.0}, {"sd_error", 1.0}};
  json m = {{"trials", 200}, {"failures", 0}, {"parameters", {{"b0", p}}}};
  const json base = wrap_baseline({{"known_pose", m}}, 200);
  m["parameters"]["b0"]["rmse"] = 1.14;  // within 3/√400 = 15 %: unpaired passes it
  const auto r = study::compare_with_baseline(base, wrap_current({{"known_pose", m}}, 200), 3);
  EXPECT_TRUE(r.ok) << r.table;
  EXPECT_NE(r.table.find("format 1"), std::string::npos) << r.table;
  EXPECT_NE(r.table.find("--update --overwrite"), std::string::npos) << r.table;
}

TEST(CheckBaseline, HostileBaselinesNameTheKey) {
  json good = study::read_summary(kBaseline);
  EXPECT_NO_THROW(study::check_baseline(good, "b.json"));
  const auto expect_key = [](const json& b, const std::string& key) {
    try {
      study::check_baseline(b, "b.json");
      ADD_FAILURE() << "accepted: " << key;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("'b.json'"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  const std::string m = "scenarios.seed_3d_dodecahedron.methods.known_pose";
  auto b = good;
  b["scenarios"]["seed_3d_dodecahedron"]["methods"]["known_pose"]["trial_errors"]["b0"].erase(0);
  expect_key(b, m + ".trial_errors.b0");
  b = good;
  b["scenarios"]["seed_3d_dodecahedron"]["methods"]["known_pose"]["trial_errors"]["b0"][3] = "x";
  expect_key(b, m + ".trial_errors.b0[3]");
  b = good;
  b["scenarios"]["seed_3d_dodecahedron"]["methods"]["known_pose"]["trial_errors"]["zz"] = json::array();
  expect_key(b, m + ".trial_errors.zz");
  b = good;
  b["scenarios"]["seed_3d_dodecahedron"]["methods"]["known_pose"].erase("truth_sum");
  expect_key(b, m + ".truth_sum");
  b = good;
  b["scenarios"]["seed_3d_dodecahedron"]["methods"]["known_pose"]["failures"] = -1;
  expect_key(b, m + ".failures");
  b = good;
  b["scenarios"]["seed_3d_dodecahedron"]["trials"] = "100";
  expect_key(b, "scenarios.seed_3d_dodecahedron.trials");
  b = good;
  b["accelbench_regression_baseline"] = 3;
  expect_key(b, "accelbench_regression_baseline");
  expect_key(json::array(), "scenarios");
}

namespace {
study::RegressOptions committed(const std::vector<std::string>& sets) {
  study::RegressOptions o;
  o.scenarios = {std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/seed_3d_dodecahedron.yaml"};
  o.baseline_path = kBaseline;
  o.sets = sets;
  o.threads = 2;
  o.out_dir = (fs::path(ACCELBENCH_BINARY_DIR) / "test_scratch" / "regress_paired" /
               ::testing::UnitTest::GetInstance()->current_test_info()->name())
                  .string();
  o.force = true;
  return o;
}
}  // namespace

// The case: 0.1 s more trimmed from every static interval (about 4.5 % fewer samples,
// RMSE about 2 % worse) is a regression the unpaired rules let through.
TEST(RegressPaired, DetectorTrimOfATenthSecondMoreIsCaught) {
  const auto r = study::run_regress(committed({"calibration.detector.trim_s=0.3"}));
  EXPECT_FALSE(r.pairing_broken) << r.table;
  ASSERT_FALSE(r.ok) << r.table;
  bool combined = false;
  for (const auto& w : r.worse) combined = combined || (w.method == "known_pose" && w.parameter == "(all)");
  EXPECT_TRUE(combined) << r.table;
  ASSERT_EQ(r.changes.size(), 2u);
  EXPECT_GT(r.changes[0].ratio_low, 1.0) << r.table;  // the interval says worse, not only the verdict
}

// The same poses held 0.5 s longer: the noise of a sample index now falls in other intervals.
TEST(RegressPaired, ScheduleChangeBreaksPairing) {
  const auto r = study::run_regress(committed({"schedule.dwell_s=5.5"}));
  EXPECT_TRUE(r.pairing_broken) << r.table;
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.worse.empty()) << r.table;  // no verdict: it got better by chance of the draws
}
