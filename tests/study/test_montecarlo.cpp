// Monte Carlo studies: ordered reduction, determinism across threads and shards, accuracy
// against the Cramér–Rao bound, failures, the registry API.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/engine/registry.hpp"
#include "accelbench/study/engine/shard.hpp"
#include "accelbench/study/engine/summary_json.hpp"
#include "accelbench/study/scale/merge.hpp"
#include "accelbench/study/scenario/loader.hpp"

using namespace accelbench;
namespace fs = std::filesystem;

namespace {

const std::string kDodeca = std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/seed_3d_dodecahedron.yaml";

fs::path scratch(const std::string& name) {
  const fs::path p = fs::path(ACCELBENCH_BINARY_DIR) / "test_scratch" / "montecarlo" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string without_timing_text(const fs::path& summary) {
  return study::without_timing(study::read_summary(summary.string())).dump(2);
}

study::RunResult run(const study::Scenario& sc, const fs::path& out, int trials, int threads,
                     study::ShardSpec shard = {}, const study::Registry* reg = nullptr,
                     std::vector<std::string> methods = {}) {
  study::RunOptions o;
  o.trials = trials;
  o.threads = threads;
  o.shard = shard;
  o.out_dir = out.string();
  o.plots = false;
  o.registry = reg;
  o.methods = std::move(methods);
  return study::run_study(sc, o);
}

}  // namespace

TEST(Shard, ParsesAndSplitsContiguously) {
  const auto s = study::parse_shard("2/4");
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 4);
  // Blocks of 10 trials over 4 shards: [0,2) [2,5) [5,7) [7,10), covering every trial once.
  std::uint64_t prev = 0;
  for (int i = 1; i <= 4; ++i) {
    const study::ShardSpec sh{i, 4};
    EXPECT_EQ(sh.begin(10), prev);
    prev = sh.end(10);
  }
  EXPECT_EQ(prev, 10u);
  for (const char* bad :
       {"", "3", "0/4", "5/4", "1/0", "a/b", "1/4x", " 1/4", "-1/4", "1//4", "1/99999999999"})
    EXPECT_THROW(study::parse_shard(bad), Error) << bad;
}

TEST(ParallelMonteCarlo, RunOrderedCommitsInTrialOrderWhateverTheFinishOrder) {
  // Workers sleep a pseudo-random time per trial so they finish out of order; commit must
  // still see 0, 1, 2, ... and every trial exactly once.
  std::vector<std::uint64_t> seen;
  const auto trial = [](std::uint64_t t) {
    std::this_thread::sleep_for(std::chrono::microseconds((t * 7919) % 300));
    study::TrialResult r;
    r.trial = t;
    return r;
  };
  const auto n = study::run_ordered(
      5, 405, 4, trial, [&](study::TrialResult&& r) { seen.push_back(r.trial); }, nullptr);
  ASSERT_EQ(n, 400u);
  for (std::size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], 5 + i);
}

TEST(ParallelMonteCarlo, RunOrderedStopLeavesACommittedPrefix) {
  std::atomic<bool> stop{false};
  std::vector<std::uint64_t> seen;
  const auto trial = [&](std::uint64_t t) {
    if (t == 50) stop = true;
    std::this_thread::sleep_for(std::chrono::microseconds(100));
    study::TrialResult r;
    r.trial = t;
    return r;
  };
  const auto n = study::run_ordered(
      0, 100000, 3, trial, [&](study::TrialResult&& r) { seen.push_back(r.trial); }, &stop);
  EXPECT_GE(n, 51u);  // trial 50 and everything before it were taken, so they finish
  EXPECT_LT(n, 1000u);
  ASSERT_EQ(seen.size(), n);
  for (std::size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], i);
}

TEST(ParallelMonteCarlo, ThreadCountDoesNotChangeTheSummary) {
  const auto sc = study::load_scenario(kDodeca);
  const auto d1 = scratch("threads1"), d2 = scratch("threads2");
  const auto r1 = run(sc, d1, 48, 1);
  const auto r2 = run(sc, d2, 48, 2);
  ASSERT_TRUE(r1.complete && r2.complete);
  EXPECT_EQ(without_timing_text(d1 / "summary.json"), without_timing_text(d2 / "summary.json"));
  EXPECT_EQ(slurp(d1 / "trials.csv"), slurp(d2 / "trials.csv"));
  EXPECT_EQ(r1.summary["methods"]["known_pose"]["failures"], 0);
}

TEST(ParallelMonteCarlo, FourShardsMergedEqualOneRun) {
  const auto sc = study::load_scenario(kDodeca);
  const auto root = scratch("shards");
  run(sc, root / "single", 30, 2);
  std::vector<std::string> dirs;
  for (int i = 4; i >= 1; --i) {  // any order on the command line
    const auto d = root / ("shard" + std::to_string(i));
    run(sc, d, 30, 1 + i % 2, study::ShardSpec{i, 4});
    dirs.push_back(d.string());
  }
  const auto m = study::merge_shards(dirs, (root / "merged").string());
  EXPECT_EQ(m.trials, 30u);
  EXPECT_EQ(without_timing_text(root / "single" / "summary.json"),
            without_timing_text(root / "merged" / "summary.json"));
  EXPECT_EQ(slurp(root / "single" / "trials.csv"), slurp(root / "merged" / "trials.csv"));
}

