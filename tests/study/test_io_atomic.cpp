// Atomic writes and the gnuplot helper.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "accelbench/model/types.hpp"
#include "accelbench/study/plot/plot.hpp"
#include "accelbench/study/sys/atomic_write.hpp"

namespace fs = std::filesystem;
using namespace accelbench;
using namespace accelbench::study;
using ::testing::HasSubstr;

namespace {
fs::path fresh_dir(const std::string& name) {
  const fs::path d =
      fs::path(ACCELBENCH_BINARY_DIR) / "test_out" / ("io_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
std::vector<std::string> names_in(const fs::path& d) {
  std::vector<std::string> n;
  for (const auto& e : fs::directory_iterator(d)) n.push_back(e.path().filename().string());
  std::sort(n.begin(), n.end());
  return n;
}
}  // namespace

TEST(AtomicWrite, WritesContentAndLeavesNoTemporary) {
  const fs::path d = fresh_dir("atomic");
  const std::string p = (d / "a.json").string();
  write_file_atomic(p, "first");
  EXPECT_EQ(read_file(p), "first");
  write_file_atomic(p, "second, longer");
  EXPECT_EQ(read_file(p), "second, longer");
  EXPECT_EQ(names_in(d), std::vector<std::string>{"a.json"});
}

TEST(AtomicWrite, TemporaryNeverHasTheFinalNameAndLivesBesideIt) {
  const std::string t = temp_path_for("/x/y/result.json");
  EXPECT_EQ(fs::path(t).parent_path(), fs::path("/x/y"));
  EXPECT_NE(fs::path(t).filename(), "result.json");
  EXPECT_EQ(fs::path(t).filename().string().front(), '.');  // hidden: never looks like a result
  EXPECT_NE(temp_path_for("/x/y/result.json"), t);          // unique per call
}

TEST(AtomicWrite, FailingWriteLeavesOldFileIntact) {
  // The temporary cannot be created: a file of someone else's already has the name the next
  // temporary will take (".<name>.tmp.<pid>.<n>", n counting up per call), so the O_EXCL open
  // fails, as root too (a read-only directory would not stop root). Caught when broken: writing
  // in place (old content lost), opening the temporary without O_EXCL (the stranger's file is
  // overwritten and renamed over the result), removing a temporary it did not create.
  const fs::path d = fresh_dir("atomic_fail");
  const std::string p = (d / "keep.csv").string();
  write_file_atomic(p, "old content");
  const std::string probe = temp_path_for(p);
  const std::size_t dot = probe.rfind('.');
  const std::string next = probe.substr(0, dot + 1) + std::to_string(std::stoul(probe.substr(dot + 1)) + 1);
  { std::ofstream(next) << "not ours"; }
  try {
    write_file_atomic(p, "new content");
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(p));
    EXPECT_THAT(e.what(), HasSubstr("File exists"));
  }
  EXPECT_EQ(read_file(p), "old content");
  EXPECT_EQ(read_file(next), "not ours");
  EXPECT_EQ(names_in(d), (std::vector<std::string>{fs::path(next).filename().string(), "keep.csv"}));
}

TEST(AtomicWrite, WriteFailingMidwayLeavesOldFileIntact) {
  // A file-size limit makes write() fail part way (EFBIG), as a full disk would; works as root.
  const fs::path d = fresh_dir("atomic_efbig");
  const std::string p = (d / "keep.json").string();
  write_file_atomic(p, "old content");
  struct rlimit old_limit;
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old_limit), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = old_limit;
  small.rlim_cur = 64;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  bool threw = false;
  try {
    write_file_atomic(p, std::string(10000, 'x'));
  } catch (const Error& e) {
    threw = true;
    EXPECT_THAT(e.what(), HasSubstr(p));
  }
  ::setrlimit(RLIMIT_FSIZE, &old_limit);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_TRUE(threw);
  EXPECT_EQ(read_file(p), "old content");
  EXPECT_EQ(names_in(d), std::vector<std::string>{"keep.json"});
}

TEST(AtomicWrite, ErrorsNameThePath) {
  const fs::path d = fresh_dir("atomic_err");
  try {
    write_file_atomic((d / "no_such_dir" / "f.txt").string(), "x");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("no_such_dir/f.txt"));
  }
  EXPECT_THROW(write_file_atomic(d.string(), "x"), Error);  // a directory
  EXPECT_THROW(read_file((d / "missing").string()), Error);
  write_file_atomic((d / "file").string(), "x");
  EXPECT_THROW(ensure_directory((d / "file").string()), Error);
  EXPECT_NO_THROW(ensure_directory((d / "a" / "b").string()));
  EXPECT_TRUE(fs::is_directory(d / "a" / "b"));
}

