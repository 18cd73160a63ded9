// accelbench design: the search's arithmetic against the closed-form optimum, the design against
// the presets, the target search, the outputs and their checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "accelbench/model/linear.hpp"
#include "accelbench/study/io/writers.hpp"
#include "accelbench/study/scale/design.hpp"
#include "accelbench/study/scale/design_search.hpp"
#include "accelbench/study/scenario/loader.hpp"

namespace fs = std::filesystem;
using namespace accelbench;
using namespace accelbench::study;
using namespace accelbench::study::design_detail;

namespace {

constexpr double kG = 9.80665;

std::vector<std::string> linear_names() {
  const auto& n = model::linear_names();
  return {n.begin(), n.end()};
}

Model white_known_pose(double sigma_mps2, double rest_s, double move_s, double loss_s) {
  Model m;
  m.method = "known_pose";
  m.sensor.acq.sample_rate_hz = 100.0;
  m.sensor.noise.noise_density_mps2_rthz = Vec3::Constant(sigma_mps2 / std::sqrt(100.0));
  m.gravity_mps2 = kG;
  m.sample_rate_hz = 100.0;
  m.rest_s = rest_s;
  m.move_s = move_s;
  m.loss_s = loss_s;
  m.min_dwell_s = loss_s + 1.0;
  m.bound = [](const std::vector<CrlbInterval>& ivs) { return crlb_known_pose(ivs); };
  return m;
}

Criterion worst_reading(const std::vector<std::string>& names) {
  Criterion c;
  c.kind = Kind::worst;
  c.mask.assign(names.size(), true);
  c.weight = Eigen::VectorXd(static_cast<Eigen::Index>(names.size()));
  for (std::size_t j = 0; j < names.size(); ++j)
    c.weight(static_cast<Eigen::Index>(j)) = names[j][0] == 'b' ? 1.0 : kG;
  return c;
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::path(ACCELBENCH_BINARY_DIR) / "test_design" / name;
  fs::remove_all(d);
  fs::create_directories(d.parent_path());
  return d;
}

std::string scenario(const std::string& name) {
  return std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/" + name;
}

}  // namespace

TEST(DesignSearch, DurationAndIntervalsFollowTheRig) {
  const Model m = white_known_pose(0.01, 2.0, 4.0, 1.0);
  const std::vector<Pose> poses = {{Vec3::UnitZ(), 10.0}, {-Vec3::UnitZ(), 5.0}, {Vec3::UnitX(), 6.0}};
  EXPECT_DOUBLE_EQ(duration_s(m, poses), 2.0 + 2 * 4.0 + 21.0);
  const auto ivs = intervals(m, poses);
  ASSERT_EQ(ivs.size(), 3u);
  // The first pose holds the initial rest too; every dwell loses loss_s.
  EXPECT_NEAR(ivs[0].samples, (2.0 + 10.0 - 0.5) * 100.0, 1e-9);
  EXPECT_NEAR(ivs[1].samples, (5.0 - 1.0) * 100.0, 1e-9);
  EXPECT_NEAR(ivs[1].start_s, 2.0 + 10.0 + 4.0 + 0.5, 1e-12);
  EXPECT_NEAR(ivs[2].end_s, 2.0 + 10.0 + 4.0 + 5.0 + 4.0 + 6.0 - 0.5, 1e-12);
  EXPECT_NEAR(ivs[2].f_B_mps2.x(), kG, 1e-12);
  EXPECT_NEAR(ivs[0].sigma_mps2.x(), 0.01, 1e-12);
}

