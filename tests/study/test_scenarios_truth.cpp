// Every shipped scenario (scenarios/*.yaml, the list read from the directory so that a scenario
// added later is covered) run for a few trials: every parameter any method estimates must have a
// finite truth, a finite Cramér–Rao bound and a finite efficiency in summary.json. A method whose
// parameters have no truth family reports NaN truth and null statistics, and fails here by name.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/scenario/loader.hpp"

using namespace accelbench;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> shipped_scenarios() {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(fs::path(ACCELBENCH_SOURCE_DIR) / "scenarios"))
    if (e.path().extension() == ".yaml") v.push_back(e.path().stem().string());
  std::sort(v.begin(), v.end());
  return v;
}

bool finite_number(const nlohmann::ordered_json& j) {
  return j.is_number() && std::isfinite(j.get<double>());
}

class ShippedScenario : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST_P(ShippedScenario, EveryEstimatedParameterHasTruthBoundAndEfficiency) {
  const std::string name = GetParam();
  const auto sc =
      study::load_scenario((fs::path(ACCELBENCH_SOURCE_DIR) / "scenarios" / (name + ".yaml")).string());
  const fs::path out = fs::path(ACCELBENCH_BINARY_DIR) / "test_scratch" / "scenarios_truth" / name;
  fs::remove_all(out);
  study::RunOptions o;
  o.trials = 4;  // enough for a finite sd (efficiency) in every parameter; the values are not judged
  o.threads = 1;
  o.out_dir = out.string();
  o.plots = false;
  const auto r = study::run_study(sc, o);
  const auto& methods = r.summary["methods"];
  ASSERT_FALSE(methods.empty()) << name;
  for (const auto& [method, m] : methods.items()) {
    EXPECT_LT(m["failures"].get<int>(), m["trials"].get<int>())
        << name << ": " << method << " failed every trial";
    for (const auto& [param, p] : m["parameters"].items()) {
      EXPECT_TRUE(finite_number(p["truth_mean"]))
          << name << ": " << method << " " << param << " has no truth";
      EXPECT_TRUE(finite_number(p["crlb_sd"])) << name << ": " << method << " " << param << " has no bound";
      EXPECT_TRUE(finite_number(p["efficiency"]))
          << name << ": " << method << " " << param << " has no efficiency";
    }
  }
  fs::remove_all(out);
}

INSTANTIATE_TEST_SUITE_P(All, ShippedScenario, ::testing::ValuesIn(shipped_scenarios()),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });
