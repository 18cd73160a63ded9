// merge refuses shards that do not make one study, naming which.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/engine/summary_json.hpp"
#include "accelbench/study/scale/merge.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "accelbench/study/sys/atomic_write.hpp"

using namespace accelbench;
namespace fs = std::filesystem;

namespace {

const std::string kDodeca = std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/seed_3d_dodecahedron.yaml";

class MergeRefusals : public ::testing::Test {
 protected:
  // One directory per test: ctest runs the tests of this suite in parallel processes.
  static fs::path root() {
    return fs::path(ACCELBENCH_BINARY_DIR) / "test_scratch" / "merge" /
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
  }
  static std::string shard(const std::string& name, int index, int count, std::vector<std::string> sets = {},
                           std::uint64_t seed = 5) {
    const fs::path d = root() / name;
    if (fs::exists(d / "summary.json")) return d.string();
    study::RunOptions o;
    o.trials = 6;
    o.seed = seed;
    o.shard = {index, count};
    o.out_dir = d.string();
    o.plots = false;
    o.methods = {"known_pose"};
    study::run_study(study::load_scenario(kDodeca, sets), o);
    return d.string();
  }
  void SetUp() override { fs::remove_all(root()); }

  static std::string merge_error(const std::vector<std::string>& dirs) {
    try {
      study::merge_shards(dirs, (root() / "out").string());
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
  static void edit(const std::string& dir, const std::function<void(nlohmann::ordered_json&)>& f) {
    auto j = study::read_summary(dir + "/summary.json");
    f(j);
    study::write_file_atomic(dir + "/summary.json", j.dump(2));
  }
  static std::string copy(const std::string& from, const std::string& name) {
    const fs::path to = root() / name;
    fs::remove_all(to);
    fs::copy(from, to, fs::copy_options::recursive);
    return to.string();
  }
};

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST_F(MergeRefusals, AcceptsACompleteSet) {
  const auto a = shard("a1", 1, 2), b = shard("a2", 2, 2);
  const auto m = study::merge_shards({b, a}, (root() / "ok").string());
  EXPECT_EQ(m.trials, 6u);
}

TEST_F(MergeRefusals, DifferentSeeds) {
  const auto e = merge_error({shard("a1", 1, 2), shard("s7", 2, 2, {}, 7)});
  EXPECT_TRUE(has(e, "seeds")) << e;
  EXPECT_TRUE(has(e, "s7")) << e;
}

TEST_F(MergeRefusals, DifferentScenarios) {
  const auto e =
      merge_error({shard("a1", 1, 2), shard("noisy2", 2, 2, {"sensor.noise.noise_density_ug_rthz=2000"})});
  EXPECT_TRUE(has(e, "different scenarios")) << e;
  EXPECT_TRUE(has(e, "noise")) << e;
  EXPECT_TRUE(has(e, "noisy2")) << e;
}

TEST_F(MergeRefusals, DifferentVersions) {
  const auto v = copy(shard("a2", 2, 2), "oldversion");
  edit(v, [](auto& j) { j["accelbench_version"] = "0.0.9"; });
  const auto e = merge_error({shard("a1", 1, 2), v});
  EXPECT_TRUE(has(e, "versions")) << e;
  EXPECT_TRUE(has(e, "0.0.9")) << e;
}

TEST_F(MergeRefusals, DifferentFidelitiesAndTheMergedOnesSays) {
  const auto m = copy(shard("a2", 2, 2), "means2");
  edit(m, [](auto& j) { j["fidelity"] = "means"; });
  const auto e = merge_error({shard("a1", 1, 2), m});
  EXPECT_TRUE(has(e, "fidelities")) << e;
  EXPECT_TRUE(has(e, "means")) << e;
  // Shards of one fidelity: the merged summary says it.
  const auto m1 = copy(shard("a1", 1, 2), "means1");
  edit(m1, [](auto& j) { j["fidelity"] = "means"; });
  const auto r = study::merge_shards({m1, m}, (root() / "merged").string());
  EXPECT_EQ(r.summary["fidelity"], "means");
}

TEST_F(MergeRefusals, DifferentShardCounts) {
  const auto e = merge_error({shard("a1", 1, 2), shard("t2of3", 2, 3)});
  EXPECT_TRUE(has(e, "shard counts")) << e;
  EXPECT_TRUE(has(e, "t2of3")) << e;
}

TEST_F(MergeRefusals, MissingAndDuplicateShards) {
  const auto a1 = shard("a1", 1, 2);
  EXPECT_TRUE(has(merge_error({a1}), "missing shard(s) 2/2"));
  const auto dup = copy(a1, "a1copy");
  const auto e = merge_error({a1, dup, shard("a2", 2, 2)});
  EXPECT_TRUE(has(e, "shard 1/2 given twice")) << e;
  EXPECT_TRUE(has(e, "a1copy")) << e;
}

TEST_F(MergeRefusals, FailedShardIsReportedNotDropped) {
  const auto a1 = shard("a1", 1, 2);
  // A shard whose process died before writing anything.
  fs::create_directories(root() / "dead");
  auto e = merge_error({a1, (root() / "dead").string()});
  EXPECT_TRUE(has(e, "dead: no summary.json")) << e;
  // A shard that was interrupted: its summary says so.
  const auto part = copy(shard("a2", 2, 2), "partial");
  edit(part, [](auto& j) { j["complete"] = false; });
  e = merge_error({a1, part});
  EXPECT_TRUE(has(e, "incomplete")) << e;
  EXPECT_TRUE(has(e, "partial")) << e;
  // A shard whose trials.csv lost rows.
  const auto cut = copy(shard("a2", 2, 2), "cut");
  {
    std::ifstream in(cut + "/trials.csv");
    std::string header, first;
    std::getline(in, header);
    std::getline(in, first);
    std::ofstream(cut + "/trials.csv") << header << "\n" << first << "\n";
  }
  e = merge_error({a1, cut});
  EXPECT_TRUE(has(e, "cut")) << e;
  EXPECT_TRUE(has(e, "trials")) << e;
}

TEST_F(MergeRefusals, DifferentTrialCounts) {
  // Shard 2/2 of a 6-trial study with shard 1/2 of an 8-trial one: the trial ranges do not
  // tile one study. Caught when broken: the trials_requested comparison dropped.
  const auto t8 = root() / "t8";
  study::RunOptions o;
  o.trials = 8;
  o.seed = 5;
  o.shard = {1, 2};
  o.out_dir = t8.string();
  o.plots = false;
  o.methods = {"known_pose"};
  study::run_study(study::load_scenario(kDodeca), o);
  const auto e = merge_error({t8.string(), shard("a2", 2, 2)});
  EXPECT_TRUE(has(e, "trial counts")) << e;
  EXPECT_TRUE(has(e, "8 vs 6")) << e;
  EXPECT_TRUE(has(e, "t8")) << e;
  EXPECT_FALSE(fs::exists(root() / "out")) << "--out touched before the shards were checked";
}

TEST_F(MergeRefusals, MissingTrialsCsv) {
  // A shard with its summary but no trials.csv (deleted, or the copy stopped): refused by name
  // before --out is touched. Caught when broken: the check for trials.csv dropped (the merge
  // would then fail later, with --out already created, or merge the other shard alone).
  const auto gone = copy(shard("a2", 2, 2), "nocsv");
  fs::remove(fs::path(gone) / "trials.csv");
  const auto e = merge_error({shard("a1", 1, 2), gone});
  EXPECT_TRUE(has(e, "nocsv")) << e;
  EXPECT_TRUE(has(e, "no trials.csv")) << e;
  EXPECT_FALSE(fs::exists(root() / "out")) << "--out touched before the shards were checked";
}

TEST_F(MergeRefusals, OutIsOneOfTheShards) {
  // `merge a1 a2 --out a2` would overwrite a shard's trials.csv while reading it. Caught when
  // broken: the equivalence check dropped (the shard's files would be replaced by the merge).
  const auto a1 = shard("a1", 1, 2), a2 = shard("a2", 2, 2);
  const std::string before = study::read_file(a2 + "/trials.csv");
  try {
    study::merge_shards({a1, a2}, a2);
    ADD_FAILURE() << "merge into a shard accepted";
  } catch (const Error& e) {
    EXPECT_TRUE(has(e.what(), "is one of the shards")) << e.what();
    EXPECT_TRUE(has(e.what(), a2)) << e.what();
  }
  EXPECT_EQ(study::read_file(a2 + "/trials.csv"), before);
  // The same directory spelt another way is still the shard.
  try {
    study::merge_shards({a1, a2}, (fs::path(a2) / ".." / "a2").string());
    ADD_FAILURE() << "merge into a shard (other spelling) accepted";
  } catch (const Error& e) {
    EXPECT_TRUE(has(e.what(), "is one of the shards")) << e.what();
  }
  EXPECT_EQ(study::read_file(a2 + "/trials.csv"), before);
}
