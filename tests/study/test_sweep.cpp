// --vary parsing, grids, and a small sweep end to end.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "accelbench/study/scale/sweep.hpp"
#include "accelbench/study/scenario/sweep_grid.hpp"

using namespace accelbench;
namespace fs = std::filesystem;

TEST(SweepGrid, ParsesLinearAndLogAxes) {
  auto a = study::parse_vary("sensor.noise.noise_density_ug_rthz=10:10000:4:log");
  EXPECT_EQ(a.key, "sensor.noise.noise_density_ug_rthz");
  EXPECT_TRUE(a.log);
  const auto v = a.values();
  ASSERT_EQ(v.size(), 4u);
  EXPECT_DOUBLE_EQ(v[0], 10);
  EXPECT_NEAR(v[1], 100, 1e-12);
  EXPECT_NEAR(v[2], 1000, 1e-10);
  EXPECT_DOUBLE_EQ(v[3], 10000);
  a = study::parse_vary("schedule.dwell_s=1:5:5");
  EXPECT_FALSE(a.log);
  EXPECT_EQ(a.values(), (std::vector<double>{1, 2, 3, 4, 5}));
  EXPECT_EQ(study::parse_vary("sensor.bias_mg[1]=-1e-3:+2.5e-3:2:lin").values(),
            (std::vector<double>{-1e-3, 2.5e-3}));
  EXPECT_EQ(study::parse_vary("a=3:3:1").values(), (std::vector<double>{3}));
}

TEST(SweepGrid, RefusesMalformedExpressionsByField) {
  const std::map<std::string, std::string> bad = {
      {"", "no '='"},
      {"a", "no '='"},
      {"=1:2:3", "key"},
      {"a b=1:2:3", "key"},
      {"a=1:2", "3 or 4"},
      {"a=1:2:3:log:x", "3 or 4"},
      {"a=x:2:3", "START"},
      {"a=1:nan:3", "STOP"},
      {"a=1:inf:3", "STOP"},
      {"a=1:2:0", "STEPS"},
      {"a=1:2:-3", "STEPS"},
      {"a=1:2:2.5", "STEPS"},
      {"a=1:2:99999", "STEPS"},
      {"a=1:2:3:cubic", "scale"},
      {"a=0:2:3:log", "log"},
      {"a=-1:2:3:log", "log"},
      {"a=1:2:1", "START == STOP"},
      {"a=1:1:3", "repeats"},
  };
  for (const auto& [text, part] : bad) {
    try {
      study::parse_vary(text);
      ADD_FAILURE() << "accepted '" << text << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << text << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find("'" + text + "'"), std::string::npos) << e.what();
    }
  }
}

TEST(SweepGrid, CartesianProductLastAxisFastest) {
  const auto g = study::make_grid({study::parse_vary("a=1:2:2"), study::parse_vary("b=10:30:3")});
  ASSERT_EQ(g.size(), 6u);
  EXPECT_EQ(g[0].values, (std::vector<double>{1, 10}));
  EXPECT_EQ(g[1].values, (std::vector<double>{1, 20}));
  EXPECT_EQ(g[3].values, (std::vector<double>{2, 10}));
  EXPECT_EQ(g[5].overrides({study::parse_vary("a=1:2:2"), study::parse_vary("b=10:30:3")}),
            (std::vector<std::string>{"a=2", "b=30"}));
  EXPECT_THROW(study::make_grid({}), Error);
  EXPECT_THROW(study::make_grid({study::parse_vary("a=1:2:2"), study::parse_vary("a=1:3:2")}), Error);
}

