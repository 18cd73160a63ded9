// The real-data corpus (tests/support/real_corpus.hpp) through the built CLI with default options:
// each class is written with its truth, `calibrate --data F --out D` (plus --units where the
// file is in g or counts) calibrates it, and every parameter of the primary result is within
// 3 standard errors of the truth (scaled by √(χ²/dof) where the misfit is significant), and no
// output says "undetermined".
//
// Which result is primary: calibration.json's `primary` (a method name, or the method entry
// marked `primary: true`); a default run that names none, or exits non-zero, fails. The
// standard errors compared are the ones the result quotes (the scaled covariance's where its
// fit_quality says the misfit is significant, checked against χ² and dof here).
//
// The comparison is frame-invariant: orientation-free methods fix the frame (U upper
// triangular), so the gains (row norms of M), the angles between the axes and the bias are
// compared, as model::intrinsic_of gives them for the truth (docs/calibration.md §3).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "app/cli_harness.hpp"
#include "support/real_corpus.hpp"

namespace fs = std::filesystem;
using namespace accelbench;
using nlohmann::json;

namespace {

constexpr double kMisfitP = 1e-3;  // docs/calibration.md §6: a significant misfit scales the SE
constexpr double kSeLimit = 3.0;

fs::path case_dir(const std::string& name) {
  const fs::path d =
      fs::path(ACCELBENCH_BINARY_DIR) / "test_out" / ("corpus_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

json read_json(const fs::path& p) { return json::parse(harness::slurp(p)); }

/// P(χ²(k) ≥ x) by Wilson–Hilferty (as calib/ takes χ² quantiles), enough to tell p < 1e-3.
double chi2_upper_p(double x, double k) {
  if (k <= 0) return 1.0;
  const double h = 2.0 / (9.0 * k), z = (std::cbrt(x / k) - (1 - h)) / std::sqrt(h);
  return 0.5 * std::erfc(z / std::sqrt(2.0));
}

/// The primary method named by calibration.json, if it names one.
std::optional<std::string> primary_of(const json& summary) {
  if (summary.contains("primary") && summary["primary"].is_string())
    return summary["primary"].get<std::string>();
  if (summary.contains("methods"))
    for (const json& m : summary["methods"])
      if (m.value("primary", false)) return m.value("method", std::string());
  return std::nullopt;
}

struct Calibrated {
  std::string method;
  json result;
  std::string output;  ///< everything calibrate printed (both runs where there were two)
};

std::vector<std::string> calibrate_argv(const fs::path& data, const corpus::CaseTruth& t, const fs::path& out,
                                        const std::vector<std::string>& extra) {
  std::vector<std::string> a = {ACCELBENCH_EXE, "calibrate", "--data", data.string()};
  a.insert(a.end(), extra.begin(), extra.end());
  if (!t.units_option.empty()) {
    a.push_back(t.units_option.substr(0, t.units_option.find(' ')));
    a.push_back(t.units_option.substr(t.units_option.find(' ') + 1));
  }
  a.push_back("--out");
  a.push_back(out.string());
  return a;
}

Calibrated calibrate(const fs::path& data, const corpus::CaseTruth& t, const fs::path& dir,
                     const std::vector<std::string>& extra) {
  Calibrated c;
  const fs::path out = dir / "default";
  const harness::Proc r = harness::run(calibrate_argv(data, t, out, extra), dir);
  c.output = r.out;
  const fs::path summary_file = out / "calibration.json";
  const json summary = fs::exists(summary_file) ? read_json(summary_file) : json::object();
  EXPECT_EQ(r.code, 0) << r.out;
  const auto p = primary_of(summary);
  if (!p) {
    ADD_FAILURE() << "calibration.json names no primary result\n" << r.out;
    return c;
  }
  c.method = *p;
  c.result = read_json(out / (c.method + ".json"));
  return c;
}

/// The truth of a parameter name of the result (intrinsic names, or M/b of a known-pose fit).
std::optional<double> truth_of(const std::string& name, const corpus::CaseTruth& t) {
  const model::Intrinsic& in = t.intrinsic;
  if (name.size() == 5 && name.rfind("gain", 0) == 0) return in.gain(name[4] - '0');
  if (name.size() == 2 && name[0] == 'b') return in.bias_mps2(name[1] - '0');
  if (name == "angle_xy") return in.angle_xy_rad;
  if (name == "angle_xz") return in.angle_xz_rad;
  if (name == "angle_yz") return in.angle_yz_rad;
  if (name.size() == 3 && name[0] == 'M') return t.linear.M(name[1] - '0', name[2] - '0');
  return std::nullopt;
}

struct Comparison {
  double chi2_per_dof = 0, p = 1, factor = 1;
  int compared = 0;
  std::vector<std::string> failures;  ///< "name est truth se z"
  std::string table;
};

Comparison compare(const Calibrated& c, const corpus::CaseTruth& t) {
  Comparison out;
  const json& j = c.result;
  const double chi2 = j.value("chi2", 0.0), dof = j.value("dof", 0.0);
  out.chi2_per_dof = dof > 0 ? chi2 / dof : 0;
  out.p = j.contains("chi2_p_value") && j["chi2_p_value"].is_number() ? j["chi2_p_value"].get<double>()
                                                                      : chi2_upper_p(chi2, dof);
  const bool misfit = out.p < kMisfitP && out.chi2_per_dof > 1;
  // The standard errors the result itself quotes: the scaled covariance's where it says the
  // misfit is significant ("fit_quality.primary_covariance": "scaled"), else the white-noise ones.
  const bool quotes_scaled =
      j.contains("fit_quality") && j["fit_quality"].value("primary_covariance", "") == "scaled";
  const bool has_scaled = j.contains("covariance_scaled");
  if (has_scaled) {
    EXPECT_EQ(quotes_scaled, misfit) << "the result's misfit flag disagrees with chi2 and dof";
  }
  out.factor = misfit ? std::sqrt(out.chi2_per_dof) : 1.0;
  std::ostringstream tab;
  for (const auto& [name, v] : j["values"].items()) {
    const auto truth = truth_of(name, t);
    if (!truth) continue;
    const double est = v["value"].get<double>();
    double se = std::nan("");
    if (quotes_scaled && has_scaled) {
      const auto& order = j["covariance_scaled"]["order"];
      for (std::size_t i = 0; i < order.size(); ++i)
        if (order[i] == name) se = std::sqrt(j["covariance_scaled"]["matrix"][i][i].get<double>());
    } else if (v["std_error"].is_number()) {
      se = v["std_error"].get<double>() * (has_scaled ? 1.0 : out.factor);
    }
    const double z = (est - *truth) / se;
    ++out.compared;
    tab << "  " << name << " est " << est << " truth " << *truth << " se " << se << " z " << z << "\n";
    if (!(std::abs(z) <= kSeLimit)) out.failures.push_back(name + " z=" + std::to_string(z));
  }
  out.table = tab.str();
  return out;
}

/// Removes the recording however the test ends (the long one is ~270 MB).
struct RemoveOnExit {
  fs::path path;
  ~RemoveOnExit() {
    std::error_code ec;
    fs::remove(path, ec);
  }
};

void check_case(const corpus::CaseSpec& spec, const std::vector<std::string>& extra = {}) {
  const fs::path dir = case_dir(spec.name);
  const fs::path file = dir / corpus::file_name(spec);
  const RemoveOnExit remove{file};
  const corpus::CaseTruth truth = corpus::write_case(spec, file);
  const Calibrated cal = calibrate(file, truth, dir, extra);
  ASSERT_FALSE(cal.result.is_null()) << cal.output;
  const Comparison cmp = compare(cal, truth);
  const std::string what = spec.name + " (" + cal.method + ", chi2/dof " + std::to_string(cmp.chi2_per_dof) +
                           ", SE factor " + std::to_string(cmp.factor) + ")\n" + cmp.table;
  // at least the six of the bias_gain rung: bias and gains
  EXPECT_GE(cmp.compared, 6) << what << cal.output;
  EXPECT_TRUE(cmp.failures.empty()) << what;
  EXPECT_TRUE(cal.result["observability"].value("ok", false)) << what;
  EXPECT_TRUE(cal.result["observability"]["undetermined"].empty()) << what;
  // No refusal or result calls a parameter undetermined ("rest on pose k: undetermined without
  // it" is the single-pose check, a fact about one pose, not a refusal).
  const std::string fact = "undetermined without it";
  for (std::size_t at = cal.output.find("undetermined"); at != std::string::npos;
       at = cal.output.find("undetermined", at + 1))
    EXPECT_EQ(cal.output.compare(at, fact.size(), fact), 0) << what << cal.output;
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);  // kept to look at when something failed
}

}  // namespace

namespace accelbench::corpus {
void PrintTo(const CaseSpec& c, std::ostream* os) { *os << c.name; }
}  // namespace accelbench::corpus

class RealCorpus : public ::testing::TestWithParam<corpus::CaseSpec> {};

TEST_P(RealCorpus, CalibratesWithinThreeStandardErrorsOfTheTruth) { check_case(GetParam()); }

INSTANTIATE_TEST_SUITE_P(Classes, RealCorpus, ::testing::ValuesIn(corpus::corpus_cases()),
                         [](const auto& info) { return info.param.name; });

// 10⁷ samples of uint16 counts at 1 kHz (~270 MB of text), labelled slow (tests/CMakeLists.txt).
// --no-plots: the intervals figure plots every sample (for this file a 440 MB intervals.dat, a
// 450 MB svg and four minutes of gnuplot); the calibration itself takes seconds.
TEST(RealCorpusSlow, TenMillionSamples) { check_case(corpus::ten_million_case(), {"--no-plots"}); }

// The corpus is what it claims to be: the bursty logger's stamps, the tremor's size, counts
// within the ADC's range with the noise at least about one count, every case seeded.
TEST(RealCorpusGenerator, BurstyStampsHaveTwoMillisecondStepsAndGapsOf50To500Ms) {
  const std::vector<std::int64_t> t = corpus::bursty_stamps(20000, 100.0, 7);
  std::vector<std::int64_t> steps;
  for (std::size_t k = 1; k < t.size(); ++k) steps.push_back(t[k] - t[k - 1]);
  ASSERT_TRUE(std::all_of(steps.begin(), steps.end(), [](std::int64_t s) { return s > 0; }));
  std::vector<std::int64_t> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2),
                   sorted.end());
  EXPECT_EQ(sorted[sorted.size() / 2], 2'000'000);
  std::int64_t longest = 0;
  for (const auto s : steps) longest = std::max(longest, s);
  EXPECT_GT(longest, 50'000'000);
  EXPECT_LE(longest, 500'000'001);  // 0.5 s, rounded to ns
  const double mean_rate = (t.size() - 1) / units::ns_to_s(t.back() - t.front());
  EXPECT_NEAR(mean_rate, 100.0, 1.0);
}