TEST(MonteCarlo, SummaryFromTrialsCsvEqualsTheRunningOne) {
  // The summary is a pure function of trials.csv's content: re-reducing the file must give
  // the same methods block (this is what merge and resume rely on).
  const auto sc = study::load_scenario(kDodeca);
  const auto d = scratch("recompute");
  const auto r = run(sc, d, 20, 2);
  study::SummaryAccumulator acc({"known_pose", "orientation_free"});
  study::read_trials_csv((d / "trials.csv").string(), [&](const study::TrialResult& t) { acc.add(t); });
  EXPECT_EQ(acc.methods_json().dump(), r.summary["methods"].dump());
}

namespace {
/// known_pose with a bias added to b0: what a broken estimator looks like to the bench.
class BiasedKnownPose final : public study::Estimator {
 public:
  explicit BiasedKnownPose(std::string name, double bias) : name_(std::move(name)), bias_(bias) {}
  std::string name() const override { return name_; }
  calib::Estimate estimate(const calib::CalibInput& in) const override {
    calib::Estimate e = calib::estimate("known_pose", in);
    e.values[e.index("b0")] += bias_;
    return e;
  }

 private:
  std::string name_;
  double bias_;
};

class Throws final : public study::Estimator {
 public:
  std::string name() const override { return "always_fails"; }
  calib::Estimate estimate(const calib::CalibInput&) const override { throw Error("deliberate failure"); }
};
}  // namespace

TEST(MonteCarlo, RegisteredEstimatorRunsBesideBuiltInsAndFailuresAreCounted) {
  const auto sc = study::load_scenario(kDodeca);
  study::Registry reg;
  reg.add(std::make_shared<BiasedKnownPose>("biased", 0.05));
  reg.add(std::make_shared<Throws>());
  const auto d = scratch("registry");
  const auto r = run(sc, d, 12, 2, {}, &reg, {"known_pose", "biased", "always_fails"});
  ASSERT_TRUE(r.complete);
  const auto& m = r.summary["methods"];
  EXPECT_EQ(m["always_fails"]["failures"], 12);
  EXPECT_EQ(m["always_fails"]["failure_reasons"]["deliberate failure"], 12);
  EXPECT_EQ(m["biased"]["failures"], 0);
  // Same data, same estimator plus 0.05: the error means differ by exactly that.
  EXPECT_NEAR(m["biased"]["parameters"]["b0"]["mean_error"].get<double>() -
                  m["known_pose"]["parameters"]["b0"]["mean_error"].get<double>(),
              0.05, 1e-12);
  EXPECT_EQ(m["biased"]["parameters"]["M11"]["rmse"], m["known_pose"]["parameters"]["M11"]["rmse"]);
}

TEST(MonteCarlo, BadInputIsRefusedByName) {
  const auto sc = study::load_scenario(kDodeca);
  const auto d = scratch("bad");
  try {
    run(sc, d, 2, 1, {}, nullptr, {"no_such_method"});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_method"), std::string::npos);
  }
  EXPECT_THROW(run(sc, d, 0, 1), Error);
  EXPECT_THROW(run(sc, d, 2, 0), Error);
}

TEST(MonteCarloAccuracy, DodecahedronMeetsEfficiencyAndCoverage) {
  // seed_3d_dodecahedron, white noise, N = 2000 trials. Targets: efficiency ≤ 1.05
  // (known_pose), ≤ 1.10 (orientation_free); coverage of the 95 % intervals in [0.93, 0.97].
  // Sampling error: efficiency = RMSE/CRLB has relative SE ≈ 1/√(2N) = 0.0158; coverage has
  // binomial SE √(0.95·0.05/N) = 0.0049. Each figure must be consistent with its target within
  // 3 SE; and efficiency must not be below 1 by more than 3 SE (that would mean the bound is
  // wrong, not that the estimator is good).
  const auto sc = study::load_scenario(kDodeca);
  const auto d = scratch("accuracy");
  const int N = 2000;
  const auto r = run(sc, d, N, 2);
  ASSERT_TRUE(r.complete);
  const double se_eff = 1.0 / std::sqrt(2.0 * N), se_cov = std::sqrt(0.95 * 0.05 / N);
  for (const auto& [method, limit] :
       {std::pair<std::string, double>{"known_pose", 1.05}, {"orientation_free", 1.10}}) {
    const auto& m = r.summary["methods"][method];
    EXPECT_EQ(m["failures"], 0) << method;
    ASSERT_FALSE(m["parameters"].empty()) << method;
    for (const auto& [p, pj] : m["parameters"].items()) {
      ASSERT_TRUE(pj["efficiency"].is_number()) << method << " " << p;
      const double eff = pj["efficiency"].get<double>(), cov = pj["coverage95"].get<double>();
      EXPECT_LE(eff, limit + 3 * se_eff * eff) << method << " " << p;
      EXPECT_GE(eff, 1.0 - 3 * se_eff) << method << " " << p;
      EXPECT_GE(cov, 0.93 - 3 * se_cov) << method << " " << p;
      EXPECT_LE(cov, 0.97 + 3 * se_cov) << method << " " << p;
      // The reported standard errors against the scatter they describe: the sample sd of N
      // errors has relative sd 1/√(2(N−1)) = 0.0158; 4 of them (6.3 %). Caught when broken: an
      // SE inflated by 10 % (coverage alone moves by 0.015 then, inside its allowance).
      const double ratio = pj["sd_error"].get<double>() / pj["se_rms"].get<double>();
      EXPECT_NEAR(ratio, 1.0, 4 / std::sqrt(2.0 * (N - 1))) << method << " " << p << ": sd/SE";
    }
  }
}