TEST(Plot, HistogramDensityIntegratesToOne) {
  plot::Histogram h;
  for (int i = 0; i < 1000; ++i) h.values.push_back(std::sin(i * 0.37) * 3.0);
  h.bins = 20;
  const plot::Bins b = plot::bin(h);
  ASSERT_EQ(b.edges.size(), 21u);
  double area = 0;
  for (std::size_t i = 0; i < b.heights.size(); ++i) area += b.heights[i] * (b.edges[i + 1] - b.edges[i]);
  EXPECT_NEAR(area, 1.0, 1e-12);
  h.density = false;
  double count = 0;
  for (double c : plot::bin(h).heights) count += c;
  EXPECT_EQ(count, 1000.0);
}

TEST(Plot, ReadingsFigureOfALongRecordKeepsEverySpikeInABoundedSize) {
  model::Readings r;
  const std::size_t n = 1'000'003;  // not a multiple of the bucket count
  r.sample_rate_hz = 1000;
  for (std::size_t k = 0; k < n; ++k) {
    r.t_ns.push_back(static_cast<std::int64_t>(k) * 1'000'000);
    r.y_mps2.push_back(Vec3(std::sin(k * 1e-4), 0.0, 9.8));
  }
  r.y_mps2[123'457](0) = 50.0;   // a spike up on x
  r.y_mps2[876'543](2) = -30.0;  // and one down on z
  const plot::Figure f = plot::readings_figure(r, "t", {});
  ASSERT_EQ(f.panels.size(), 3u);
  for (const auto& p : f.panels) {
    ASSERT_EQ(p.series.size(), 1u);
    EXPECT_LE(p.series[0].x.size(), plot::kMaxPlottedSamples);
    EXPECT_GE(p.series[0].x.size(), plot::kMaxPlottedSamples / 2);
    EXPECT_TRUE(std::is_sorted(p.series[0].x.begin(), p.series[0].x.end()));
  }
  const auto& x = f.panels[0].series[0];
  const auto& z = f.panels[2].series[0];
  EXPECT_EQ(*std::max_element(x.y.begin(), x.y.end()), 50.0);
  EXPECT_EQ(*std::min_element(z.y.begin(), z.y.end()), -30.0);
  const auto at = std::find(x.y.begin(), x.y.end(), 50.0) - x.y.begin();
  EXPECT_DOUBLE_EQ(x.x[static_cast<std::size_t>(at)], 123.457);  // at its own time
  // the sine's extremes are kept too (the envelope spans [-1, 1] apart from the spike)
  EXPECT_NEAR(*std::min_element(x.y.begin(), x.y.end()), -1.0, 1e-6);
  // a record up to the limit is drawn sample by sample
  r.t_ns.resize(1000);
  r.y_mps2.resize(1000);
  EXPECT_EQ(plot::readings_figure(r, "t", {}).panels[0].series[0].x.size(), 1000u);
}

TEST(Plot, RendersPngAndSvgOrSaysWhyNot) {
  const fs::path d = fresh_dir("plot");
  plot::Figure fig;
  fig.title = "two panels";
  for (int k = 0; k < 2; ++k) {
    plot::Panel& p = fig.panels.emplace_back();
    p.title = k ? "log" : "lin";
    p.logx = p.logy = k == 1;
    p.shades.push_back({2.0, 3.0});
    plot::Series s;
    s.title = "it's a series";
    for (int i = 1; i < 50; ++i) {
      s.x.push_back(i);
      s.y.push_back(1.0 / i);
    }
    p.series.push_back(s);
    if (k == 0) {
      plot::Histogram h;
      h.values = {1, 2, 2, 3, 3, 3};
      h.bins = 3;
      p.histograms.push_back(h);
    }
  }
  const plot::Result r = plot::render(fig, (d / "fig").string());
  EXPECT_TRUE(fs::exists(d / "fig.gp"));
  EXPECT_TRUE(fs::exists(d / "fig.dat"));
  if (!plot::gnuplot_available()) {
    EXPECT_FALSE(r.rendered);
    EXPECT_THAT(r.message, HasSubstr("gnuplot not found"));
    return;
  }
  ASSERT_TRUE(r.rendered) << r.message;
  EXPECT_GT(fs::file_size(d / "fig.png"), 1000u);
  EXPECT_GT(fs::file_size(d / "fig.svg"), 1000u);
  // only final names remain
  EXPECT_EQ(names_in(d), (std::vector<std::string>{"fig.dat", "fig.gp", "fig.png", "fig.svg"}));
}