TEST(DesignSearch, KnownPoseReachesTheIsotropicOptimum) {
  // White noise, 12 parameters: with S samples in all, no design does better than
  // var(b_i) = σ²/S and var(M_ij) = 3σ²/(g² S), reached when Σ n_k u_k = 0 and
  // Σ n_k u_k u_kᵀ = S/3 I. The worst scaled sd is then √3 σ / √S.
  const double sigma = 0.01;
  const Model m = white_known_pose(sigma, 2.0, 4.0, 0.0);
  const Criterion c = worst_reading(linear_names());
  for (int n : {5, 6, 8}) {
    std::vector<std::vector<Pose>> starts;
    std::vector<Pose> fib;
    for (int k = 0; k < n; ++k) {
      const double z = 1.0 - (2.0 * k + 1.0) / n, r = std::sqrt(1 - z * z), phi = 2.399963 * k;
      fib.push_back({Vec3(r * std::cos(phi), r * std::sin(phi), z), 0.0});
    }
    starts.push_back(fib);
    const auto f = best_of_n(m, c, n, 140.0, starts, 200);
    ASSERT_TRUE(f) << n;
    EXPECT_LE(duration_s(m, f->poses), 140.0 + 1e-9);
    const double S = (140.0 - 4.0 * (n - 1)) * 100.0;  // every second but the moves is averaged
    const double optimum = std::sqrt(3.0) * sigma / std::sqrt(S);
    EXPECT_GE(f->value, optimum * (1 - 1e-6)) << n;
    EXPECT_LE(f->value, optimum * 1.01) << n;  // the ms rounding of the dwells costs < 0.1 %
    // And the equal-dwell Fibonacci start it came from was worse.
    EXPECT_GT(
        evaluate(m, c,
                 *equal_dwell(m, {fib[0].up_B, fib[1].up_B, fib[2].up_B, fib[3].up_B, fib[4].up_B}, 140.0)),
        f->value);
  }
}

TEST(DesignSearch, ObjectivesAndOrder) {
  Criterion c;
  c.weight = Eigen::Vector3d(1.0, 2.0, 1.0);
  c.mask = {true, true, false};
  const Eigen::MatrixXd C = Eigen::Vector3d(4.0, 1.0, 100.0).asDiagonal();
  c.kind = Kind::worst;
  EXPECT_DOUBLE_EQ(objective(c, C), 2.0);  // max(1·2, 2·1); the masked-out 10 does not count
  c.kind = Kind::a_optimal;
  EXPECT_DOUBLE_EQ(objective(c, C), std::sqrt((4.0 + 4.0) / 2.0));
  c.kind = Kind::d_optimal;
  EXPECT_NEAR(objective(c, C), std::pow(4.0 * 4.0, 0.25), 1e-12);
  EXPECT_TRUE(std::isinf(objective(c, std::nullopt)));

  // Pose 0 stays first; the path visits neighbours in turn.
  std::vector<Pose> p = {
      {Vec3::UnitZ(), 1}, {-Vec3::UnitZ(), 2}, {Vec3(1, 0, 1).normalized(), 3}, {Vec3::UnitX(), 4}};
  const auto o = shortest_path_order(p);
  ASSERT_EQ(o.size(), 4u);
  EXPECT_EQ(o[0].dwell_s, 1);
  EXPECT_EQ(o[1].dwell_s, 3);
  EXPECT_EQ(o[2].dwell_s, 4);
  EXPECT_EQ(o[3].dwell_s, 2);
  EXPECT_LT(travel_rad(o), travel_rad(p));
}

TEST(DesignTargets, ParsesUnitsAndRefusesWhatItCannotRead) {
  const auto names = linear_names();
  EXPECT_NEAR(parse_design_target("b0=0.5mg", names, kG).second, 0.5e-3 * kG, 1e-15);
  EXPECT_NEAR(parse_design_target("M00=50ppm", names, kG).second, 50e-6, 1e-18);
  EXPECT_NEAR(parse_design_target("M01=0.1mrad", names, kG).second, 1e-4, 1e-18);
  EXPECT_NEAR(parse_design_target("b2=0.01mps2", names, kG).second, 0.01, 1e-18);
  EXPECT_THROW(parse_design_target("b0=0.5", names, kG), Error);     // no unit
  EXPECT_THROW(parse_design_target("b0=0.5ppm", names, kG), Error);  // not a bias unit
  EXPECT_THROW(parse_design_target("M00=1mg", names, kG), Error);    // not a ratio unit
  EXPECT_THROW(parse_design_target("b0=-1mg", names, kG), Error);
  // The tumble's terms, in the units its scenario keys use; design_display gives them back.
  const std::vector<std::string> tumble = {"K0_0", "K1_0", "K2_0", "K3_0", "Kip_2", "delta_0_2"};
  EXPECT_NEAR(parse_design_target("K0_0=20ug", tumble, kG).second, 20e-6 * kG, 1e-15);
  EXPECT_NEAR(parse_design_target("K1_0=30ppm", tumble, kG).second, 30e-6, 1e-18);
  EXPECT_NEAR(parse_design_target("K2_0=5ug/g2", tumble, kG).second, 5e-6 / kG, 1e-18);
  EXPECT_NEAR(parse_design_target("K3_0=2ug/g3", tumble, kG).second, 2e-6 / (kG * kG), 1e-18);
  EXPECT_NEAR(parse_design_target("Kip_2=5ug/g2", tumble, kG).second, 5e-6 / kG, 1e-18);
  EXPECT_NEAR(parse_design_target("delta_0_2=10urad", tumble, kG).second, 10e-6, 1e-18);
  EXPECT_THROW(parse_design_target("K2_0=5ppm", tumble, kG), Error);    // not a second-order unit
  EXPECT_THROW(parse_design_target("K3_0=5ug/g2", tumble, kG), Error);  // the second-order unit
  EXPECT_NEAR(design_display("K2_0", 5e-6 / kG, kG).first, 5.0, 1e-12);
  EXPECT_EQ(design_display("K2_0", 5e-6 / kG, kG).second, "ug/g2");
  EXPECT_NEAR(design_display("K3_0", 2e-6 / (kG * kG), kG).first, 2.0, 1e-12);
  EXPECT_EQ(design_display("K0_0", 20e-6 * kG, kG).second, "ug");
  try {
    parse_design_target("bb0=1mg", names, kG);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'b0'"), std::string::npos) << e.what();
  }
}

TEST(DesignRunSlow, SlowMovesBeatTheDodecahedronAndEveryPreset) {
  // The rig: 4 s per move, 140 s in all, white noise, known poses.
  DesignRequest rq;
  rq.scenario_path = scenario("seed_3d_dodecahedron.yaml");
  rq.sets = {"schedule.transition_s=4"};
  rq.budget_s = 140.0;
  rq.verify_trials = 2000;
  rq.threads = 2;
  rq.plots = false;
  rq.out_dir = scratch("slow_moves").string();
  const DesignResult r = run_design(rq);
  EXPECT_LE(r.design.duration_s, 140.0 + 1e-9);
  // --verify: Monte Carlo RMSE within 7 % of the predicted sd for every parameter of the design and
  // of the best preset (relative se at 2,000 trials 1/√4000 = 1.6 %: 7 % is 4.4 se).
  ASSERT_GE(r.best_preset, 0);
  for (const DesignCandidate* c : {&r.design, &r.presets[static_cast<std::size_t>(r.best_preset)]}) {
    ASSERT_TRUE(c->rmse.has_value()) << c->name;
    for (Eigen::Index j = 0; j < c->predicted_sd.size(); ++j)
      EXPECT_NEAR((*c->rmse)(j) / c->predicted_sd(j), 1.0, 0.07)
          << c->name << " " << r.names[static_cast<std::size_t>(j)];
  }
  const DesignCandidate* dodeca = nullptr;
  for (const auto& p : r.presets) {
    if (p.name == "dodecahedron_20") dodeca = &p;
    EXPECT_LE(r.design.objective, p.objective * 1.001) << p.name;
  }
  ASSERT_NE(dodeca, nullptr);
  for (Eigen::Index j = 0; j < r.design.predicted_sd.size(); ++j)
    EXPECT_LE(r.design.predicted_sd(j), 0.8 * dodeca->predicted_sd(j))
        << r.names[static_cast<std::size_t>(j)];
  // The files: the schedule reads back with the design's poses and the scenario loads with them.
  const fs::path dir(rq.out_dir);
  const auto windows = read_schedule_csv((dir / "schedule.csv").string());
  ASSERT_EQ(windows.size(), r.design.poses.size());
  const Scenario sc = load_scenario((dir / "scenario.yaml").string());
  ASSERT_EQ(sc.schedule.poses.size(), r.design.poses.size());
  for (std::size_t k = 0; k < windows.size(); ++k) {
    EXPECT_LT((windows[k].up_B - r.design.poses[k].up_B).norm(), 1e-6);
    EXPECT_NEAR(*sc.schedule.poses[k].dwell_s, *r.design.poses[k].dwell_s, 1e-9);
  }
  EXPECT_DOUBLE_EQ(sc.schedule.transition_s, 4.0);
  const auto j = nlohmann::json::parse(read(dir / "design.json"));
  EXPECT_EQ(j["presets"].size(), r.presets.size());
  EXPECT_EQ(j["design"]["poses"].size(), r.design.poses.size());
}

