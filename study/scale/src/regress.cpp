#include "accelbench/study/scale/regress.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "accelbench/model/types.hpp"
#include "accelbench/study/engine/external_estimator.hpp"
#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/engine/summary_json.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "accelbench/study/sys/atomic_write.hpp"
#include "accelbench/study/sys/quote.hpp"
#include "accelbench/study/sys/version.hpp"

namespace accelbench::study {

namespace fs = std::filesystem;

namespace {
double num(const nlohmann::ordered_json& j, const char* k) {
  return j.contains(k) && j[k].is_number() ? j[k].get<double>() : std::nan("");
}
}  // namespace

nlohmann::ordered_json baseline_entry(const nlohmann::ordered_json& s) {
  nlohmann::ordered_json e;
  e["seed"] = s.at("seed");
  e["trials"] = s.at("trials");
  nlohmann::ordered_json ms = nlohmann::ordered_json::object();
  for (const auto& [m, mj] : s.at("methods").items()) {
    nlohmann::ordered_json me;
    me["trials"] = mj.at("trials");
    me["failures"] = mj.at("failures");
    nlohmann::ordered_json ps = nlohmann::ordered_json::object();
    for (const auto& [p, pj] : mj.at("parameters").items())
      ps[p] = {{"rmse", pj.at("rmse")}, {"mean_error", pj.at("mean_error")}, {"sd_error", pj.at("sd_error")}};
    me["parameters"] = ps;
    ms[m] = me;
  }
  e["methods"] = ms;
  return e;
}

RegressResult compare_with_baseline(const nlohmann::ordered_json& baseline,
                                    const nlohmann::ordered_json& current, double sigma) {
  RegressResult r;
  r.current = current;
  const auto& bs = baseline.at("scenarios");
  std::string rows;
  std::size_t compared = 0;
  for (const auto& [sc, cur] : current.items()) {
    if (!bs.contains(sc)) {
      r.worse.push_back({sc, "", "", "scenario missing from the baseline", 0, 0, 0});
      continue;
    }
    const auto& base = bs[sc];
    const double N = base.at("trials").get<double>();
    if (cur.at("trials") != base.at("trials") || cur.at("seed") != base.at("seed"))
      throw Error(fmt::format(
          "regress: scenario '{}' ran {} trials with seed {}, the baseline has {} trials, seed {} "
          "(run with the baseline's, or --update)",
          sc, cur.at("trials").dump(), cur.at("seed").dump(), base.at("trials").dump(),
          base.at("seed").dump()));
    for (const auto& [m, bm] : base.at("methods").items()) {
      if (!cur.at("methods").contains(m)) {
        r.worse.push_back({sc, m, "", "method missing", 0, 0, 0});
        continue;
      }
      const auto& cm = cur["methods"][m];
      const double f0 = bm.at("failures").get<double>(), f = cm.at("failures").get<double>();
      const double p = std::max(f0, 1.0) / N;
      const double f_allowed = f0 + sigma * std::sqrt(N * p * (1 - p));
      if (f > f_allowed) r.worse.push_back({sc, m, "", "failures", f0, f, f_allowed});
      for (const auto& [pn, bp] : bm.at("parameters").items()) {
        if (!cm.at("parameters").contains(pn)) {
          r.worse.push_back({sc, m, pn, "parameter missing", 0, 0, 0});
          continue;
        }
        const auto& cp = cm["parameters"][pn];
        ++compared;
        const double rmse0 = num(bp, "rmse"), rmse = num(cp, "rmse");
        const double n_ok = N - f0;
        if (std::isfinite(rmse0)) {
          const double allowed = rmse0 * (1 + sigma / std::sqrt(2 * std::max(n_ok, 1.0)));
          if (!(rmse <= allowed)) r.worse.push_back({sc, m, pn, "rmse", rmse0, rmse, allowed});
        }
        const double b0 = num(bp, "mean_error"), b = num(cp, "mean_error"), sd0 = num(bp, "sd_error");
        if (std::isfinite(b0) && std::isfinite(sd0)) {
          const double allowed = std::abs(b0) + sigma * sd0 / std::sqrt(std::max(n_ok, 1.0));
          if (!(std::abs(b) <= allowed))
            r.worse.push_back({sc, m, pn, "|bias|", std::abs(b0), std::abs(b), allowed});
        }
      }
    }
  }
  r.ok = r.worse.empty();
  if (r.ok) {
    r.table = fmt::format("regress: {} parameter(s) compared, nothing worse than {} sampling SE\n", compared,
                          sigma);
  } else {
    r.table = fmt::format("regress: {} figure(s) worse than the baseline by more than {} sampling SE:\n",
                          r.worse.size(), sigma);
    r.table += fmt::format("  {:<24} {:<20} {:<10} {:<10} {:>12} {:>12} {:>12}\n", "scenario", "method",
                           "parameter", "metric", "baseline", "current", "allowed");
    for (const auto& w : r.worse)
      r.table += fmt::format("  {:<24} {:<20} {:<10} {:<10} {:>12.5g} {:>12.5g} {:>12.5g}\n", w.scenario,
                             w.method, w.parameter, w.metric, w.baseline, w.current, w.allowed);
  }
  return r;
}

RegressResult run_regress(const RegressOptions& o) {
  if (o.scenarios.empty()) throw Error("regress: no scenario given");
  if (!(o.sigma > 0)) throw Error(fmt::format("regress: --sigma {} must be positive", o.sigma));
  nlohmann::ordered_json baseline;
  const bool have_baseline = fs::exists(o.baseline_path);
  if (have_baseline) {
    baseline = read_summary(o.baseline_path);
    if (!baseline.contains("scenarios"))
      throw Error("regress: '" + o.baseline_path + "' has no 'scenarios' (not a baseline)");
  } else if (!o.update) {
    throw Error("regress: baseline '" + o.baseline_path + "' does not exist (create it with --update)");
  }
  const std::string out =
      o.out_dir.empty() ? (fs::temp_directory_path() / "accelbench-regress").string() : o.out_dir;
  nlohmann::ordered_json current = nlohmann::ordered_json::object();
  // Consent for every study before any runs.
  for (const auto& path : o.scenarios)
    require_external_consent(load_scenario(path, o.sets).calibration, {}, o.allow_external, "regress");
  for (const auto& path : o.scenarios) {
    const Scenario sc = load_scenario(path, o.sets);
    const std::string key = sc.name.empty() ? fs::path(path).stem().string() : sc.name;
    if (current.contains(key)) throw Error("regress: scenario '" + key + "' given twice");
    RunOptions ro;
    ro.threads = o.threads;
    ro.registry = o.registry;
    ro.plots = false;
    ro.allow_external = o.allow_external;
    ro.stop = o.stop;
    ro.out_dir = (fs::path(out) / file_name_component(key)).string();  // key: the scenario's name
    ro.trials = o.trials;
    if (!ro.trials && have_baseline && baseline["scenarios"].contains(key) && !o.update)
      ro.trials = baseline["scenarios"][key].at("trials").get<int>();
    if (have_baseline && baseline["scenarios"].contains(key) && !o.update)
      ro.seed = baseline["scenarios"][key].at("seed").get<std::uint64_t>();
    const RunResult rr = run_study(sc, ro);
    if (!rr.complete) {
      RegressResult r;
      r.ok = false;
      r.interrupted = true;
      r.table =
          fmt::format("regress: interrupted in scenario '{}': nothing compared, no baseline written\n", key);
      return r;
    }
    current[key] = baseline_entry(rr.summary);
  }
  if (o.update) {
    nlohmann::ordered_json b;
    b["accelbench_regression_baseline"] = 1;
    b["accelbench_version"] = version();
    b["rule"] =
        "worse when rmse > rmse0 (1 + sigma/sqrt(2N)), |bias| > |bias0| + sigma sd0/sqrt(N), "
        "failures > f0 + sigma sqrt(N p (1-p)) with p = max(f0,1)/N";
    b["scenarios"] = current;
    if (have_baseline)  // keep scenarios this run did not touch
      for (const auto& [k, v] : baseline["scenarios"].items())
        if (!b["scenarios"].contains(k)) b["scenarios"][k] = v;
    if (fs::path(o.baseline_path).has_parent_path())
      fs::create_directories(fs::path(o.baseline_path).parent_path());
    write_file_atomic(o.baseline_path, b.dump(2) + "\n");
    RegressResult r;
    r.current = current;
    r.table =
        fmt::format("regress: baseline written to {} ({} scenario(s))\n", o.baseline_path, current.size());
    return r;
  }
  return compare_with_baseline(baseline, current, o.sigma);
}

}  // namespace accelbench::study
