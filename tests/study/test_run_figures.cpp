// The figures of `run`: they render (PNG and SVG), and their data files hold the numbers
// plotted: the error counts of trials.csv per bin and the CRLB normal of summary.json.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "accelbench/calib/parameters.hpp"
#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/io/trials_csv.hpp"
#include "accelbench/study/plot/plot.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "accelbench/study/sys/atomic_write.hpp"
#include "accelbench/study/sys/quote.hpp"

using namespace accelbench;
namespace fs = std::filesystem;

namespace {

// The data blocks of a .dat file (blocks end with two blank lines), each a list of rows.
std::vector<std::vector<std::vector<double>>> blocks_of(const std::string& text) {
  std::vector<std::vector<std::vector<double>>> blocks(1);
  std::istringstream in(text);
  std::string line;
  int blank = 0;
  while (std::getline(in, line)) {
    if (line.empty()) {
      if (++blank == 2 && !blocks.back().empty()) blocks.emplace_back();
      continue;
    }
    blank = 0;
    std::istringstream fields(line);
    std::vector<double> row;
    std::string f;
    while (fields >> f) row.push_back(std::stod(f));
    blocks.back().push_back(row);
  }
  if (blocks.back().empty()) blocks.pop_back();
  return blocks;
}

}  // namespace

TEST(RunFigures, RenderAndHoldTheTrialsAndTheBound) {
  // 30 trials of the default scenario, known_pose. Per parameter group one figure, a panel per
  // parameter (summary order): a block of 40 bars (bin centre, count) over ±4·max(rmse, crlb_sd)
  // and a block of 201 points of n·w·N(x; 0, crlb_sd²). Recomputed here from trials.csv and
  // summary.json. Caught when broken: bins offset by one, a trial's error counted twice or its
  // sign flipped, the normal scaled by n instead of n·w, the figures written without rendering.
  if (!study::plot::gnuplot_available()) GTEST_SKIP() << "gnuplot is not installed";
  const auto sc =
      study::load_scenario(std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/seed_3d_dodecahedron.yaml");
  const fs::path d = fs::path(ACCELBENCH_BINARY_DIR) / "test_scratch" / "run_figures";
  fs::remove_all(d);
  study::RunOptions o;
  o.trials = 30;
  o.out_dir = d.string();
  o.plots = true;
  o.methods = {"known_pose"};
  const auto r = study::run_study(sc, o);
  ASSERT_TRUE(r.complete);
  const auto& params = r.summary["methods"]["known_pose"]["parameters"];
  std::map<std::string, std::vector<double>> errors;
  study::read_trials_csv((d / "trials.csv").string(), [&](const study::TrialResult& t) {
    for (const auto& m : t.methods)
      for (const auto& p : m.params) errors[p.name].push_back(p.error);
  });
  std::map<std::string, std::vector<std::string>> groups;
  std::vector<std::string> group_order;
  for (const auto& [p, _] : params.items()) {
    const std::string g = calib::parameter_group(p);
    if (!groups.count(g)) group_order.push_back(g);
    groups[g].push_back(p);
  }
  ASSERT_FALSE(group_order.empty());
  for (const auto& g : group_order) {
    const fs::path base = d / study::file_name_component("hist_known_pose_" + g);
    for (const char* ext : {".png", ".svg", ".gp", ".dat"})
      ASSERT_TRUE(fs::exists(base.string() + ext)) << base << ext;
    const std::string png = study::read_file(base.string() + ".png"),
                      svg = study::read_file(base.string() + ".svg");
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << base;
    EXPECT_GT(png.size(), 2000u) << base;
    EXPECT_NE(svg.find("<svg"), std::string::npos) << base;
    const auto blocks = blocks_of(study::read_file(base.string() + ".dat"));
    ASSERT_EQ(blocks.size(), 2 * groups[g].size()) << base;
    for (std::size_t k = 0; k < groups[g].size(); ++k) {
      const std::string& p = groups[g][k];
      const double rmse = params[p]["rmse"].get<double>(), crlb = params[p]["crlb_sd"].get<double>();
      const double half = 4 * std::max(rmse, crlb), w = 2 * half / 40;
      std::vector<double> expect(40, 0.0);
      double n = 0;
      for (double e : errors[p]) {
        ++n;
        const double u = (e + half) / (2 * half) * 40;
        if (u >= 0 && u < 40) ++expect[static_cast<std::size_t>(u)];
      }
      ASSERT_EQ(n, 30) << p;
      const auto& bars = blocks[2 * k];
      ASSERT_EQ(bars.size(), 40u) << p;
      for (std::size_t b = 0; b < 40; ++b) {
        // The .dat holds 10 significant digits: centres to 1e-9 of the range, counts exactly.
        EXPECT_NEAR(bars[b][0], -half + (static_cast<double>(b) + 0.5) * w, 1e-9 * half) << p << " bin " << b;
        EXPECT_EQ(bars[b][1], expect[b]) << p << " bin " << b;
      }
      const auto& pdf = blocks[2 * k + 1];
      ASSERT_EQ(pdf.size(), 201u) << p;
      EXPECT_NEAR(pdf[100][0], 0.0, 1e-9 * half);
      EXPECT_NEAR(pdf[100][1], n * w / (crlb * std::sqrt(2 * units::kPi)), 1e-9 * pdf[100][1]) << p;
      EXPECT_NEAR(pdf[0][1],
                  n * w * std::exp(-0.5 * half * half / (crlb * crlb)) / (crlb * std::sqrt(2 * units::kPi)),
                  1e-9 * pdf[100][1])
          << p;
    }
  }
  // The tilt figure of the first trial renders too.
  EXPECT_TRUE(fs::exists(d / "tilt.png"));
  EXPECT_TRUE(fs::exists(d / "tilt.svg"));
}