TEST(DesignRunSlow, TargetSearchReturnsTheShortestScheduleThatMeetsThem) {
  DesignRequest rq;
  rq.scenario_path = scenario("seed_3d_dodecahedron.yaml");
  rq.targets = {"b0=0.1mg", "M11=200ppm"};
  rq.verify_trials = 2000;
  rq.threads = 2;
  rq.plots = false;
  rq.out_dir = scratch("target").string();
  const DesignResult r = run_design(rq);
  ASSERT_TRUE(r.targets_met) << r.target_note;
  EXPECT_LE(r.design.predicted_sd(9), 0.1e-3 * kG);  // b0
  EXPECT_LE(r.design.predicted_sd(4), 200e-6);       // M11
  // --verify confirms it: Monte Carlo RMSE ≤ 1.05 × target (its se at 2,000 trials is 1.6 %).
  ASSERT_TRUE(r.design.rmse.has_value());
  EXPECT_LE((*r.design.rmse)(9), 1.05 * 0.1e-3 * kG);
  EXPECT_LE((*r.design.rmse)(4), 1.05 * 200e-6);
  // Shortest: a budget 10 % shorter misses a target.
  DesignRequest shorter = rq;
  shorter.targets.clear();
  shorter.budget_s = 0.9 * r.budget_s;
  shorter.objective = "worst";
  shorter.out_dir = scratch("target_shorter").string();
  const DesignResult s = run_design(shorter);
  EXPECT_TRUE(s.design.predicted_sd(9) > 0.1e-3 * kG || s.design.predicted_sd(4) > 200e-6);

  // Unreachable within the longest budget allowed: said, with the best reachable value.
  rq.targets = {"b0=0.001mg"};
  rq.max_budget_s = 300.0;
  rq.out_dir = scratch("target_unmet").string();
  const DesignResult u = run_design(rq);
  EXPECT_FALSE(u.targets_met);
  EXPECT_NE(u.target_note.find("cannot be met"), std::string::npos) << u.target_note;
}

TEST(DesignRunSlow, DriftLimitedBiasIsLeftOutAndTheRestBeatsEveryPreset) {
  // tactical_grade: 20 µg of bias instability with τ = 300 s sets the bias bound whatever the
  // schedule of 160 s; the design is made for the other parameters and says so.
  DesignRequest rq;
  rq.scenario_path = scenario("tactical_grade.yaml");
  rq.method = "known_pose_gls";
  rq.budget_s = 160.0;
  rq.out_dir = scratch("drift").string();
  const DesignResult r = run_design(rq);
  ASSERT_FALSE(r.notes.empty());
  EXPECT_NE(r.notes[0].find("b0, b1, b2"), std::string::npos) << r.notes[0];
  for (const auto& p : r.presets) {
    EXPECT_LE(r.design.objective, p.objective * 1.001) << p.name;
    for (Eigen::Index j = 9; j < 12; ++j)  // the biases: at the floor for every schedule
      EXPECT_LE(r.design.predicted_sd(j), 1.02 * p.predicted_sd(j)) << p.name << " " << j;
  }
}

TEST(DesignRunSlow, OrientationFreeConsumerIsNoWorseThanAnyPreset) {
  // consumer_mems (filter, bias instability, random walk, quantization), orientation_free_gls,
  // 200 s: the design's objective is no worse than any preset's at the same budget.
  DesignRequest rq;
  rq.scenario_path = scenario("consumer_mems.yaml");
  rq.method = "orientation_free_gls";
  rq.budget_s = 200.0;
  rq.plots = false;
  rq.out_dir = scratch("consumer").string();
  const DesignResult r = run_design(rq);
  ASSERT_FALSE(r.presets.empty());
  for (const auto& p : r.presets) EXPECT_LE(r.design.objective, p.objective * 1.001) << p.name;
}

