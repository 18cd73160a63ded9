// Untrusted text never becomes code: every quoting layer of sys/quote.hpp and every writer that
// uses it, fed hostile strings (newlines, quotes, backslashes, $( ), backticks,
// system("touch CANARY"), ../, NUL, non-UTF-8) and checked by the real interpreter: gnuplot on
// the generated scripts, bash on comments and the Slurm scripts (with sbatch and scontrol
// stand-ins on PATH that log their arguments), yaml-cpp on the YAML. A command that ran would
// have created the canary file. The gnuplot tests skip only when gnuplot is not installed.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "accelbench/model/types.hpp"
#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/engine/registry.hpp"
#include "accelbench/study/io/calibration_report.hpp"
#include "accelbench/study/io/result.hpp"
#include "accelbench/study/io/trials_csv.hpp"
#include "accelbench/study/plot/plot.hpp"
#include "accelbench/study/scale/slurm.hpp"
#include "accelbench/study/scale/sweep.hpp"
#include "accelbench/study/scenario/draws.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "accelbench/study/sys/quote.hpp"
#include "accelbench/study/sys/subprocess.hpp"
#include "study/hostile.hpp"

namespace accelbench::study {
namespace {

namespace fs = std::filesystem;
using test::hostile_strings;
using test::ScratchDir;
using ::testing::HasSubstr;

std::string read_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

void write_text(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

std::string without_nul(std::string s) {
  s.erase(std::remove(s.begin(), s.end(), '\0'), s.end());
  return s;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

SubprocessResult run(const std::vector<std::string>& argv, const std::string& dir = "") {
  SubprocessOptions o;
  o.timeout_s = 60;
  o.working_dir = dir;
  return run_subprocess(argv, o);
}

#define SKIP_WITHOUT_GNUPLOT()    \
  if (!plot::gnuplot_available()) \
  GTEST_SKIP() << "gnuplot is not installed: the real interpreter cannot be run"

// ---- gnuplot string literals ------------------------------------------------------------------

TEST(GnuplotQuote, NeverARawLineEndAndSingleQuotedWhenPlain) {
  ScratchDir d("gq");
  std::vector<std::string> all = hostile_strings((d.path / "CANARY").string());
  for (const auto& s : test::random_byte_strings(500, 1)) all.push_back(s);
  for (const auto& s : all) {
    const std::string q = gnuplot_quote(s);
    EXPECT_EQ(q.find('\n'), std::string::npos) << printable(s);
    EXPECT_EQ(q.find('\r'), std::string::npos) << printable(s);
    EXPECT_EQ(q.find('\0'), std::string::npos) << printable(s);
    ASSERT_GE(q.size(), 2u);
    EXPECT_TRUE(q.front() == '\'' || q.front() == '"');
    // Inside double quotes gnuplot runs `...`: never a raw backtick there.
    if (q.front() == '"') {
      EXPECT_EQ(q.find('`'), std::string::npos) << printable(s);
    }
  }
  EXPECT_EQ(gnuplot_quote("a_x [m/s^2]"), "'a_x [m/s^2]'");  // the scripts the bench always wrote
  EXPECT_EQ(gnuplot_quote("it's"), "\"it's\"");
  EXPECT_EQ(gnuplot_quote("a`b"), "'a`b'");
  EXPECT_EQ(gnuplot_quote("a`b\n"), "\"a\\0140b\\n\"");
  EXPECT_EQ(gnuplot_quote(""), "''");
}

// gnuplot itself evaluates every literal: `print` writes back exactly the text (NUL dropped),
// and nothing it would run as a command (system(), `...`, a new line) ran.
TEST(GnuplotQuote, RealGnuplotPrintsBackExactlyTheText) {
  SKIP_WITHOUT_GNUPLOT();
  ScratchDir d("gq-real");
  const fs::path canary = d.path / "CANARY";
  std::vector<std::string> all = hostile_strings(canary.string());
  for (const auto& s : test::random_byte_strings(400, 2)) all.push_back(s);
  std::string script = "set print " + gnuplot_quote((d.path / "printed").string()) + "\n";
  std::string expected;
  for (const auto& s : all) {
    script += "print " + gnuplot_quote(s) + "\n";
    expected += without_nul(s) + "\n";
  }
  write_text(d.path / "t.gp", script);
  const auto r = run({"gnuplot", (d.path / "t.gp").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string printed = read_text(d.path / "printed");
  if (printed != expected) {  // name the first string that differs
    for (const auto& s : all) {
      write_text(d.path / "one.gp", "print " + gnuplot_quote(s) + "\n");
      const auto one = run({"gnuplot", (d.path / "one.gp").string()});
      EXPECT_EQ(one.err, without_nul(s) + "\n") << "text " << printable(s) << " literal " << gnuplot_quote(s);
    }
  }
  EXPECT_EQ(printed, expected);
  EXPECT_FALSE(fs::exists(canary)) << "a string ran a command in gnuplot";
}

// ---- enhanced text ----------------------------------------------------------------------------

// The title of an SVG figure shows the escaped text as it is: no superscript, subscript,
// phantom, grouping or font change took any of its characters away.
TEST(GnuplotEnhancedEscape, RealGnuplotShowsTheTextLiterally) {
  SKIP_WITHOUT_GNUPLOT();
  ScratchDir d("enh");
  const std::vector<std::string> texts = {"a^2 b_i c@d e&{f} g~h{i} j\\k \\101", "{/Symbol a} {/=40 big}",
                                          "_^@&~{}\\", "x_{1}^{2} @^{a}_{b}", "known_pose: bias"};
  EXPECT_EQ(gnuplot_enhanced_escape("a_b^c"), "a\\_b\\^c");
  for (std::size_t k = 0; k < texts.size(); ++k) {
    plot::Figure f;
    f.panels.emplace_back().title = gnuplot_enhanced_escape(texts[k]);
    f.panels.back().key = "off";
    f.panels.back().series.push_back({"", {0, 1}, {0, 1}, "lines", "", 1.0, ""});
    const auto base = (d.path / ("e" + std::to_string(k))).string();
    const auto r = plot::render(f, base);
    ASSERT_TRUE(r.rendered) << r.message;
    // The SVG's text with the tags taken out and gnuplot's XML escapes undone.
    std::string svg = read_text(base + ".svg"), text;
    for (std::size_t i = 0; i < svg.size(); ++i) {
      if (svg[i] == '<') {
        i = svg.find('>', i);
        continue;
      }
      text += svg[i];
    }
    for (const auto& [from, to] :
         std::vector<std::pair<std::string, std::string>>{{"&lt;", "<"}, {"&gt;", ">"}})
      for (std::size_t p; (p = text.find(from)) != std::string::npos;) text.replace(p, from.size(), to);
    EXPECT_THAT(text, HasSubstr(texts[k])) << "title " << texts[k];
  }
}

// ---- the plot writer ----------------------------------------------------------------------------

plot::Figure figure_with(const std::string& text) {
  plot::Figure f;
  f.title = text;
  for (int k = 0; k < 2; ++k) {
    auto& p = f.panels.emplace_back();
    p.title = text;
    p.xlabel = text;
    p.ylabel = text;
    p.shades.push_back({0.0, 1.0});
    plot::Histogram h;
    h.title = text;
    h.values = {0.1, 0.2, 0.2, 0.3};
    p.histograms.push_back(h);
    plot::Series s;
    s.title = text;
    s.x = {0, 1, 2};
    s.y = {1, 2, 3};
    p.series.push_back(s);
  }
  return f;
}

// Every title, label, series and histogram name and the file names inside the script: the
// script has the lines of a harmless figure's, gnuplot renders it, and nothing ran.
TEST(PlotRender, HostileTextAndFileNamesAreOnlyEverStrings) {
  ScratchDir d("plot");
  const fs::path canary = d.path / "CANARY";
  const auto benign = plot::gnuplot_script(figure_with("x"), "x").gp;
  for (const auto& text : hostile_strings(canary.string())) {
    for (const std::string& t : {text, gnuplot_enhanced_escape(text)}) {
      const auto gp = plot::gnuplot_script(figure_with(t), "x").gp;
      EXPECT_EQ(lines_of(gp).size(), lines_of(benign).size()) << printable(t);
    }
  }
  SKIP_WITHOUT_GNUPLOT();
  int k = 0;
  for (const auto& text : hostile_strings(canary.string())) {
    // A file name of the same bytes where a file system allows it (no '/', no NUL, not . or ..).
    std::string stem = "f" + std::to_string(k++) + text;
    std::replace(stem.begin(), stem.end(), '/', '_');
    stem = without_nul(stem);
    const fs::path dir = d.path / ("d" + std::to_string(k));
    fs::create_directories(dir);
    const auto r = plot::render(figure_with(text), (dir / stem).string());
    EXPECT_TRUE(r.rendered) << printable(text) << ": " << r.message;
    EXPECT_TRUE(fs::exists(dir / (stem + ".svg"))) << printable(text);
    EXPECT_FALSE(fs::exists(canary)) << "a figure text ran a command: " << printable(text);
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string n = e.path().filename().string();
      EXPECT_TRUE(n == stem + ".dat" || n == stem + ".gp" || n == stem + ".png" || n == stem + ".svg") << n;
    }
  }
}

TEST(PlotRender, StylesAndKeysArePlainWordsOnly) {
  plot::Figure f = figure_with("x");
  f.panels[0].series[0].style = "lines; system('true')";
  EXPECT_THROW(plot::gnuplot_script(f, "x"), Error);
  f = figure_with("x");
  f.panels[0].key = "top\nsystem('true')";
  EXPECT_THROW(plot::gnuplot_script(f, "x"), Error);
  f = figure_with("x");
  f.panels[0].series[0].dash = "'-'";
  EXPECT_NO_THROW(plot::gnuplot_script(f, "x"));
}

// A study's figures with an estimator named by hostile text: every file stays in the output
// directory under a safe name, the figures render, nothing ran.
class NamedEstimator final : public Estimator {
 public:
  explicit NamedEstimator(std::string n) : name_(std::move(n)) {}
  std::string name() const override { return name_; }
  calib::Estimate estimate(const calib::CalibInput&) const override {
    calib::Estimate e;
    e.method = name_;
    e.names = {"b0", "b1", "b2"};
    e.values = Eigen::Vector3d(0.01, -0.02, 0.03);
    e.covariance = Eigen::Matrix3d::Identity() * 1e-4;
    return e;
  }

 private:
  std::string name_;
};

TEST(StudyPlots, MethodNamedByHostileTextWritesOnlyInsideTheOutputDirectory) {
  SKIP_WITHOUT_GNUPLOT();
  ScratchDir d("study-plots");
  const fs::path canary = d.path / "CANARY";
  const std::string name = "../../evil'\"\n`touch " + canary.string() + "`$(touch " + canary.string() + ")\\";
  Registry reg;
  reg.add(std::make_shared<NamedEstimator>(name));
  const Scenario sc = load_scenario(std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/six_position.yaml");
  RunOptions o;
  o.trials = 3;
  o.methods = {"known_pose", name};
  o.registry = &reg;
  o.out_dir = (d.path / "a" / "b" / "out").string();
  const auto r = run_study(sc, o);
  ASSERT_TRUE(r.complete);
  EXPECT_FALSE(fs::exists(canary));
  bool hist = false;
  for (const auto& p : r.plots) {
    EXPECT_EQ(fs::path(p).parent_path(), fs::path(o.out_dir)) << p;
    const std::string n = fs::path(p).filename().string();
    for (char c : n) EXPECT_EQ(std::string("'\"\n`$\\/").find(c), std::string::npos) << n;
    hist = hist || (n.rfind("hist_", 0) == 0 && n.find("evil") != std::string::npos);
  }
  EXPECT_TRUE(hist) << "no histogram figure of the hostile method";
  // Nothing outside out_dir: the only entries on the way are the directories themselves.
  for (const auto& e : fs::recursive_directory_iterator(d.path)) {
    const auto rel = fs::relative(e.path(), d.path).string();
    EXPECT_TRUE(rel == "a" || rel == "a/b" || rel.rfind("a/b/out", 0) == 0) << rel;
  }
}

// ---- CSV -------------------------------------------------------------------------------------

// A CSV row split as a spreadsheet or Python's csv module splits it (RFC 4180 quotes).
std::vector<std::string> rfc4180_fields(const std::string& line) {
  std::vector<std::string> out(1);
  bool inq = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (inq && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      out.back() += '"';
      ++i;
    } else if (c == '"') {
      inq = !inq;
    } else if (c == ',' && !inq) {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

TEST(CsvField, OneFieldNoFormulaAndReadsBack) {
  for (const std::string& t : hostile_strings("/nonexistent/CANARY")) {
    const std::string f = csv_field(t);
    EXPECT_EQ(f.find_first_of("\r\n"), std::string::npos) << printable(t);
    const auto fields = rfc4180_fields("x," + f + ",y");
    ASSERT_EQ(fields.size(), 3u) << printable(t) << " -> " << printable(f);
    // What a spreadsheet sees never starts a formula.
    if (!fields[1].empty()) {
      EXPECT_EQ(std::string("=+-@\t\r").find(fields[1][0]), std::string::npos) << printable(t);
    }
    if (t.find_first_of("\r\n") == std::string::npos) {
      EXPECT_EQ(csv_text(fields[1]), t) << printable(t);
    }
  }
  EXPECT_EQ(csv_field("=HYPERLINK(\"http://x\")"), "\"'=HYPERLINK(\"\"http://x\"\")\"");
  EXPECT_EQ(csv_field("+1"), "'+1");
  EXPECT_EQ(csv_field("'quoted"), "''quoted");
  EXPECT_EQ(csv_text("''quoted"), "'quoted");
  EXPECT_EQ(csv_field("known_pose"), "known_pose");
}

TEST(CsvField, TrialsCsvNamesAndReasonsReadBackThroughTheReader) {
  ScratchDir d("csv-trials");
  const std::vector<std::string> names = {"=cmd|' /C calc'!A0", "-2+3", "@SUM(A1)", "'lead", "a,b", "q\"q"};
  TrialResult t;
  t.trial = 0;
  for (const auto& n : names) {
    MethodResult ok;
    ok.method = n;
    ok.ok = true;
    ParamResult p;
    p.name = n;
    p.estimate = 1.5;
    ok.params.push_back(p);
    t.methods.push_back(ok);
    MethodResult failed;
    failed.method = n + "!";
    failed.reason = n;
    t.methods.push_back(failed);
  }
  const fs::path path = d.path / "trials.csv";
  {
    std::ofstream out(path);
    out << kTrialsCsvHeader << "\n" << format_trial_rows(t);
  }
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    const auto f = rfc4180_fields(line);
    ASSERT_EQ(f.size(), 11u) << line;
    for (std::size_t i : {1u, 2u, 10u})
      if (!f[i].empty()) {
        EXPECT_EQ(std::string("=+-@").find(f[i][0]), std::string::npos) << line;
      }
  }
  std::vector<TrialResult> back;
  read_trials_csv(path.string(), [&](const TrialResult& r) { back.push_back(r); });
  ASSERT_EQ(back.size(), 1u);
  ASSERT_EQ(back[0].methods.size(), t.methods.size());
  for (std::size_t i = 0; i < t.methods.size(); ++i) {
    EXPECT_EQ(back[0].methods[i].method, t.methods[i].method);
    EXPECT_EQ(back[0].methods[i].reason, t.methods[i].reason);
    if (t.methods[i].ok) {
      EXPECT_EQ(back[0].methods[i].params.at(0).name, t.methods[i].params[0].name);
    }
  }
}

TEST(CsvField, SweepCsvKeepsAHostileMethodNameInOneField) {
  ScratchDir d("csv-sweep");
  const std::string name = "=1+1,\"x\"\nnext";
  Registry reg;
  reg.add(std::make_shared<NamedEstimator>(name));
  SweepOptions o;
  o.scenario_path = std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/six_position.yaml";
  o.axes = {parse_vary("sensor.noise.noise_density_ug_rthz=250:500:2")};
  o.trials = 2;
  o.methods = {"known_pose", name};
  o.registry = &reg;
  o.out_dir = (d.path / "out").string();
  const auto r = run_sweep(o);
  ASSERT_TRUE(r.complete);
  std::ifstream in(r.csv_path);
  std::string line;
  std::getline(in, line);
  const std::size_t width = rfc4180_fields(line).size();
  int hostile_rows = 0;
  while (std::getline(in, line)) {
    const auto f = rfc4180_fields(line);
    ASSERT_EQ(f.size(), width) << line;
    if (f[2] != "known_pose" && f[2] != "noise") {
      EXPECT_EQ(f[2], "'=1+1,\"x\" next") << line;
      ++hostile_rows;
    }
  }
  EXPECT_EQ(hostile_rows, 2 * 3);  // two points, three parameters
}

TEST(SummaryTable, NamesAndReasonsReachTheTerminalWithoutControlBytes) {
  const std::string esc = "\x1b]0;title\x07\x1b[2J\r";
  nlohmann::ordered_json s;
  s["scenario_name"] = "scen" + esc;
  s["seed"] = 1;
  s["trials"] = 2;
  s["complete"] = true;
  nlohmann::ordered_json m;
  m["trials"] = 2;
  m["failures"] = 1;
  m["failure_reasons"] = {{"why" + esc, 1}};
  m["failure_examples"] = {{"why" + esc, "example" + esc}};
  m["parameters"] = {{"b0" + esc, {{"rmse", 1.0}}}};
  s["methods"] = {{"meth" + esc, m}};
  const std::string table = format_summary_table(s);
  for (char c : table)
    EXPECT_FALSE(static_cast<unsigned char>(c) < 0x20 && c != '\n') << "control byte " << int(c);
  EXPECT_THAT(table, HasSubstr("meth\\x1B]0;title\\x07\\x1B[2J\\r"));
  EXPECT_THAT(table, HasSubstr("scen\\x1B"));
}

// ---- YAML ------------------------------------------------------------------------------------

TEST(YamlScalar, YamlCppReadsBackExactlyTheText) {
  ScratchDir d("yaml");
  std::vector<std::string> all;
  for (const auto& s : hostile_strings((d.path / "CANARY").string()))
    if (test::valid_utf8(s)) all.push_back(s);
  for (const auto& s : test::random_utf8_strings(2000, 3)) all.push_back(s);
  for (const auto& s : test::random_byte_strings(500, 4))
    if (test::valid_utf8(s)) all.push_back(s);
  for (const auto& s : all) {
    const std::string y = yaml_scalar(s);
    EXPECT_EQ(y.find('\n'), std::string::npos) << printable(s);
    for (const std::string& doc : std::vector<std::string>{"k: " + y + "\n", "- " + y + "\n- end\n",
                                                           "[" + y + ", end]\n", "{k: " + y + "}\n"}) {
      try {
        const YAML::Node n = YAML::Load(doc);
        const YAML::Node v = n.IsMap() ? n["k"] : n[0];
        EXPECT_EQ(v.as<std::string>(), s) << "text " << printable(s) << " scalar " << printable(y);
        EXPECT_TRUE(v.IsScalar());
      } catch (const YAML::Exception& ex) {
        ADD_FAILURE() << "text " << printable(s) << " scalar " << printable(y) << ": " << ex.what();
      }
    }
  }
  EXPECT_EQ(yaml_scalar("seed_3d_dodecahedron"), "seed_3d_dodecahedron");  // the files the bench always wrote
  EXPECT_EQ(yaml_scalar("true"), "\"true\"");
  EXPECT_EQ(yaml_scalar("a: b"), "\"a: b\"");
}

TEST(YamlScalar, TextThatIsNotUtf8IsRefusedNamingTheByte) {
  for (const std::string bad : {"bad\xff", "\xc0\xaf", "\xed\xa0\x80", "trunc\xe2\x82", "\x80"}) {
    try {
      yaml_scalar(bad);
      ADD_FAILURE() << "accepted " << printable(bad);
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("not valid UTF-8")) << e.what();
      EXPECT_THAT(e.what(), HasSubstr("offset")) << e.what();
    }
  }
}

// injected.yaml of a scenario named by hostile text: the same keys and lines as a harmless
// one, and the name reads back (by yaml-cpp and by read_injected_yaml) as it was.
TEST(InjectedYaml, ScenarioNameReadsBackAndAddsNoKey) {
  ScratchDir d("injected");
  Scenario sc = load_scenario(std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/six_position.yaml");
  const model::SensorParams p = sensor_for_trial(sc, 0);
  const std::string benign = injected_yaml(sc, p, Vec3::Zero(), 0);
  std::set<std::string> benign_keys;
  for (const auto& kv : YAML::Load(benign)) benign_keys.insert(kv.first.as<std::string>());
  for (const auto& name : hostile_strings((d.path / "CANARY").string())) {
    sc.name = name;
    if (!test::valid_utf8(name)) {
      try {
        injected_yaml(sc, p, Vec3::Zero(), 0);
        ADD_FAILURE() << "accepted a name that is not UTF-8: " << printable(name);
      } catch (const Error& e) {
        EXPECT_THAT(e.what(), HasSubstr("scenario's name")) << e.what();
      }
      continue;
    }
    const std::string y = injected_yaml(sc, p, Vec3::Zero(), 0);
    EXPECT_EQ(lines_of(y).size(), lines_of(benign).size()) << printable(name);
    std::set<std::string> keys;
    const YAML::Node n = YAML::Load(y);
    for (const auto& kv : n) keys.insert(kv.first.as<std::string>());
    EXPECT_EQ(keys, benign_keys) << printable(name);
    EXPECT_EQ(n["scenario"].as<std::string>(), name);
    write_text(d.path / "injected.yaml", y);
    EXPECT_EQ(read_injected_yaml((d.path / "injected.yaml").string()).scenario, name);
  }
}

TEST(KalibrYaml, MethodInTheCommentAddsNoLineAndNoKey) {
  calib::Estimate e;
  const auto& names = model::linear_names();
  e.names.assign(names.begin(), names.end());
  model::LinearCalibration c;
  c.M = Mat3::Identity();
  c.b_mps2 = Vec3(0.1, 0.2, 0.3);
  e.values = model::to_vector(c);
  e.covariance = Eigen::MatrixXd::Identity(12, 12) * 1e-6;
  e.linear = c;
  e.method = "known_pose";
  const std::string benign = kalibr_imu_yaml(e, 100.0);
  for (const auto& m : hostile_strings("/nonexistent/CANARY")) {
    e.method = m;
    const std::string y = kalibr_imu_yaml(e, 100.0);
    EXPECT_EQ(lines_of(y).size(), lines_of(benign).size()) << printable(m);
    const YAML::Node n = YAML::Load(y);
    EXPECT_EQ(n.size(), 1u) << printable(m);
    EXPECT_EQ(n["imu0"]["model"].as<std::string>(), "scale-misalignment") << printable(m);
    EXPECT_TRUE(test::valid_utf8(lines_of(y).front())) << printable(m);
  }
}

// ---- comments ---------------------------------------------------------------------------------

// gnuplot, bash and yaml-cpp all see the whole comment as a comment: the next line runs, and
// only it.
TEST(CommentText, EveryInterpreterIgnoresTheWholeComment) {
  ScratchDir d("comment");
  const fs::path canary = d.path / "CANARY";
  for (const auto& s : hostile_strings(canary.string())) {
    const std::string c = comment_text(s);
    EXPECT_TRUE(test::valid_utf8(c)) << printable(s);
    for (char ch : c) EXPECT_FALSE(static_cast<unsigned char>(ch) < 0x20 || ch == 0x7F) << printable(s);
    EXPECT_TRUE(c.empty() || c.back() != '\\') << printable(s);
    write_text(d.path / "c.sh", "# " + c + "\necho after\n");
    const auto b = run({"bash", (d.path / "c.sh").string()});
    EXPECT_EQ(b.out, "after\n") << printable(s);
    const YAML::Node y = YAML::Load("# " + c + "\nk: v\n");
    EXPECT_EQ(y.size(), 1u) << printable(s);
    EXPECT_EQ(y["k"].as<std::string>(), "v");
  }
  EXPECT_EQ(comment_text("seed_3d_dodecahedron: readings, trial 4"),
            "seed_3d_dodecahedron: readings, trial 4");
  SKIP_WITHOUT_GNUPLOT();
  std::string script;
  for (const auto& s : hostile_strings(canary.string()))
    script += "# " + comment_text(s) + "\nprint 'after'\n";
  write_text(d.path / "c.gp", script);
  const auto g = run({"gnuplot", (d.path / "c.gp").string()});
  std::string expected;
  for (std::size_t k = 0; k < hostile_strings("").size(); ++k) expected += "after\n";
  EXPECT_EQ(g.err, expected);
  EXPECT_FALSE(fs::exists(canary));
}

// ---- file names -------------------------------------------------------------------------------

TEST(FileNameComponent, SafeSetNeverDotsAndDistinct) {
  ScratchDir d("fname");
  std::vector<std::string> all = hostile_strings((d.path / "CANARY").string());
  for (const auto& s : test::random_byte_strings(3000, 5)) all.push_back(s);
  all.push_back(std::string(300, 'a'));
  all.push_back(std::string(300, 'a') + "b");
  all.push_back("name-0123abcd");           // looks like a hashed one: hashed too
  std::map<std::string, std::string> seen;  // component -> text
  for (const auto& s : all) {
    const std::string c = file_name_component(s);
    EXPECT_FALSE(c.empty());
    EXPECT_NE(c, ".");
    EXPECT_NE(c, "..");
    EXPECT_LE(c.size(), 120u);
    EXPECT_NE(c.front(), '.') << printable(s);
    EXPECT_NE(c.front(), '-') << printable(s);
    for (char ch : c)
      EXPECT_TRUE(std::isalnum(static_cast<unsigned char>(ch)) || ch == '.' || ch == '_' || ch == '-')
          << printable(c);
    const auto [it, fresh] = seen.emplace(c, s);
    if (!fresh) {
      EXPECT_EQ(it->second, s) << "two texts, one file name " << c;
    }
    // It names a file directly inside the directory.
    const fs::path p = d.path / c;
    EXPECT_EQ(p.parent_path(), d.path);
    write_text(p, "x");
    EXPECT_TRUE(fs::is_regular_file(p)) << c;
  }
  for (const std::string same : {"known_pose", "hist_known_pose_scale", "seed_3d_dodecahedron", "a.b-c_1"})
    EXPECT_EQ(file_name_component(same), same);
  EXPECT_NE(file_name_component("name-0123abcd"), "name-0123abcd");
  EXPECT_NE(file_name_component("a/b"), file_name_component("a_b"));
  EXPECT_NE(file_name_component("a:b"), file_name_component("a/b"));
  EXPECT_EQ(result_file_name("known_pose"), "known_pose.json");
  EXPECT_EQ(result_file_name("../x").find('/'), std::string::npos);
  EXPECT_EQ(kalibr_file_name("../x").find('/'), std::string::npos);
}

// ---- command words ----------------------------------------------------------------------------

TEST(SplitCommandWords, QuotesAndBackslashesAndNothingElse) {
  using V = std::vector<std::string>;
  EXPECT_EQ(split_command_words("sh  path/to/script.sh {out}"), (V{"sh", "path/to/script.sh", "{out}"}));
  EXPECT_EQ(split_command_words("a 'b c' \"d e\" f\\ g '' \"\""), (V{"a", "b c", "d e", "f g", "", ""}));
  EXPECT_EQ(split_command_words("'it'\\''s' \"q\\\"\\\\\\n\""), (V{"it's", "q\"\\\\n"}));
  EXPECT_EQ(split_command_words("'$(x) `y` ; | & < > ( )'"), (V{"$(x) `y` ; | & < > ( )"}));
  EXPECT_EQ(split_command_words("--result={out} *.csv ~/x"), (V{"--result={out}", "*.csv", "~/x"}));
  EXPECT_EQ(split_command_words(" \t\n"), V{});
  for (const std::string& bad :
       std::vector<std::string>{"a 'b", "a \"b", "a\\", "a; b", "a | b", "a && b", "a > f", "$(x)", "`x`",
                                "a $HOME", "\"$x\"", "\"`x`\"", "(a)", std::string("a\0b", 3)})
    EXPECT_THROW(split_command_words(bad), Error) << printable(bad);
  try {
    split_command_words("prog {out} > log");
    ADD_FAILURE() << "a redirection was split into words";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("shell syntax"));
    EXPECT_THAT(e.what(), HasSubstr("offset 11"));
  }
}

// shell_quote then split_command_words gives the words back, whatever they hold: the splitter
// reads the shell's single-quote syntax exactly.
TEST(SplitCommandWords, ReadsBackShellQuotedWords) {
  std::vector<std::string> words;
  for (const auto& s : test::random_byte_strings(300, 6)) words.push_back(without_nul(s));
  for (const auto& s : hostile_strings("/nonexistent/CANARY")) words.push_back(without_nul(s));
  std::string line;
  for (const auto& w : words) line += shell_quote(w) + " ";
  EXPECT_EQ(split_command_words(line), words);
}

// ---- Slurm scripts ----------------------------------------------------------------------------

struct Stubs {
  fs::path dir, log;
  explicit Stubs(const fs::path& where) : dir(where / "bin"), log(where / "calls.log") {
    fs::create_directories(dir);
    for (const char* name : {"sbatch", "scontrol"}) {
      const auto p = dir / name;
      write_text(p, std::string("#!/bin/bash\n{ printf '%s' ") + name +
                        "; printf ' [%s]' \"$@\"; echo; } >> " + shell_quote(log.string()) + "\n" +
                        (std::string(name) == "sbatch"
                             ? "echo \"$((500 + $(wc -l < " + shell_quote(log.string()) + ")));cl\"\n"
                             : "echo \"JobId=$3 JobState=COMPLETED ExitCode=0:0\"\n"));
      fs::permissions(p, fs::perms::owner_all);
    }
  }
};

// What sbatch reads: the shebang, then comments and #SBATCH lines only, up to the last #SBATCH.
void expect_directives_first(const std::string& script, const std::string& which) {
  const auto lines = lines_of(script);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0], "#!/bin/bash") << which;
  std::size_t last = 0;
  for (std::size_t i = 0; i < lines.size(); ++i)
    if (lines[i].rfind("#SBATCH ", 0) == 0) last = i;
  EXPECT_GT(last, 0u) << which;
  for (std::size_t i = 1; i <= last; ++i)
    EXPECT_EQ(lines[i].front(), '#') << which << " line " << i << ": " << lines[i];
}

TEST(SlurmScripts, HostilePathsAndOverridesRunOnlyTheIntendedCommands) {
  ScratchDir d("slurm-hostile");
  const fs::path canary = d.path / "CANARY";
  const std::string nasty = "we'ird \"q\" $(touch " + canary.string() + ") `touch " + canary.string() +
                            "` ;|&*? \\ #x system(\"touch " + canary.string() + "\")";
  const fs::path bin_dir = d.path / nasty;
  fs::create_directories(bin_dir);
  const fs::path record = d.path / "args";
  SlurmStudy s;
  s.accelbench_exe = (bin_dir / "fake accelbench").string();
  write_text(s.accelbench_exe,
             "#!/bin/bash\nprintf '%s\\n' \"$@\" >> " + shell_quote(record.string()) + "\n");
  fs::permissions(s.accelbench_exe, fs::perms::owner_all);
  s.scenario_path = (bin_dir / ("scenario " + nasty + ".yaml")).string();
  s.out_dir = (d.path / "study").string();
  s.shards = 2;
  s.set_overrides = {"name=" + nasty, "description='$(touch " + canary.string() + ")'"};
  s.allow_external = true;
  const auto layout = write_slurm_scripts(s);
  for (const auto& script : {layout.array_script, layout.merge_script, layout.submit_script}) {
    const auto n = run({"bash", "-n", script});
    EXPECT_EQ(n.exit_code, 0) << script << ": " << n.err;
  }
  expect_directives_first(read_text(layout.array_script), "array.sbatch");
  expect_directives_first(read_text(layout.merge_script), "merge.sbatch");

  const auto a = run({"env", "SLURM_ARRAY_TASK_ID=2", "SLURM_ARRAY_TASK_MIN=1", "SLURM_ARRAY_TASK_COUNT=2",
                      "bash", layout.array_script});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(read_text(record), "run\n" + s.scenario_path +
                                   "\n--shard\nslurm\n--threads\n1\n--no-plots\n--allow-external\n--set\n" +
                                   s.set_overrides[0] + "\n--set\n" + s.set_overrides[1] + "\n--out\n" +
                                   layout.shard_dir(2) + "\n");
  fs::remove(record);
  const auto m = run({"bash", layout.merge_script});
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_EQ(read_text(record),
            "merge\n" + layout.shard_dir(1) + "\n" + layout.shard_dir(2) + "\n--out\n" + s.out_dir + "\n");

  // submit.sh and the library's own submission, with sbatch and scontrol stand-ins on PATH.
  Stubs stubs(d.path);
  const std::string path = stubs.dir.string() + ":" + std::getenv("PATH");
  const auto sub = run({"env", "PATH=" + path, "bash", layout.submit_script});
  ASSERT_EQ(sub.exit_code, 0) << sub.err;
  EXPECT_EQ(sub.out, "array job 501\nmerge job 502\n");
  EXPECT_EQ(read_text(stubs.log), "sbatch [--parsable] [" + layout.array_script +
                                      "]\nsbatch [--parsable] [--dependency=afterok:501] [" +
                                      layout.merge_script + "]\n");
  fs::remove(stubs.log);
  const auto jobs = submit_slurm(layout, (stubs.dir / "sbatch").string());
  (void)wait_slurm(jobs, layout, 10.0, 0.01, (stubs.dir / "scontrol").string());
  const auto calls = lines_of(read_text(stubs.log));
  ASSERT_GE(calls.size(), 4u);
  EXPECT_EQ(calls[0], "sbatch [--parsable] [" + layout.array_script + "]");
  EXPECT_EQ(calls[1], "sbatch [--parsable] [--dependency=afterok:501] [" + layout.merge_script + "]");
  for (std::size_t i = 2; i < calls.size(); ++i)
    EXPECT_THAT(calls[i], ::testing::MatchesRegex("scontrol \\[show\\] \\[job\\] \\[50[12]\\] \\[-o\\]"));
  EXPECT_FALSE(fs::exists(canary)) << "a path or override ran a command";
}

TEST(SlurmScripts, AControlCharacterInAnyValueIsRefusedNamingTheValue) {
  const auto base = [] {
    SlurmStudy s;
    s.accelbench_exe = "/opt/accelbench";
    s.scenario_path = "/data/s.yaml";
    s.out_dir = "/scratch/study";
    s.shards = 2;
    return s;
  };
  const std::vector<std::pair<std::string, std::function<void(SlurmStudy&)>>> fields = {
      {"--accelbench", [](SlurmStudy& s) { s.accelbench_exe = "/opt/x\nsystem"; }},
      {"the scenario path", [](SlurmStudy& s) { s.scenario_path = "/data/s\n#SBATCH --wrap=x.yaml"; }},
      {"--out", [](SlurmStudy& s) { s.out_dir = "/scratch/x\ny"; }},
      {"--set", [](SlurmStudy& s) { s.set_overrides = {"name=a\rb"}; }},
      {"--partition", [](SlurmStudy& s) { s.partition = "p\x01"; }},
      {"job name", [](SlurmStudy& s) { s.job_name = "j\x7f"; }}};
  for (const auto& [field, set] : fields) {
    SlurmStudy s = base();
    set(s);
    try {
      validate(s);
      ADD_FAILURE() << field << " accepted";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("slurm: " + field + " '")) << e.what();
      EXPECT_THAT(e.what(), HasSubstr("control character")) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "the message shows the value escaped";
    }
  }
}

}  // namespace
}  // namespace accelbench::study
