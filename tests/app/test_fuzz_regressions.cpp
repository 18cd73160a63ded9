// Replays the fuzz targets' committed seed corpora and crash inputs (tests/fuzz/corpus/<target>/,
// tests/fuzz/regressions/<target>/) through the same bodies the libFuzzer targets run, in every
// build (Release, ASan/UBSan). A body catches only accelbench::Error: any other exception
// fails the test here, and a crash or sanitizer report fails the test executable.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz/fuzz_bodies.hpp"
#include "fuzz/fuzz_writers_body.hpp"

namespace fs = std::filesystem;

namespace {

std::vector<fs::path> inputs_of(const std::string& target) {
  std::vector<fs::path> files;
  for (const char* kind : {"corpus", "regressions"}) {
    const fs::path dir = fs::path(ACCELBENCH_SOURCE_DIR) / "tests" / "fuzz" / kind / target;
    if (!fs::is_directory(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file() && e.path().extension() != ".md") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

template <class Body>
void replay(const std::string& target, Body body, std::size_t min_inputs) {
  const auto files = inputs_of(target);
  ASSERT_GE(files.size(), min_inputs) << "seed corpus of " << target << " is missing";
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    const std::string data = bytes_of(f);
    EXPECT_NO_THROW(body(reinterpret_cast<const std::uint8_t*>(data.data()), data.size()));
  }
}

}  // namespace

TEST(FuzzRegressions, Scenario) { replay("fuzz_scenario", accelbench::fuzz::scenario_one, 3); }
TEST(FuzzRegressions, Readers) { replay("fuzz_readers", accelbench::fuzz::readers_one, 3); }
TEST(FuzzRegressions, Expressions) { replay("fuzz_expressions", accelbench::fuzz::expressions_one, 3); }
TEST(FuzzRegressions, Writers) { replay("fuzz_writers", accelbench::fuzz::writers_one, 8); }
