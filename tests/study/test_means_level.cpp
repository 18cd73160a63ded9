// The means-level fidelity (run --fidelity means): the drawn interval means have the noise
// model's covariance and the weights their expected variance; a study at this fidelity says so,
// leaves out what reads samples, cannot be mixed with a sample-level one; and it measures the same
// RMSE as the sample level within the sampling error (white and coloured noise).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "accelbench/study/engine/crlb.hpp"
#include "accelbench/study/engine/means_level.hpp"
#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/scale/resume.hpp"
#include "accelbench/study/scenario/loader.hpp"

using namespace accelbench;
using namespace accelbench::study;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path p = fs::path(ACCELBENCH_BINARY_DIR) / "test_scratch" / "means_level" / name;
  fs::remove_all(p);
  fs::create_directories(p.parent_path());
  return p;
}

Scenario shipped(const std::string& name, const std::vector<std::string>& sets = {}) {
  return load_scenario(std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/" + name + ".yaml", sets);
}

RunResult study_of(const Scenario& sc, const std::string& fidelity, int trials, const std::string& dir) {
  RunOptions o;
  o.trials = trials;
  o.threads = 2;
  o.plots = false;
  o.fidelity = fidelity;
  o.out_dir = scratch(dir).string();
  return run_study(sc, o);
}

}  // namespace

TEST(MeansLevel, DrawnMeansHaveTheNoiseModelsCovarianceAndWeights) {
  // tactical_grade: white noise through an anti-alias filter, bias instability, random walk and
  // quantization. Over T trials the sample covariance of the drawn means against Σ: variance of
  // interval k's mean within 5 relative se (√(2/T)), the correlation of the first and last interval
  // within 5 se (1/√T) of Σ's; the mean of the drawn sd² within 5 se of v_k.
  const Scenario sc = shipped("tactical_grade");
  const StudyTruth truth = simulate_truth(sc);
  const auto& f = truth.sim.truth.motion;
  const auto mean_f = [&](std::int64_t a, std::int64_t b) {
    const auto idx = [&](std::int64_t t) {
      return static_cast<std::size_t>(std::clamp<std::int64_t>((t - f.t0_ns + f.dt_ns / 2) / f.dt_ns, 0,
                                                               static_cast<std::int64_t>(f.size()) - 1));
    };
    Vec3 s = Vec3::Zero();
    for (std::size_t i = idx(a); i <= idx(b); ++i) s += f.f_B_mps2[i];
    return Vec3(s / static_cast<double>(idx(b) - idx(a) + 1));
  };
  const MeansLevel m = prepare_means_level(sc, truth, sc.calibration.detector, mean_f);
  const std::size_t K = m.intervals.size();
  ASSERT_GE(K, 10u);
  const int T = 4000;
  std::vector<Eigen::MatrixXd> draws(3, Eigen::MatrixXd(T, static_cast<Eigen::Index>(K)));
  Eigen::MatrixXd sd2_sum = Eigen::MatrixXd::Zero(3, static_cast<Eigen::Index>(K));
  for (int t = 0; t < T; ++t) {
    const auto ivs =
        draw_interval_means(m, sc.sensor, Vec3::Zero(), {sc.seed, static_cast<std::uint64_t>(t)});
    ASSERT_EQ(ivs.size(), K);
    for (std::size_t k = 0; k < K; ++k)
      for (int i = 0; i < 3; ++i) {
        draws[static_cast<std::size_t>(i)](t, static_cast<Eigen::Index>(k)) = ivs[k].mean_mps2(i);
        sd2_sum(i, static_cast<Eigen::Index>(k)) += ivs[k].sd_mps2(i) * ivs[k].sd_mps2(i);
      }
  }
  for (int i = 0; i < 3; ++i) {
    const Eigen::MatrixXd& X = draws[static_cast<std::size_t>(i)];
    const Eigen::MatrixXd C = X.rowwise() - X.colwise().mean();
    const Eigen::MatrixXd S = C.transpose() * C / (T - 1.0);
    const Eigen::MatrixXd& L = m.chol[static_cast<std::size_t>(i)];
    const Eigen::MatrixXd sigma = L * L.transpose();
    for (Eigen::Index k = 0; k < static_cast<Eigen::Index>(K); ++k) {
      EXPECT_NEAR(S(k, k) / sigma(k, k), 1.0, 5.0 * std::sqrt(2.0 / T)) << "axis " << i << " interval " << k;
      const double v = m.within[static_cast<std::size_t>(i)](k);
      ASSERT_GT(v, 0.0);
      // sd² = v χ²_ν/ν: relative sd √(2/ν), and of the mean of T of them √(2/(ν T)).
      const double nu = static_cast<double>(m.intervals[static_cast<std::size_t>(k)].samples) - 1.0;
      EXPECT_NEAR(sd2_sum(i, k) / T / v, 1.0, 5.0 * std::sqrt(2.0 / (nu * T)))
          << "axis " << i << " interval " << k;
    }
    const Eigen::Index a = 0, b = static_cast<Eigen::Index>(K) - 1;
    const double r_model = sigma(a, b) / std::sqrt(sigma(a, a) * sigma(b, b));
    const double r_drawn = S(a, b) / std::sqrt(S(a, a) * S(b, b));
    EXPECT_NEAR(r_drawn, r_model, 5.0 / std::sqrt(T)) << "axis " << i;
    // The drift couples them: a test of the correlation, not of zero.
    EXPECT_GT(std::abs(r_model), 10.0 / std::sqrt(T)) << "axis " << i;
  }
}

TEST(MeansLevel, StudySaysItsFidelityAndLeavesOutWhatReadsSamples) {
  const Scenario sc = shipped("seed_3d_dodecahedron");
  const RunResult r = study_of(sc, "means", 40, "says");
  ASSERT_TRUE(r.complete);
  EXPECT_EQ(r.summary["fidelity"], "means");
  EXPECT_TRUE(r.summary["methods"].contains("known_pose"));
  EXPECT_TRUE(r.summary["methods"].contains("orientation_free"));
  EXPECT_FALSE(r.summary["methods"].contains("noise"));  // the method every study adds, left out
  EXPECT_EQ(r.summary["methods"]["known_pose"]["failures"], 0);
  const RunResult s = study_of(sc, "sample", 5, "says_sample");
  EXPECT_EQ(s.summary["fidelity"], "sample");
  EXPECT_TRUE(s.summary["methods"].contains("noise"));

  // Asked for by name, or a method of samples: refused before anything is written.
  for (const std::string m : {"noise", "spin_lever_arm", "external:x"}) {
    RunOptions o;
    o.trials = 5;
    o.fidelity = "means";
    o.methods = {"known_pose", m};
    o.out_dir = scratch("refused_" + std::to_string(m.size())).string();
    try {
      run_study(sc, o);
      ADD_FAILURE() << m << " accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("--fidelity means"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(m), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(o.out_dir)) << m;
  }
  RunOptions bad;
  bad.trials = 5;
  bad.fidelity = "samples";
  bad.out_dir = scratch("bad_fidelity").string();
  EXPECT_THROW(run_study(sc, bad), Error);
  EXPECT_FALSE(fs::exists(bad.out_dir));
}

TEST(MeansLevel, OneDirectionHoldsOneFidelity) {
  // The output directory's identity has the fidelity: a means-level study does not silently replace
  // a sample-level one, and --resume continues at the fidelity the summary records.
  const Scenario sc = shipped("seed_3d_dodecahedron");
  RunOptions o;
  o.trials = 20;
  o.plots = false;
  o.out_dir = scratch("identity").string();
  ASSERT_TRUE(run_study(sc, o).complete);
  RunOptions m = o;
  m.fidelity = "means";
  EXPECT_THROW(run_study(sc, m), Error);
  m.force = true;
  ASSERT_TRUE(run_study(sc, m).complete);
  const ResumePoint p = read_resume_point(o.out_dir);
  EXPECT_EQ(p.fidelity, "means");
}

namespace {

// RMSE per parameter of both fidelities at N trials: two independent RMSEs of n normal errors have
// log-ratio sd √(1/(2N) + 1/(2N)) = 1/√N (0.022 at 2,000); 4 sd allowed per parameter.
void expect_same_rmse(const std::string& scenario, const std::vector<std::string>& methods) {
  const int N = 2000;
  const Scenario sc = shipped(scenario, {"calibration.estimate_noise=false"});
  RunOptions o;
  o.trials = N;
  o.threads = 2;
  o.plots = false;
  o.methods = methods;
  o.out_dir = scratch(scenario + "_sample").string();
  const RunResult a = run_study(sc, o);
  o.fidelity = "means";
  o.out_dir = scratch(scenario + "_means").string();
  const RunResult b = run_study(sc, o);
  ASSERT_TRUE(a.complete && b.complete);
  for (const auto& method : methods) {
    const auto& pa = a.summary["methods"][method]["parameters"];
    const auto& pb = b.summary["methods"][method]["parameters"];
    ASSERT_FALSE(pa.empty()) << method;
    EXPECT_EQ(a.summary["methods"][method]["failures"], 0) << method;
    EXPECT_EQ(b.summary["methods"][method]["failures"], 0) << method;
    for (const auto& [name, v] : pa.items()) {
      ASSERT_TRUE(pb.contains(name)) << method << " " << name;
      const double ra = v["rmse"].get<double>(), rb = pb[name]["rmse"].get<double>();
      EXPECT_NEAR(std::log(rb / ra), 0.0, 4.0 / std::sqrt(N)) << scenario << " " << method << " " << name;
    }
  }
}

}  // namespace

TEST(MeansLevelSlow, SameRmseAsTheSampleLevelWithWhiteNoise) {
  expect_same_rmse("seed_3d_dodecahedron", {"known_pose", "orientation_free"});
}

TEST(MeansLevelSlow, SameRmseAsTheSampleLevelWithColouredNoise) {
  expect_same_rmse("tactical_grade",
                   {"known_pose", "orientation_free", "known_pose_gls", "orientation_free_gls"});
}