TEST(RealCorpusGenerator, TremorHasTheRequestedRms) {
  const corpus::Tremor tremor(5, "tremor", 0.01);
  Vec3 ss = Vec3::Zero();
  const int n = 200000;  // 200 s at 1 kHz
  for (int k = 0; k < n; ++k) ss += tremor.at(k * 1e-3).cwiseAbs2();
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::sqrt(ss(i) / n), 0.01, 0.0005) << i;
}

TEST(RealCorpusGenerator, CountsFitTheAdcAndTheNoiseIsAtLeastAboutOneCount) {
  for (const corpus::CaseSpec& c : corpus::corpus_cases()) {
    if (!corpus::is_counts(c.encoding)) continue;
    const model::SensorParams p = corpus::sensor_of(c);
    const double lsb = p.acq.resolution_mps2,
                 sigma = p.noise.noise_density_mps2_rthz(0) * std::sqrt(c.rate_hz);
    EXPECT_GE(sigma / lsb, 0.9) << c.name;
    const fs::path dir = case_dir("adc_" + c.name), file = dir / corpus::file_name(c);
    const RemoveOnExit remove{file};
    corpus::write_case(c, file);
    const double lo = c.encoding == corpus::Encoding::counts_unsigned ? 0 : -std::ldexp(1.0, c.bits - 1);
    const double hi = lo + std::ldexp(1.0, c.bits) - 1;
    std::ifstream in(file);
    std::size_t lines = 0;
    for (std::string l; std::getline(in, l);) {
      if (l.empty() || l[0] == '#') continue;
      std::istringstream f(l);
      double t = 0, x = 0, y = 0, z = 0;
      ASSERT_TRUE(f >> t >> x >> y >> z) << l;
      for (const double v : {x, y, z}) {
        ASSERT_EQ(v, std::round(v)) << c.name << ": " << l;
        ASSERT_GE(v, lo) << c.name << ": " << l;
        ASSERT_LE(v, hi) << c.name << ": " << l;
      }
      ++lines;
    }
    EXPECT_GT(lines, 1000u) << c.name;
    fs::remove_all(dir);
  }
}

TEST(RealCorpusGenerator, EachCaseIsSeeded) {
  const corpus::CaseSpec c = corpus::corpus_cases().front();
  const fs::path dir = case_dir("seeded");
  corpus::write_case(c, dir / "a.csv");
  corpus::write_case(c, dir / "b.csv");
  EXPECT_EQ(harness::slurp(dir / "a.csv"), harness::slurp(dir / "b.csv"));
  corpus::CaseSpec other = c;
  ++other.seed;
  corpus::write_case(other, dir / "c.csv");
  EXPECT_NE(harness::slurp(dir / "a.csv"), harness::slurp(dir / "c.csv"));
  fs::remove_all(dir);
}
