#include "accelbench/study/scale/sweep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "accelbench/calib/parameters.hpp"
#include "accelbench/model/types.hpp"
#include "accelbench/study/engine/external_estimator.hpp"
#include "accelbench/study/engine/memory_estimate.hpp"
#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/engine/pipeline.hpp"
#include "accelbench/study/engine/summary.hpp"
#include "accelbench/study/engine/summary_json.hpp"
#include "accelbench/study/io/outputs.hpp"
#include "accelbench/study/plot/plot.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "accelbench/study/sys/atomic_write.hpp"
#include "accelbench/study/sys/output_dir.hpp"
#include "accelbench/study/sys/quote.hpp"
#include "accelbench/study/sys/version.hpp"

namespace accelbench::study {

namespace fs = std::filesystem;

namespace {
double field_or_nan(const nlohmann::ordered_json& j, const char* k) {
  return j.contains(k) && j[k].is_number() ? j[k].get<double>() : std::nan("");
}

/// The summary of a point already on disk, if it is complete and made from exactly the study
/// this sweep would run there (same resolved scenario with seed and trials, methods, version).
std::optional<nlohmann::ordered_json> reusable_point(const std::string& dir, const Scenario& sc,
                                                     const SweepOptions& o) {
  const fs::path path = fs::path(dir) / "summary.json";
  std::error_code ec;
  if (!fs::exists(path, ec)) return std::nullopt;
  nlohmann::ordered_json j;
  try {
    j = read_summary(path.string());
  } catch (const Error&) {
    return std::nullopt;  // unreadable or partial: run the point again
  }
  if (!j.value("complete", false)) return std::nullopt;
  nlohmann::ordered_json expected = sc.resolved;
  const std::uint64_t seed = o.seed.value_or(sc.seed);
  const int trials = o.trials.value_or(sc.montecarlo.trials);
  if (expected.is_object()) {
    expected["seed"] = seed;
    expected["montecarlo"]["trials"] = trials;
  }
  if (!j.contains("scenario") || j["scenario"] != expected) return std::nullopt;
  if (j.value("accelbench_version", std::string()) != version()) return std::nullopt;
  if (j.value("seed", std::uint64_t{0}) != seed) return std::nullopt;
  if (summary_fidelity(j) != o.fidelity) return std::nullopt;
  const std::vector<std::string> want =
      study_methods(sc, o.methods.empty() ? sc.calibration.methods : o.methods, o.fidelity);
  if (!j.contains("methods") || j["methods"].size() != want.size()) return std::nullopt;
  for (const auto& m : want)
    if (!j["methods"].contains(m)) return std::nullopt;
  return j;
}
}  // namespace

SweepResult run_sweep(const SweepOptions& o) {
  if (o.out_dir.empty()) throw Error("sweep: no output directory (--out)");
  if (o.force && !o.shard.whole())
    throw Error(
        "sweep: --force with --shard would remove what the other shards write; clear --out with the whole "
        "sweep (without --shard) or give a new directory");
  if (o.trials) check_trial_count(*o.trials, "sweep: --trials");
  check_fidelity(o.fidelity, "sweep");
  const auto grid = make_grid(o.axes);
  // Consent before anything is written (each point's run_study checks again).
  require_external_consent(load_scenario(o.scenario_path, o.sets).calibration, o.methods, o.allow_external,
                           "sweep");
  // Every point loads, names known methods and fits in memory before anything is written.
  std::vector<Scenario> scenarios;
  for (const auto& pt : grid) {
    std::vector<std::string> sets = o.sets;
    for (auto& s : pt.overrides(o.axes)) sets.push_back(s);
    Scenario sc = load_scenario(o.scenario_path, sets);
    for (const auto& m :
         study_methods(sc, o.methods.empty() ? sc.calibration.methods : o.methods, o.fidelity))
      (void)resolve_estimator(m, o.registry, sc.calibration.external, sc.calibration.external_timeout_s);
    check_memory("sweep", study_memory_estimate(sc, o.threads), memory_limit(o.max_memory));
    scenarios.push_back(std::move(sc));
  }
  nlohmann::json axes = nlohmann::json::array();
  for (const auto& a : o.axes) axes.push_back({a.key, a.start, a.stop, a.steps, a.log});
  OutputDirOptions od;
  od.identity = nlohmann::json{
      {"scenario", read_file(o.scenario_path)},
      {"sets", o.sets},
      {"axes", axes},
      {"trials", o.trials ? *o.trials : -1},
      {"seed", o.seed ? std::to_string(*o.seed) : ""},
      {"methods", o.methods},
      {"fidelity", o.fidelity},
      {"version",
       version()}}.dump();
  od.force = o.force;
  od.shared = !o.shard.whole();
  od.inputs = {o.scenario_path};
  const OutputDir out(o.out_dir, sweep_outputs(), od);
  if (o.force) {
    // points beyond this grid are another sweep's
    std::error_code ec;
    for (fs::directory_iterator it(fs::path(o.out_dir) / "points", ec), end; !ec && it != end;
         it.increment(ec)) {
      const std::string n = it->path().filename().string();
      bool mine = false;
      for (std::size_t k = 0; k < grid.size() && !mine; ++k) mine = n == fmt::format("{:03d}", k);
      if (!mine) fs::remove_all(it->path());
    }
  }
  SweepResult res;
  res.points = grid.size();
  res.csv_path = (fs::path(o.out_dir) / "sweep.csv").string();
  std::string csv = "point";
  for (const auto& a : o.axes) csv += "," + csv_field(a.key);
  csv +=
      ",method,parameter,group,trials,failures,truth_mean,mean_error,sd_error,rmse,crlb_sd,efficiency,"
      "coverage95\n";
  // rows[method][group] -> per point, per parameter (rmse, crlb)
  struct Cell {
    std::vector<double> x;
    std::map<std::string, std::vector<std::pair<double, double>>> series;  // param -> per point
  };
  std::map<std::string, std::map<std::string, std::map<std::string, Cell>>>
      plots;  // others-key -> method -> group
  std::vector<std::string> method_order;
  const std::size_t shard_begin = o.shard.begin(grid.size()), shard_end = o.shard.end(grid.size());
  res.points_in_shard = shard_end - shard_begin;
  bool interrupted = false;
  for (std::size_t k = 0; k < grid.size(); ++k) {
    if (o.stop && o.stop->load()) {
      interrupted = true;
      break;
    }
    const auto& pt = grid[k];
    const Scenario& sc = scenarios[k];
    const std::string point_dir = (fs::path(o.out_dir) / "points" / fmt::format("{:03d}", k)).string();
    const bool mine = k >= shard_begin && k < shard_end;
    RunResult rr;
    if (auto done = reusable_point(point_dir, sc, o)) {
      rr.complete = true;
      rr.summary = std::move(*done);
      ++res.points_reused;
    } else if (!mine) {
      continue;  // another shard's point, not on disk (yet)
    } else {
      RunOptions ro;
      ro.trials = o.trials;
      ro.threads = o.threads;
      ro.seed = o.seed;
      ro.methods = o.methods;
      ro.fidelity = o.fidelity;
      ro.registry = o.registry;
      ro.stop = o.stop;
      ro.allow_external = o.allow_external;
      ro.plots = false;
      ro.progress = o.progress;
      ro.out_dir = point_dir;
      ro.force = o.force;
      ro.max_memory = o.max_memory;
      if (o.progress)
        fmt::print(stderr, "point {}/{}: {}\n", k + 1, grid.size(), fmt::join(pt.overrides(o.axes), " "));
      rr = run_study(sc, ro);
      if (!rr.complete) {
        interrupted = true;
        break;
      }
    }
    std::string others;
    for (std::size_t i = 1; i < o.axes.size(); ++i)
      others += fmt::format("{}{}={}", others.empty() ? "" : ",", o.axes[i].key, pt.values[i]);
    for (const auto& [m, mj] : rr.summary.at("methods").items()) {
      if (std::find(method_order.begin(), method_order.end(), m) == method_order.end())
        method_order.push_back(m);
      for (const auto& [p, pj] : mj.at("parameters").items()) {
        csv += fmt::format("{}", k);
        for (double v : pt.values) csv += "," + format_double(v);
        csv +=
            fmt::format(",{},{},{},{},{}", csv_field(m), csv_field(p), csv_field(calib::parameter_group(p)),
                        mj.at("trials").get<std::uint64_t>(), mj.at("failures").get<std::uint64_t>());
        for (const char* key :
             {"truth_mean", "mean_error", "sd_error", "rmse", "crlb_sd", "efficiency", "coverage95"})
          csv += "," + format_double(field_or_nan(pj, key));
        csv += "\n";
        Cell& c = plots[others][m][calib::parameter_group(p)];
        if (c.x.empty() || c.x.back() != pt.values[0]) c.x.push_back(pt.values[0]);
        c.series[p].emplace_back(field_or_nan(pj, "rmse"), field_or_nan(pj, "crlb_sd"));
      }
    }
    ++res.points_done;
  }
  write_file_atomic(res.csv_path, csv);
  res.complete = res.points_done == res.points;
  res.interrupted = interrupted;
  if (!o.plots || res.points_done == 0) return res;
  const VaryAxis& ax = o.axes.front();
  for (const auto& [others, by_method] : plots) {
    for (const auto& [m, by_group] : by_method) {
      for (const auto& [g, cell] : by_group) {
        std::string name = fmt::format("sweep_{}_{}", m, g);
        if (!others.empty()) {
          std::string tag;
          for (char ch : others) tag += std::isalnum(static_cast<unsigned char>(ch)) || ch == '.' ? ch : '_';
          name += "_" + tag;
        }
        // Method names come from the scenario (external:NAME): one safe file-name component.
        const std::string base = (fs::path(o.out_dir) / file_name_component(name)).string();
        plot::Figure fig;
        fig.width_px = 900;
        plot::Panel panel;
        panel.title =
            fmt::format("{}: {} parameters{}", gnuplot_enhanced_escape(m), gnuplot_enhanced_escape(g),
                        others.empty() ? "" : " at " + gnuplot_enhanced_escape(others));
        panel.xlabel = gnuplot_enhanced_escape(ax.key);
        panel.ylabel = "RMSE (points), CRLB sd (dashed)";
        panel.logx = panel.logy = ax.log;
        panel.key = "outside right";
        static const char* kColors[] = {"#4477aa", "#ee6677", "#228833", "#ccbb44", "#66ccee", "#aa3377"};
        std::size_t ci = 0;
        for (const auto& [p, series] : cell.series) {
          const std::string color = kColors[ci++ % 6];
          plot::Series rmse{gnuplot_enhanced_escape(p), {}, {}, "linespoints", color, 1.0, ""};
          plot::Series crlb{gnuplot_enhanced_escape(p) + " CRLB", {}, {}, "lines", color, 1.5, "2"};
          for (std::size_t i = 0; i < cell.x.size() && i < series.size(); ++i) {
            if (std::isfinite(series[i].first)) {
              rmse.x.push_back(cell.x[i]);
              rmse.y.push_back(series[i].first);
            }
            if (std::isfinite(series[i].second)) {
              crlb.x.push_back(cell.x[i]);
              crlb.y.push_back(series[i].second);
            }
          }
          panel.series.push_back(std::move(rmse));
          if (!crlb.x.empty()) panel.series.push_back(std::move(crlb));
        }
        fig.panels.push_back(std::move(panel));
        if (plot::render(fig, base).rendered) {
          res.plots.push_back(base + ".png");
          res.plots.push_back(base + ".svg");
        }
      }
    }
  }
  return res;
}

}  // namespace accelbench::study
