// Monte Carlo accuracy of the reduced estimators (two_point, planar_four, ieee1293_tumble) at
// their design targets, on the shipped scenarios: efficiency ≤ 1.10, 95 % coverage in
// [0.93, 0.97], the reported standard error against the Monte Carlo scatter; plus the same checks
// failing for a deliberately broken variant (SE inflated by 10 %, a bias of half a bound sd).
//
// Tolerances from the sampling error at N trials (N = kTrials = 2000):
//   coverage: binomial, sd = √(0.95·0.05/N) = 0.0049, so [0.93, 0.97] is ±4.1 sd;
//   rmse and sd of a Gaussian error: relative sd ≈ 1/√(2N) = 1.6 %; the checks allow 4 of them,
//     efficiency within [1 − 4/√(2N), 1.10] (the lower end catches a bound that is too large),
//     sd_error / se_rms within 1 ± 4/√(2N) = ±6.3 % (se_rms varies little between trials).
//   The bound's own spread between trials is nil (the truth does not vary here).
// With ~20 parameters checked, 4 sd keeps a false alarm below 1e-3 for the whole test.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <map>

#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/io/trials_csv.hpp"
#include "accelbench/study/scenario/loader.hpp"

using namespace accelbench;
namespace fs = std::filesystem;

namespace {

constexpr int kTrials = 2000;
const double kRel = 4.0 / std::sqrt(2.0 * kTrials);

struct Scatter {
  int n = 0, covered = 0;
  double err_sum = 0, err_sq = 0, se_sq = 0, crlb_sq = 0;
};

using Variant = std::function<void(study::ParamResult&)>;

std::map<std::string, Scatter> scatter_of(const std::string& trials_csv, const std::string& method,
                                          const Variant& variant) {
  std::map<std::string, Scatter> s;
  study::read_trials_csv(trials_csv, [&](const study::TrialResult& t) {
    for (const auto& m : t.methods) {
      if (m.method != method || !m.ok) continue;
      for (auto p : m.params) {
        variant(p);
        Scatter& a = s[p.name];
        ++a.n;
        a.err_sum += p.error;
        a.err_sq += p.error * p.error;
        a.se_sq += p.std_error * p.std_error;
        a.crlb_sq += p.crlb_sd * p.crlb_sd;
        if (std::abs(p.error) <= 1.959963984540054 * p.std_error) ++a.covered;
      }
    }
  });
  return s;
}

/// The failed checks, one line each (empty: at target).
std::vector<std::string> off_target(const std::map<std::string, Scatter>& s) {
  std::vector<std::string> bad;
  for (const auto& [name, a] : s) {
    const double n = a.n;
    const double rmse = std::sqrt(a.err_sq / n), crlb = std::sqrt(a.crlb_sq / n), se = std::sqrt(a.se_sq / n);
    const double mean = a.err_sum / n, sd = std::sqrt((a.err_sq - n * mean * mean) / (n - 1));
    const double eff = rmse / crlb, cov = a.covered / n, ratio = sd / se;
    if (!(eff <= 1.10 && eff >= 1 - kRel)) bad.push_back(name + ": efficiency " + std::to_string(eff));
    if (!(cov >= 0.93 && cov <= 0.97)) bad.push_back(name + ": coverage " + std::to_string(cov));
    if (!(std::abs(ratio - 1) <= kRel)) bad.push_back(name + ": sd/SE " + std::to_string(ratio));
  }
  return bad;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + "\n";
  return s;
}

void at_target(const std::string& scenario, const std::string& method, std::size_t params) {
  const auto sc =
      study::load_scenario(std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/" + scenario + ".yaml");
  const fs::path out = fs::path(ACCELBENCH_BINARY_DIR) / "test_scratch" / "reduced_accuracy" / scenario;
  fs::remove_all(out);
  study::RunOptions o;
  o.trials = kTrials;  // the scenario's seed: deterministic
  o.threads = 2;
  o.out_dir = out.string();
  o.plots = false;
  const auto r = study::run_study(sc, o);
  ASSERT_EQ(r.summary["methods"][method]["failures"].get<int>(), 0);
  const std::string csv = (out / "trials.csv").string();
  const auto as_is = scatter_of(csv, method, [](study::ParamResult&) {});
  ASSERT_EQ(as_is.size(), params);
  EXPECT_TRUE(off_target(as_is).empty()) << scenario << "\n" << join(off_target(as_is));
  // Broken variants must fail: an SE 10 % too large (sd/SE = 0.91), and a bias of half a bound sd
  // (efficiency √1.25 = 1.12, coverage ≈ 0.92) in every parameter.
  const auto inflated = scatter_of(csv, method, [](study::ParamResult& p) { p.std_error *= 1.10; });
  EXPECT_EQ(off_target(inflated).size() >= params, true) << join(off_target(inflated));
  const auto biased = scatter_of(csv, method, [](study::ParamResult& p) { p.error += 0.5 * p.crlb_sd; });
  EXPECT_EQ(off_target(biased).size() >= params, true) << join(off_target(biased));
  fs::remove_all(out);
}

}  // namespace

TEST(ReducedAccuracySlow, TwoPointAtTarget) { at_target("seed_1d_flip", "two_point", 2); }
TEST(ReducedAccuracySlow, PlanarFourAtTarget) { at_target("seed_2d_planar", "planar_four", 6); }
TEST(ReducedAccuracySlow, TumbleAtTarget) { at_target("ieee_tumble_12", "ieee1293_tumble", 13); }
TEST(ReducedAccuracySlow, TumbleAsymmetryAtTarget) {
  at_target("ieee_tumble_asymmetry", "ieee1293_tumble", 15);  // + dK1_0, dK1_2
}
