#include "accelbench/study/scale/regress.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "accelbench/model/types.hpp"
#include "accelbench/study/engine/external_estimator.hpp"
#include "accelbench/study/engine/memory_estimate.hpp"
#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/engine/summary_json.hpp"
#include "accelbench/study/io/outputs.hpp"
#include "accelbench/study/io/trials_csv.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "accelbench/study/sys/atomic_write.hpp"
#include "accelbench/study/sys/output_dir.hpp"
#include "accelbench/study/sys/quote.hpp"
#include "accelbench/study/sys/version.hpp"

namespace accelbench::study {

namespace fs = std::filesystem;

namespace {
double num(const nlohmann::ordered_json& j, const char* k) {
  return j.contains(k) && j[k].is_number() ? j[k].get<double>() : std::nan("");
}
double num_or_nan(const nlohmann::ordered_json& v) { return v.is_number() ? v.get<double>() : std::nan(""); }
}  // namespace

nlohmann::ordered_json baseline_entry(const nlohmann::ordered_json& s, const std::string& trials_csv) {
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
  if (!trials_csv.empty()) {
    const auto N = s.at("trials").get<std::uint64_t>();
    // errors[m][p][t] and truth sums[m][t]; NaN (null in JSON) for a failed trial.
    std::map<std::string, std::map<std::string, std::vector<double>>> errors;
    std::map<std::string, std::vector<double>> truth;
    for (const auto& [m, mj] : ms.items()) {
      for (const auto& [p, pj] : mj["parameters"].items()) errors[m][p].assign(N, std::nan(""));
      truth[m].assign(N, std::nan(""));
    }
    read_trials_csv(trials_csv, [&](const TrialResult& t) {
      if (t.trial >= N)
        throw Error(
            fmt::format("regress: {}: trial {} beyond the study's {} trials", trials_csv, t.trial, N));
      for (const auto& mr : t.methods) {
        if (!mr.ok || !errors.count(mr.method)) continue;
        double sum = 0.0;
        for (const auto& pr : mr.params) {
          auto it = errors[mr.method].find(pr.name);
          if (it != errors[mr.method].end()) it->second[t.trial] = pr.error;
          sum += pr.truth;
        }
        truth[mr.method][t.trial] = sum;
      }
    });
    for (auto& [m, me] : ms.items()) {
      nlohmann::ordered_json te = nlohmann::ordered_json::object();
      for (const auto& [p, pj] : me["parameters"].items()) {
        nlohmann::ordered_json row = nlohmann::ordered_json::array();
        for (double v : errors[m][p]) row.push_back(json_number(v));
        te[p] = row;
      }
      nlohmann::ordered_json ts = nlohmann::ordered_json::array();
      for (double v : truth[m]) ts.push_back(json_number(v));
      me["trial_errors"] = te;
      me["truth_sum"] = ts;
    }
  }
  e["methods"] = ms;
  return e;
}

void check_baseline(const nlohmann::ordered_json& b, const std::string& path) {
  const auto bad = [&](const std::string& key, const std::string& what) {
    return Error(fmt::format("regress: baseline '{}': {}: {}", path, key, what));
  };
  if (!b.is_object() || !b.contains("scenarios") || !b["scenarios"].is_object())
    throw bad("scenarios", "missing or not an object (not a regression baseline)");
  if (b.contains("accelbench_regression_baseline")) {
    const auto& v = b["accelbench_regression_baseline"];
    if (!v.is_number_integer() || v.get<long long>() < 1 || v.get<long long>() > 2)
      throw bad("accelbench_regression_baseline",
                fmt::format("format {} is not one this build reads (1 or 2)", v.dump()));
  }
  for (const auto& [sc, e] : b["scenarios"].items()) {
    const std::string k = "scenarios." + sc;
    if (!e.is_object()) throw bad(k, "not an object");
    if (!e.contains("seed") || !e["seed"].is_number_unsigned())
      throw bad(k + ".seed", "not an unsigned integer");
    if (!e.contains("trials") || !e["trials"].is_number_integer() || e["trials"].get<long long>() < 1 ||
        e["trials"].get<long long>() > 100000000)
      throw bad(k + ".trials", "not an integer in [1, 100000000]");
    const auto N = e["trials"].get<std::size_t>();
    if (!e.contains("methods") || !e["methods"].is_object())
      throw bad(k + ".methods", "missing or not an object");
    for (const auto& [m, me] : e["methods"].items()) {
      const std::string km = k + ".methods." + m;
      if (!me.is_object()) throw bad(km, "not an object");
      for (const char* c : {"trials", "failures"})
        if (!me.contains(c) || !me[c].is_number_integer() || me[c].get<long long>() < 0 ||
            me[c].get<std::size_t>() > N)
          throw bad(km + "." + c, fmt::format("not an integer in [0, {}]", N));
      if (!me.contains("parameters") || !me["parameters"].is_object())
        throw bad(km + ".parameters", "missing or not an object");
      for (const auto& [p, pj] : me["parameters"].items()) {
        if (!pj.is_object()) throw bad(km + ".parameters." + p, "not an object");
        for (const char* c : {"rmse", "mean_error", "sd_error"})
          if (pj.contains(c) && !pj[c].is_number() && !pj[c].is_null())
            throw bad(km + ".parameters." + p + "." + c, "not a number or null");
      }
      const auto row_ok = [&](const nlohmann::ordered_json& row, const std::string& key) {
        if (!row.is_array() || row.size() != N)
          throw bad(key, fmt::format("not an array of {} numbers or nulls (one per trial)", N));
        for (std::size_t t = 0; t < N; ++t)
          if (!row[t].is_number() && !row[t].is_null())
            throw bad(fmt::format("{}[{}]", key, t), "not a number or null");
      };
      if (me.contains("trial_errors")) {
        if (!me["trial_errors"].is_object()) throw bad(km + ".trial_errors", "not an object");
        for (const auto& [p, row] : me["trial_errors"].items()) {
          if (!me["parameters"].contains(p))
            throw bad(km + ".trial_errors." + p, "not one of the parameters");
          row_ok(row, km + ".trial_errors." + p);
        }
        if (!me.contains("truth_sum")) throw bad(km + ".truth_sum", "missing (trial_errors needs it)");
        row_ok(me["truth_sum"], km + ".truth_sum");
      }
    }
  }
}

namespace {

/// The format-1 rules of one method (header).
void unpaired_method(const std::string& sc, const std::string& m, const nlohmann::ordered_json& bm,
                     const nlohmann::ordered_json& cm, double N, double sigma,
                     std::vector<RegressFinding>& out, std::size_t& compared) {
  const double f0 = bm.at("failures").get<double>(), f = cm.at("failures").get<double>();
  const double p = std::max(f0, 1.0) / N;
  const double f_allowed = f0 + sigma * std::sqrt(N * p * (1 - p));
  if (f > f_allowed) out.push_back({sc, m, "", "failures", f0, f, f_allowed});
  for (const auto& [pn, bp] : bm.at("parameters").items()) {
    if (!cm.at("parameters").contains(pn)) {
      out.push_back({sc, m, pn, "parameter missing", 0, 0, 0});
      continue;
    }
    const auto& cp = cm["parameters"][pn];
    ++compared;
    const double rmse0 = num(bp, "rmse"), rmse = num(cp, "rmse");
    const double n_ok = N - f0;
    if (std::isfinite(rmse0)) {
      const double allowed = rmse0 * (1 + sigma / std::sqrt(2 * std::max(n_ok, 1.0)));
      if (!(rmse <= allowed)) out.push_back({sc, m, pn, "rmse", rmse0, rmse, allowed});
    }
    const double b0 = num(bp, "mean_error"), b = num(cp, "mean_error"), sd0 = num(bp, "sd_error");
    if (std::isfinite(b0) && std::isfinite(sd0)) {
      const double allowed = std::abs(b0) + sigma * sd0 / std::sqrt(std::max(n_ok, 1.0));
      if (!(std::abs(b) <= allowed)) out.push_back({sc, m, pn, "|bias|", std::abs(b0), std::abs(b), allowed});
    }
  }
}

bool paired_entry(const nlohmann::ordered_json& m) {
  return m.contains("trial_errors") && m.contains("truth_sum");
}

std::string findings_table(const std::vector<RegressFinding>& worse) {
  std::string t = fmt::format("  {:<24} {:<20} {:<10} {:<16} {:>12} {:>12} {:>12}\n", "scenario", "method",
                              "parameter", "metric", "baseline", "current", "allowed");
  for (const auto& w : worse)
    t += fmt::format("  {:<24} {:<20} {:<10} {:<16} {:>12.5g} {:>12.5g} {:>12.5g}\n", w.scenario, w.method,
                     w.parameter, w.metric, w.baseline, w.current, w.allowed);
  return t;
}

}  // namespace

RegressResult compare_with_baseline(const nlohmann::ordered_json& baseline,
                                    const nlohmann::ordered_json& current, double sigma,
                                    const PairedGate& gate) {
  RegressResult r;
  r.current = current;
  const auto& bs = baseline.at("scenarios");
  // The family of paired tests of this run, for the thresholds.
  std::size_t n_methods = 0, n_params = 0;
  for (const auto& [sc, cur] : current.items())
    if (bs.contains(sc))
      for (const auto& [m, bm] : bs[sc].at("methods").items())
        if (paired_entry(bm) && cur.at("methods").contains(m) && paired_entry(cur["methods"][m])) {
          ++n_methods;
          n_params += bm["trial_errors"].size();
        }
  const PairedThresholds z =
      n_methods ? paired_thresholds(gate.alpha, n_methods, n_params) : PairedThresholds{};
  std::vector<RegressFinding> unpaired_info;  // the format-1 rules where pairing broke: context only
  std::size_t compared = 0, unpaired = 0;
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
      if (!paired_entry(bm) || !paired_entry(cm)) {
        ++unpaired;
        unpaired_method(sc, m, bm, cm, N, sigma, r.worse, compared);
        continue;
      }
      // Same trials, same truth: otherwise the draws are not the same ones.
      std::string broken;
      for (std::size_t t = 0; t < static_cast<std::size_t>(N) && broken.empty(); ++t) {
        const double a = num_or_nan(bm["truth_sum"][t]), b = num_or_nan(cm["truth_sum"][t]);
        if (std::isfinite(a) && std::isfinite(b) && std::abs(a - b) > 1e-9 * std::max(1.0, std::abs(a)))
          broken = fmt::format(
              "the truth of trial {} differs from the baseline's (a draw stream or the sensor "
              "model changed)",
              t);
      }
      std::vector<std::string> names;
      std::vector<std::vector<double>> e0, e1;
      for (const auto& [pn, row] : bm["trial_errors"].items()) {
        if (!cm["trial_errors"].contains(pn)) {
          r.worse.push_back({sc, m, pn, "parameter missing", 0, 0, 0});
          continue;
        }
        names.push_back(pn);
        e0.emplace_back();
        e1.emplace_back();
        for (const auto& v : row) e0.back().push_back(num_or_nan(v));
        for (const auto& v : cm["trial_errors"][pn]) e1.back().push_back(num_or_nan(v));
      }
      const PairedMethod pm = compare_paired(names, e0, e1);
      compared += pm.parameters.size();
      if (broken.empty() && pm.median_correlation < gate.min_correlation)
        broken = fmt::format(
            "the median correlation of per-trial errors with the baseline's is {:.3f} < {} "
            "(a noise stream, the schedule or the detector's sample selection changed)",
            pm.median_correlation, gate.min_correlation);
      if (!broken.empty()) {
        r.pairing_broken = true;
        r.notes.push_back(fmt::format("{} / {}: pairing broken: {}", sc, m, broken));
        std::size_t counted_above = 0;  // its parameters are already in `compared`
        unpaired_method(sc, m, bm, cm, N, sigma, unpaired_info, counted_above);
        continue;
      }
      if (pm.n >= 2) {
        RegressChange c;
        c.scenario = sc;
        c.method = m;
        c.trials = pm.n;
        c.rmse_ratio = std::exp(0.5 * pm.log_mse_ratio);
        c.ratio_low = std::exp(0.5 * (pm.log_mse_ratio - z.z_combined * pm.se_log_mse_ratio));
        c.ratio_high = std::exp(0.5 * (pm.log_mse_ratio + z.z_combined * pm.se_log_mse_ratio));
        c.z = pm.se_log_mse_ratio > 0 ? pm.log_mse_ratio / pm.se_log_mse_ratio : 0.0;
        c.median_correlation = pm.median_correlation;
        r.changes.push_back(c);
        if (paired_rmse_worse(pm.log_mse_ratio, pm.se_log_mse_ratio, z.z_combined, gate.min_change))
          r.worse.push_back(
              {sc, m, "(all)", "rmse ratio", 1.0, c.rmse_ratio,
               std::max(std::exp(0.5 * z.z_combined * pm.se_log_mse_ratio), 1 + gate.min_change)});
      } else {
        r.notes.push_back(
            pm.parameters.empty()
                ? fmt::format("{} / {}: no parameter with a finite truth: nothing to pair", sc, m)
                : fmt::format("{} / {}: {} paired trial(s): too few for the paired test", sc, m, pm.n));
      }
      for (const auto& pp : pm.parameters) {
        const auto& bp = bm["parameters"][pp.name];
        const double rmse0 = num(bp, "rmse");
        if (pm.n >= 2 &&
            paired_rmse_worse(pp.log_mse_ratio, pp.se_log_mse_ratio, z.z_parameter, gate.min_change))
          r.worse.push_back(
              {sc, m, pp.name, "rmse", rmse0, rmse0 * std::exp(0.5 * pp.log_mse_ratio),
               rmse0 * std::max(std::exp(0.5 * z.z_parameter * pp.se_log_mse_ratio), 1 + gate.min_change)});
        const double b0 = std::abs(num(bp, "mean_error"));
        if (pm.n >= 2 && paired_bias_worse(pp.bias_change, pp.se_bias_change, z.z_parameter, gate.min_change,
                                           std::isfinite(rmse0) ? rmse0 : 0.0))
          r.worse.push_back({sc, m, pp.name, "|bias|", b0, b0 + pp.bias_change,
                             b0 + std::max(z.z_parameter * pp.se_bias_change, gate.min_change * rmse0)});
      }
      const double f0 = bm.at("failures").get<double>(), f = cm.at("failures").get<double>();
      const double p = std::max(f0, 1.0) / N;
      const double f_allowed = f0 + z.z_parameter * std::sqrt(N * p * (1 - p));
      if (f > f_allowed) r.worse.push_back({sc, m, "", "failures", f0, f, f_allowed});
    }
  }
  if (unpaired)
    r.notes.push_back(fmt::format(
        "{} method(s) compared unpaired: the baseline has no per-trial errors (format 1), so only "
        "RMSE growth beyond {} SE (rmse0 sigma/sqrt(2N)) is caught; for the paired check write a new "
        "baseline with the same command and --update --overwrite",
        unpaired, sigma));
  r.ok = r.worse.empty() && !r.pairing_broken;
  std::string& t = r.table;
  if (!r.changes.empty()) {
    t += fmt::format(
        "regress: paired comparison (same seed, same draws) at a family-wise false-alarm rate of {:g}: "
        "z {:.2f} per method, {:.2f} per parameter; RMSE change with its interval at that level:\n",
        gate.alpha, z.z_combined, z.z_parameter);
    t += fmt::format("  {:<24} {:<20} {:>6} {:>9} {:>21} {:>7} {:>6}\n", "scenario", "method", "trials",
                     "rmse", "interval", "z", "corr");
    for (const auto& c : r.changes)
      t += fmt::format("  {:<24} {:<20} {:>6} {:>+8.2f}% [{:>+7.2f}%, {:>+7.2f}%] {:>7.2f} {:>6.3f}\n",
                       c.scenario, c.method, c.trials, 100 * (c.rmse_ratio - 1), 100 * (c.ratio_low - 1),
                       100 * (c.ratio_high - 1), c.z, c.median_correlation);
  }
  for (const auto& n : r.notes) t += "regress: " + n + "\n";
  if (r.pairing_broken) {
    t += "regress: pairing broken: no verdict (neither pass nor fail) for the method(s) above";
    if (!r.worse.empty()) t += "; the others' findings below stand";
    t += "; if the change of the draws is intended, update the baseline deliberately (--update "
         "--overwrite) and say so in its commit\n";
    if (!unpaired_info.empty())
      t += "regress: for information, the unpaired rules flag:\n" + findings_table(unpaired_info);
  }
  if (r.worse.empty()) {
    if (!r.pairing_broken) t += fmt::format("regress: {} parameter(s) compared, nothing worse\n", compared);
  } else {
    t += fmt::format("regress: {} figure(s) worse than the baseline:\n", r.worse.size());
    t += findings_table(r.worse);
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
    check_baseline(baseline, o.baseline_path);
    if (o.update && !o.overwrite)
      throw Error("regress: baseline '" + o.baseline_path +
                  "' exists: --update replaces its scenarios only with --overwrite");
  } else if (!o.update) {
    throw Error("regress: baseline '" + o.baseline_path + "' does not exist (create it with --update)");
  }
  if (!(o.gate.alpha > 0 && o.gate.alpha < 1))
    throw Error(fmt::format("regress: --alpha {} must be in (0, 1)", o.gate.alpha));
  if (!(o.gate.min_change >= 0 && o.gate.min_change < 1))
    throw Error(fmt::format("regress: --min-change {} must be in [0, 1)", o.gate.min_change));
  if (!(o.gate.min_correlation >= -1 && o.gate.min_correlation <= 1))
    throw Error(fmt::format("regress: --min-correlation {} must be in [-1, 1]", o.gate.min_correlation));
  if (o.trials) check_trial_count(*o.trials, "regress: --trials");
  // Every scenario loads, is allowed to run and fits in memory before anything is written.
  std::vector<std::pair<std::string, Scenario>> studies;
  std::vector<std::string> keys;
  for (const auto& path : o.scenarios) {
    Scenario sc = load_scenario(path, o.sets);
    require_external_consent(sc.calibration, {}, o.allow_external, "regress");
    const std::string key = sc.name.empty() ? fs::path(path).stem().string() : sc.name;
    if (std::find(keys.begin(), keys.end(), key) != keys.end())
      throw Error("regress: scenario '" + key + "' given twice");
    check_memory("regress", study_memory_estimate(sc, o.threads), memory_limit(o.max_memory));
    keys.push_back(key);
    studies.emplace_back(key, std::move(sc));
  }
  // No --out: a directory of this run alone (never a fixed name in /tmp that another user or run
  // shares), removed at the end.
  struct TempDir {
    std::string path;
    ~TempDir() {
      std::error_code ec;
      if (!path.empty()) fs::remove_all(path, ec);
    }
  } temp;
  std::string out = o.out_dir;
  if (out.empty()) {
    std::string tmpl = (fs::temp_directory_path() / "accelbench-regress-XXXXXX").string();
    if (!::mkdtemp(tmpl.data()))
      throw Error("regress: cannot create a temporary directory: " + std::string(std::strerror(errno)));
    out = temp.path = tmpl;
  }
  OutputDirOptions od;
  od.force = o.force;
  std::vector<std::string> dirs;  // one per study, named after the scenario (any text made safe)
  for (const auto& k : keys) dirs.push_back(file_name_component(k));
  const OutputDir out_dir(out, regress_outputs(dirs), od);
  nlohmann::ordered_json current = nlohmann::ordered_json::object();
  for (const auto& [key, sc] : studies) {
    RunOptions ro;
    ro.threads = o.threads;
    ro.registry = o.registry;
    ro.plots = false;
    ro.out_dir = (fs::path(out) / file_name_component(key)).string();  // key: the scenario's name
    ro.force = o.force;
    ro.max_memory = o.max_memory;
    ro.allow_external = o.allow_external;
    ro.stop = o.stop;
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
    current[key] = baseline_entry(rr.summary, (fs::path(ro.out_dir) / "trials.csv").string());
  }
  if (o.update) {
    nlohmann::ordered_json b;
    b["accelbench_regression_baseline"] = 2;
    b["accelbench_version"] = version();
    b["rule"] =
        "paired on trial_errors (same seed, same draws): per method the mean over parameters of "
        "ln(MSE/MSE0) and per parameter ln(MSE/MSE0) and |bias| - |bias0| against their paired "
        "standard errors, at a family-wise false-alarm rate alpha per run; pairing broken when the "
        "median error correlation falls below min_correlation or a trial's truth_sum differs "
        "(docs/studies.md)";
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
  return compare_with_baseline(baseline, current, o.sigma, o.gate);
}

}  // namespace accelbench::study