TEST(Sweep, NoiseSweepScalesTheBoundAndWritesCsvAndFigures) {
  const fs::path out = fs::path(ACCELBENCH_BINARY_DIR) / "test_scratch" / "sweep";
  fs::remove_all(out);
  study::SweepOptions o;
  o.scenario_path = std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/noise_sweep.yaml";
  o.axes = {study::parse_vary("sensor.noise.noise_density_ug_rthz=250:1000:2:log")};
  o.trials = 8;
  o.threads = 2;
  o.out_dir = out.string();
  const auto r = study::run_sweep(o);
  ASSERT_TRUE(r.complete);
  ASSERT_EQ(r.points_done, 2u);
  // sweep.csv: the white-noise bound is σ/√n, so its ratio between the points is 4·√(n₂₅₀/n₁₀₀₀).
  // The detector's threshold follows the noise floor, so at 4× the noise it cannot tell the
  // slow ends of the transitions from rest and keeps a few per cent more samples: the ratio is at
  // most 4 and (intervals within ~20 % of each other in length) above 3.6.
  std::ifstream in(r.csv_path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("point,sensor.noise.noise_density_ug_rthz,method,parameter,group", 0), 0u) << line;
  std::map<std::string, std::vector<double>> crlb;
  int rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    ASSERT_EQ(f.size(), 14u) << line;
    crlb[f[2] + "/" + f[3]].push_back(std::stod(f[11]));  // crlb_sd
  }
  EXPECT_EQ(rows, 2 * (21 + 3));  // and the noise method's N per axis
  for (const auto& [k, v] : crlb) {
    ASSERT_EQ(v.size(), 2u) << k;
    EXPECT_LE(v[1] / v[0], 4.0 * (1 + 1e-12)) << k;
    EXPECT_GT(v[1] / v[0], 3.6) << k;
  }
  if (!r.plots.empty()) {
    for (const char* f : {"sweep_known_pose_bias.png", "sweep_known_pose_misalignment.svg",
                          "sweep_orientation_free_angle.png"})
      EXPECT_TRUE(fs::exists(out / f)) << f;
  }
}

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
}  // namespace

// Shards of a sweep run disjoint blocks of grid points into one directory; the same sweep run
// afterwards without --shard reuses every point and writes the sweep.csv a single process writes.
TEST(Sweep, ShardedPointsCollectToTheSingleProcessSweep) {
  const fs::path base = fs::path(ACCELBENCH_BINARY_DIR) / "test_scratch" / "sweep_shards";
  fs::remove_all(base);
  study::SweepOptions o;
  o.scenario_path = std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/noise_sweep.yaml";
  o.axes = {study::parse_vary("sensor.noise.noise_density_ug_rthz=250:1000:3:log")};
  o.trials = 4;
  o.plots = false;

  o.out_dir = (base / "single").string();
  const auto single = study::run_sweep(o);
  ASSERT_TRUE(single.complete);
  EXPECT_EQ(single.points_reused, 0u);

  o.out_dir = (base / "sharded").string();
  o.shard = study::parse_shard("2/2");
  const auto second = study::run_sweep(o);
  EXPECT_FALSE(second.complete);
  EXPECT_FALSE(second.interrupted);
  EXPECT_EQ(second.points_in_shard, 2u);  // points [1, 3) of 3
  EXPECT_EQ(second.points_done, 2u);
  o.shard = study::parse_shard("1/2");
  const auto first = study::run_sweep(o);
  EXPECT_EQ(first.points_reused, 2u);  // shard 2's points are found on disk
  EXPECT_TRUE(first.complete);

  o.shard = study::ShardSpec{};
  const auto collected = study::run_sweep(o);
  EXPECT_TRUE(collected.complete);
  EXPECT_EQ(collected.points_reused, 3u);  // nothing is run again
  EXPECT_EQ(slurp(collected.csv_path), slurp(single.csv_path));

  // A point made from another seed is not reused: it is run again. (Another sweep into the same
  // directory is refused without --force.)
  o.seed = 99;
  o.force = true;
  const auto reseeded = study::run_sweep(o);
  EXPECT_EQ(reseeded.points_reused, 0u);
  EXPECT_NE(slurp(reseeded.csv_path), slurp(single.csv_path));
}

TEST(Sweep, MeansLevelPointsSayItAndAreNotReusedAtTheSampleLevel) {
  const fs::path base = fs::path(ACCELBENCH_BINARY_DIR) / "test_scratch" / "sweep_means";
  fs::remove_all(base);
  study::SweepOptions o;
  o.scenario_path = std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/noise_sweep.yaml";
  o.axes = {study::parse_vary("sensor.noise.noise_density_ug_rthz=250:1000:2:log")};
  o.trials = 4;
  o.plots = false;
  o.fidelity = "means";
  o.out_dir = (base / "sweep").string();
  const auto means = study::run_sweep(o);
  ASSERT_TRUE(means.complete);
  for (const char* point : {"000", "001"}) {
    std::ifstream in(base / "sweep" / "points" / point / "summary.json");
    const auto j = nlohmann::json::parse(in);
    EXPECT_EQ(j["fidelity"], "means") << point;
    EXPECT_FALSE(j["methods"].contains("noise")) << point;
  }
  EXPECT_EQ(study::run_sweep(o).points_reused, 2u);  // the same sweep continues
  const std::string means_csv = slurp(means.csv_path);
  o.fidelity = "sample";
  o.force = true;
  const auto sample = study::run_sweep(o);
  EXPECT_EQ(sample.points_reused, 0u);
  EXPECT_NE(slurp(sample.csv_path), means_csv);
}