TEST(DesignRun, TumbleChoosesTheCountAndDwellOfAnEquallySpacedTumble) {
  // ieee_tumble_12's sensor and rig (2 s moves), 200 s: the count of equally spaced positions
  // about body y and their dwell, every parameter of the 12-point tumble determined.
  DesignRequest rq;
  rq.scenario_path = scenario("ieee_tumble_12.yaml");
  rq.method = "ieee1293_tumble";
  rq.budget_s = 200.0;
  rq.max_poses = 36;
  rq.predict_trials = 2;
  rq.plots = false;
  rq.out_dir = scratch("tumble").string();
  const DesignResult r = run_design(rq);
  for (const char* name : {"K0_1", "K0_0", "K1_0", "K2_0", "K3_0", "K0_2", "K1_2", "K2_2", "K3_2"})
    EXPECT_NE(std::find(r.names.begin(), r.names.end(), name), r.names.end()) << name;
  EXPECT_LE(r.design.duration_s, 200.0 + 1e-9);
  const std::size_t n = r.design.poses.size();
  ASSERT_GE(n, 7u);
  const double step = 2.0 * M_PI / static_cast<double>(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3& u = r.design.poses[k].up_B;
    EXPECT_NEAR(u.y(), 0.0, 1e-9) << k;  // in the tumble plane
    if (k > 0) {
      const Vec3& v = r.design.poses[k - 1].up_B;
      EXPECT_NEAR(std::acos(std::clamp(u.dot(v), -1.0, 1.0)), step, 1e-9) << k;  // equally spaced
      EXPECT_NEAR(*r.design.poses[k].dwell_s, *r.design.poses[0].dwell_s, 1e-3) << k;
    }
  }
  for (Eigen::Index j = 0; j < r.design.predicted_sd.size(); ++j)
    EXPECT_TRUE(std::isfinite(r.design.predicted_sd(j))) << r.names[static_cast<std::size_t>(j)];
  ASSERT_FALSE(r.presets.empty());
  bool has_12 = false;
  for (const auto& p : r.presets) {
    has_12 = has_12 || p.name == "tumble_12";
    // The search covers every preset's count; the predictions are sample-level bounds, whose
    // detected interval lengths differ from the search's by a few samples in ~10 s.
    EXPECT_LE(r.design.objective, p.objective * 1.005) << p.name;
  }
  EXPECT_TRUE(has_12);
  const auto j = nlohmann::json::parse(read(fs::path(rq.out_dir) / "design.json"));
  EXPECT_EQ(j["method"], "ieee1293_tumble");
  EXPECT_NE(j["notes"][0].get<std::string>().find("equally spaced positions about the tumble axis"),
            std::string::npos);
}

TEST(DesignRun, BadOptionsAreRefusedBeforeTheOutputIsTouched) {
  DesignRequest rq;
  rq.scenario_path = scenario("seed_3d_dodecahedron.yaml");
  rq.budget_s = 140.0;
  const fs::path out = scratch("refused");
  rq.out_dir = out.string();
  const auto refused = [&](DesignRequest q, const std::string& needle) {
    try {
      run_design(q);
      ADD_FAILURE() << "accepted: " << needle;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(out)) << needle;
  };
  DesignRequest q = rq;
  q.method = "two_point";
  refused(q, "--method");
  q = rq;
  q.objective = "param:M33";
  refused(q, "param:M33");
  q = rq;
  q.budget_s = 0.0;
  refused(q, "--budget-s");
  q = rq;
  q.min_poses = 3;
  refused(q, "at least 4 poses");
  q = rq;
  q.budget_s = 10.0;  // 5 poses need 2 s rest + 4 moves of 2 s + 5 dwells of 1.5 s
  refused(q, "no schedule of");
  q = rq;
  q.sets = {"schedule.nonsense=1"};
  refused(q, "nonsense");
  q = rq;
  q.scenario_path = scenario("ieee_tumble_12.yaml");
  q.method = "ieee1293_tumble";
  q.sets = {"schedule.tumble_axis=[1,1,0]"};
  refused(q, "is not a body axis");
}
