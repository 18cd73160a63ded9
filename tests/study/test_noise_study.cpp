// The noise method in a study: truth and bound from the "noise" truth family, accuracy against
// the variance bound at 2,000 trials, and the scenarios' outputs unchanged unless listed.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "accelbench/calib/noise_whitening.hpp"
#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/engine/pipeline.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "support/accuracy_targets.hpp"

using namespace accelbench;
namespace fs = std::filesystem;

namespace {

const std::string kDodeca = std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/seed_3d_dodecahedron.yaml";

fs::path scratch(const std::string& name) {
  const fs::path p = fs::path(ACCELBENCH_BINARY_DIR) / "test_scratch" / "noise_study" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

study::RunResult run(const study::Scenario& sc, const fs::path& out, int trials,
                     std::vector<std::string> methods) {
  study::RunOptions o;
  o.trials = trials;
  o.threads = 2;
  o.out_dir = out.string();
  o.plots = false;
  o.methods = std::move(methods);
  return study::run_study(sc, o);
}

// seed_3d_dodecahedron (white noise 1000 ug/rtHz, no filter, no quantization): the model of
// the noise method holds. Efficiency = RMSE/bound has relative SE 1/sqrt(2N); coverage has
// binomial SE sqrt(0.95*0.05/N). Targets: efficiency <= 1.10, coverage in [0.93, 0.97], each
// within 3 SE; efficiency below 1 by more than 3 SE would mean the bound is wrong.
TEST(NoiseAccuracySlow, DodecahedronWhiteNoiseDensityMeetsTheBound) {
  const auto sc = study::load_scenario(kDodeca);
  const int N = 2000;
  const auto r = run(sc, scratch("accuracy"), N, {"noise"});
  ASSERT_TRUE(r.complete);
  const double se_eff = 1.0 / std::sqrt(2.0 * N), se_cov = std::sqrt(0.95 * 0.05 / N);
  const auto& m = r.summary["methods"]["noise"];
  EXPECT_EQ(m["failures"], 0);
  for (const char* p : {"N_x", "N_y", "N_z"}) {
    const auto& pj = m["parameters"][p];
    ASSERT_TRUE(pj["efficiency"].is_number()) << p;
    const double eff = pj["efficiency"].get<double>(), cov = pj["coverage95"].get<double>();
    // The truth is the scenario's density (1000 ug/rtHz in m/s^2/rtHz).
    EXPECT_NEAR(pj["truth_mean"].get<double>(), 1000e-6 * 9.80665, 1e-12) << p;
    EXPECT_LE(eff, 1.10 + 3 * se_eff * eff) << p;
    EXPECT_GE(eff, 1.0 - 3 * se_eff) << p;
    EXPECT_GE(cov, 0.93 - 3 * se_cov) << p;
    EXPECT_LE(cov, 0.97 + 3 * se_cov) << p;
  }
  // The scenario's 2 s rest does not show B or K: they are not reported (never guessed).
  EXPECT_FALSE(m["parameters"].contains("B_x"));
  EXPECT_FALSE(m["parameters"].contains("K_x"));
}

// The recoverability rows of B and K (scripts/recoverability.tsv): a 600 s rest, N 50 ug/rtHz,
// and B 200 ug at tau_c 5 s, or K 100 ug/s/rtHz. Same targets and allowances as above at N
// trials (200: efficiency within 15 %, coverage within 4.6 %, 3 sd; a 600 s record a trial
// keeps N small); the truth is the scenario's coefficient and the bound the Whittle information.
// companions: parameters reported with the term (tau_ with B_), with their truth.
void expect_rest_term_on_target(const std::vector<std::string>& sets, const std::string& prefix, double truth,
                                const std::string& absent, int N,
                                const std::vector<std::pair<std::string, double>>& companions = {}) {
  std::vector<std::string> all{"schedule.initial_rest_s=600", "sensor.noise.noise_density_ug_rthz=50"};
  all.insert(all.end(), sets.begin(), sets.end());
  const auto sc = study::load_scenario(kDodeca, all);
  const auto r = run(sc, scratch("rest_" + prefix), N, {"noise"});
  ASSERT_TRUE(r.complete);
  const double se_eff = 1.0 / std::sqrt(2.0 * N), se_cov = std::sqrt(0.95 * 0.05 / N);
  const auto& m = r.summary["methods"]["noise"];
  EXPECT_EQ(m["failures"], 0);
  for (const char* a : {"x", "y", "z"}) {
    const std::string p = prefix + a;
    ASSERT_TRUE(m["parameters"].contains(p)) << p;
    const auto& pj = m["parameters"][p];
    // Reported in nearly every trial: the model choice misses B in about 1 % of records (it
    // prefers the full model on the differences where a spurious walk passes its test).
    EXPECT_GE(pj["n"].get<int>(), 0.97 * N) << p;
    ASSERT_TRUE(pj["efficiency"].is_number()) << p;
    const double eff = pj["efficiency"].get<double>(), cov = pj["coverage95"].get<double>();
    EXPECT_NEAR(pj["truth_mean"].get<double>(), truth, 1e-12) << p;
    EXPECT_LE(eff, 1.10 + 3 * se_eff * eff) << p;
    EXPECT_GE(eff, 1.0 - 3 * se_eff) << p;
    EXPECT_GE(cov, 0.93 - 3 * se_cov) << p;
    EXPECT_LE(cov, 0.97 + 3 * se_cov) << p;
    // N beside the term: the rest's white level with the other intervals, its bound the rest's
    // Whittle information plus theirs; the truth the injected density.
    const std::string n_name = std::string("N_") + a;
    EXPECT_NEAR(m["parameters"][n_name]["truth_mean"].get<double>(), 50e-6 * 9.80665, 1e-12) << n_name;
    test::expect_on_target(m, {n_name}, N);
    for (const auto& [c, c_truth] : companions) {
      const std::string name = c + a;
      ASSERT_TRUE(m["parameters"].contains(name)) << name;
      EXPECT_NEAR(m["parameters"][name]["truth_mean"].get<double>(), c_truth, 1e-12) << name;
      test::expect_on_target(m, {name}, N);
    }
    // The absent term: its likelihood-ratio test at 0.1 % keeps it in few trials.
    const std::string q = absent + a;
    if (m["parameters"].contains(q)) {
      EXPECT_LT(m["parameters"][q]["n"].get<int>(), N / 50) << q;
    }
  }
}

TEST(NoiseAccuracySlow, BiasInstabilityFromTheRestMeetsTheBound) {
  expect_rest_term_on_target(
      {"sensor.noise.bias_instability_ug=[200,200,200]", "sensor.noise.bias_instability_tau_s=[5,5,5]"}, "B_",
      200e-6 * 9.80665, "K_", 200, {{"tau_", 5.0}});
}

// With a walk the final fit is the exact Gaussian likelihood's maximum (noise_state_space.hpp):
// the Whittle fit on the differences scattered 1.6-1.8x the bound (their periodogram's shared
// boundary term), and the bound is the information of the spectral density itself.
TEST(NoiseAccuracySlow, RandomWalkFromTheRestMeetsTheBound) {
  expect_rest_term_on_target({"sensor.noise.random_walk_ug_per_s_rthz=[100,100,100]"}, "K_", 100e-6 * 9.80665,
                             "B_", 200);
}

// The shipped scenarios with an anti-alias filter (order 2: tactical_grade 80 Hz, 1 kHz -> 200 Hz;
// consumer_mems 40 Hz, 1 kHz -> 100 Hz): whitened, N meets its bound. The truth is the injected
// density plus the quantization's LSB^2/12 through the whitening (white_gain: the rounding error
// is white at the output rate); 400 trials (efficiency within 11 %, coverage within 3.3 %, 3 SE).
void expect_filtered_on_target(const std::string& scenario, double density_ug_rthz, int N) {
  const auto sc =
      study::load_scenario(std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/" + scenario + ".yaml");
  ASSERT_GT(sc.sensor.acq.antialias_order, 0);
  const auto r = run(sc, scratch("filtered_" + scenario), N, {"noise"});
  ASSERT_TRUE(r.complete);
  const auto& m = r.summary["methods"]["noise"];
  const double fs = sc.sensor.acq.sample_rate_hz, q = sc.sensor.acq.resolution_mps2;
  const double gain = calib::antialias_whitener(study::noise_options(sc).antialias, fs).white_gain(100000);
  const double Nd = density_ug_rthz * 1e-6 * 9.80665;
  const double truth = std::sqrt(Nd * Nd + q * q / 12.0 * gain / fs);
  for (const char* p : {"N_x", "N_y", "N_z"})
    // Within 5 % of the quantization's share: an interval of n samples has the gain of its first p
    // rows too, O(p/n) = 2 % from the limit at n = 460 (p = 10); the gain itself is 1.19.
    EXPECT_NEAR(m["parameters"][p]["truth_mean"].get<double>(), truth, 0.05 * (truth - Nd) + 1e-15) << p;
  test::expect_on_target(m, {"N_x", "N_y", "N_z"}, N);
}

TEST(NoiseAccuracySlow, TacticalGradeDensityUnderTheFilterMeetsTheBound) {
  expect_filtered_on_target("tactical_grade", 30, 400);
}

TEST(NoiseAccuracySlow, ConsumerMemsDensityUnderTheFilterMeetsTheBound) {
  expect_filtered_on_target("consumer_mems", 220, 400);
}

// Under tactical_grade's filter the truth is the injected density (its 1 ug LSB adds 3e-7 of it)
// and the noise method's caveats no longer name the filter; nor do known_pose's (its whole-noise
// bound models the filter), while a method whose bound is the white one, pose_refine, still does.
TEST(NoiseStudy, FilteredTruthIsTheInjectedDensityWithoutTheFilterCaveat) {
  const auto sc = study::load_scenario(std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/tactical_grade.yaml");
  const auto r = run(sc, scratch("filtered_few"), 4, {"noise", "known_pose", "pose_refine"});
  ASSERT_TRUE(r.complete);
  const double Nd = 30e-6 * 9.80665;
  for (const char* p : {"N_x", "N_y", "N_z"})
    EXPECT_NEAR(r.summary["methods"]["noise"]["parameters"][p]["truth_mean"].get<double>(), Nd, 1e-6 * Nd)
        << p;
  const auto& caveats = r.summary["crlb"]["methods"];
  for (const auto& c : caveats["noise"]["caveats"])
    EXPECT_EQ(c.get<std::string>().find("anti-alias"), std::string::npos);
  for (const auto& c : caveats["known_pose"]["caveats"])
    EXPECT_EQ(c.get<std::string>().find("anti-alias"), std::string::npos);
  bool pose_refine_has_it = false;
  for (const auto& c : caveats["pose_refine"]["caveats"])
    pose_refine_has_it |= c.get<std::string>().find("anti-alias") != std::string::npos;
  EXPECT_TRUE(pose_refine_has_it);
}

TEST(NoiseStudy, TruthAndBoundAtFewTrials) {
  const auto sc = study::load_scenario(kDodeca);
  const auto r = run(sc, scratch("few"), 20, {"noise", "known_pose"});
  ASSERT_TRUE(r.complete);
  const auto& n = r.summary["methods"]["noise"]["parameters"]["N_y"];
  ASSERT_TRUE(n["crlb_sd"].is_number());
  // Bound N/sqrt(2 D), D = sum of (n_k - 2) over about 20 intervals of ~4.5 s at 100 Hz.
  const double N = 1000e-6 * 9.80665;
  EXPECT_GT(n["crlb_sd"].get<double>(), N / std::sqrt(2.0 * 20 * 700));
  EXPECT_LT(n["crlb_sd"].get<double>(), N / std::sqrt(2.0 * 20 * 300));
  // known_pose beside it keeps its own truth and bound.
  EXPECT_TRUE(r.summary["methods"]["known_pose"]["parameters"]["M00"]["efficiency"].is_number());
}

}  // namespace
