// accelbench calibrate --data FILE [--format euroc|imutk|table] [--units mps2|g|counts] [--method M ...|all]
//                      [--schedule SCHEDULE.csv|SCENARIO.yaml|faces] [--set k=v ...] [--rate HZ]
//                      [--keep-stamps]
//                      [--robust huber|cauchy] [--robust-scale SIGMA] [--exclude-flagged]
//                      [--theta0-c C] [--thermal-quadratic] [--tumble-asymmetry]
//                      [--antialias ORDER,BANDWIDTH_HZ,PHYSICS_RATE_HZ] [--no-plots] --out
//                      DIR
// Detects static intervals, runs the methods (default: the orientation-free model ladder, and
// with known poses every known-pose method the data support as well), writes DIR/<method>.json
// (+ <method>.imu.yaml and <method>.imu_tk.calib for a triad correction), DIR/calibration.json
// (what ran, what failed and why, the primary result, its residual table, leave-one-out and
// verdict) and DIR/intervals.* and residuals.* (unless --no-plots); prints the clock of the
// file's stamps, a table per method with the injected value where known (injected.yaml beside
// the data, or --injected), the primary result's residual table and the verdict.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include "accelbench/study/engine/pipeline.hpp"
#include "accelbench/study/io/calibration_report.hpp"
#include "accelbench/study/io/outputs.hpp"
#include "accelbench/study/io/readings.hpp"
#include "accelbench/study/io/result.hpp"
#include "accelbench/study/io/writers.hpp"  // also sim::simulate (a scenario's nominal plan), via sim/rig.hpp
#include "accelbench/study/plot/plot.hpp"
#include "accelbench/study/plot/study_plots.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "accelbench/study/sys/atomic_write.hpp"
#include "accelbench/study/sys/quote.hpp"
#include "commands.hpp"
#include "data_input.hpp"
#include "output_flags.hpp"

namespace accelbench::app {
namespace fs = std::filesystem;

namespace {

struct CalibrateOptions {
  DataInput in;
  std::string schedule, out, injected;
  std::vector<std::string> methods;
  std::vector<std::string> sets;
  double gravity_mps2 = 0.0;
  double window_s = 0.0, min_interval_s = 0.0, trim_s = -1.0, threshold_factor = -1.0;
  std::string robust = "none";
  double robust_scale_sigma = 3.0;
  bool exclude_flagged = false;
  std::optional<double> theta0_c;
  bool thermal_quadratic = false;
  bool noise_orientation = false, noise_temperature = false;
  bool tumble_asymmetry = false;
  std::string antialias;
  OutputFlags flags;
  bool no_plots = false;
};

bool is_yaml(const std::string& p) {
  const std::string ext = fs::path(p).extension().string();
  return ext == ".yaml" || ext == ".yml";
}

void print_table(const calib::Estimate& e, const study::InjectedTruth* truth, int axis,
                 study::ReadingsUnit unit) {
  fmt::print("  {:<14} {:>16} {:>13} {:<14}{}\n", "parameter", "estimate", study::std_error_header(e), "unit",
             truth ? fmt::format(" {:>16} {:>8}", "injected", "z") : "");
  for (const study::ParameterRow& r : study::parameter_rows(e, truth, axis, unit)) {
    std::string extra;
    if (r.injected)
      extra = fmt::format(" {:>16.9g} {:>8.2f}", *r.injected, *r.z);
    else if (truth)
      extra = fmt::format(" {:>16} {:>8}", "-", "");
    fmt::print("  {:<14} {:>16.9g} {:>13.4g} {:<14}{}\n", r.name, r.value, r.std_error, r.unit, extra);
  }
  fmt::print("  residual rms {:.4g} {}, {} intervals, condition number {:.3g}\n", e.residual_rms_mps2,
             study::unit_label(unit), e.intervals.size(), e.observability.condition_number);
  for (const auto& n : e.notes)
    if (!(e.model_selection && n.rfind("rung ", 0) == 0)) fmt::print("  note: {}\n", n);  // rungs below
  fmt::print("{}", study::fit_quality_text(e));
}

void plot_intervals(const model::Readings& r, const std::vector<calib::StaticInterval>& iv,
                    const std::string& base, const std::string& title, study::ReadingsUnit unit) {
  std::vector<std::pair<std::int64_t, std::int64_t>> windows;
  for (const auto& s : iv) windows.emplace_back(s.start_ns, s.end_ns);
  auto fig = study::plot::readings_figure(r, title, windows, "#d5f5e3");
  if (unit == study::ReadingsUnit::counts)
    for (std::size_t i = 0; i < fig.panels.size() && i < 3; ++i)
      fig.panels[i].ylabel = std::string("a_") + "xyz"[i] + " [counts]";
  const auto res = study::plot::render(fig, base);
  if (!res.rendered) fmt::print(stderr, "accelbench calibrate: no plot: {}\n", res.message);
}

int run_calibrate(const CalibrateOptions& o) {
  study::check_data_memory("calibrate", {o.in.data}, o.flags.max_memory);
  const study::ReadOptions ropt = o.in.read_options();
  const study::InputUnits units = o.in.input_units();
  const study::DataFormat format = o.in.resolved_format();
  study::PipelineConfig cfg;
  cfg.methods = o.methods;
  bool explicit_methods = !o.methods.empty() && !(o.methods.size() == 1 && o.methods[0] == "all");

  // Nominal poses: the six faces matched by direction, a schedule file, or a scenario (whose
  // nominal plan is simulated).
  std::vector<calib::NominalWindow> windows;
  std::optional<study::Scenario> scenario;
  if (o.schedule == "faces") {
    if (!o.sets.empty()) throw Error("--set needs a scenario (--schedule SCENARIO.yaml)");
    cfg.faces = true;
  } else if (!o.schedule.empty()) {
    if (is_yaml(o.schedule)) {
      scenario = study::load_scenario(o.schedule, o.sets);
      cfg = [&] {
        study::PipelineConfig c = study::pipeline_config(*scenario);
        c.methods = cfg.methods;
        return c;
      }();
      windows =
          study::nominal_windows(sim::simulate(scenario->rig, scenario->schedule, scenario->seed).nominal);
    } else {
      if (!o.sets.empty()) throw Error("--set needs a scenario (--schedule SCENARIO.yaml)");
      windows = study::read_schedule_csv(o.schedule);
    }
  } else if (!o.sets.empty()) {
    throw Error("--set needs a scenario (--schedule SCENARIO.yaml)");
  }
  if (o.gravity_mps2 > 0) cfg.gravity_mps2 = o.gravity_mps2;
  if (o.window_s > 0) cfg.detector.window_s = o.window_s;
  if (o.min_interval_s > 0) cfg.detector.min_interval_s = o.min_interval_s;
  if (o.trim_s >= 0) cfg.detector.trim_s = o.trim_s;
  if (o.threshold_factor >= 0) cfg.detector.threshold_factor = o.threshold_factor;
  cfg.robust_loss = o.robust == "huber"    ? calib::RobustLoss::huber
                    : o.robust == "cauchy" ? calib::RobustLoss::cauchy
                                           : calib::RobustLoss::none;
  if (!(o.robust_scale_sigma > 0) || !std::isfinite(o.robust_scale_sigma))
    throw Error("--robust-scale: must be a positive number of noise sd (got " +
                fmt::format("{}", o.robust_scale_sigma) + ")");
  cfg.robust_scale_sigma = o.robust_scale_sigma;
  cfg.exclude_flagged = o.exclude_flagged;
  if (o.theta0_c) {
    if (!(*o.theta0_c >= -273.15 && *o.theta0_c <= 1000.0))
      throw Error("--theta0-c: expected a temperature in C from -273.15 to 1000 (got " +
                  fmt::format("{}", *o.theta0_c) + ")");
    cfg.theta0_c = *o.theta0_c;
  }
  if (o.thermal_quadratic) cfg.thermal_quadratic = true;
  if (o.noise_orientation) cfg.noise_terms.orientation = true;
  if (o.noise_temperature) cfg.noise_terms.temperature = true;
  if (o.tumble_asymmetry) cfg.tumble_asymmetry = true;
  if (!o.antialias.empty()) cfg.noise.antialias = study::parse_antialias(o.antialias);
  // Default methods: the model ladder always (the richest orientation-free model the data
  // determine); with known poses also every known-pose method the data support.
  // A scenario whose noise is coloured adds the GLS fits under its noise model.
  const auto default_methods = [&](bool poses_known) {
    if (!cfg.methods.empty()) return;
    cfg.methods = poses_known ? std::vector<std::string>{"all", "orientation_free_ladder"}
                              : std::vector<std::string>{"orientation_free_ladder"};
    if (scenario && study::noise_is_coloured(scenario->sensor)) {
      if (poses_known) cfg.methods.push_back("known_pose_gls");
      cfg.methods.push_back("orientation_free_gls");
    }
  };

  study::ReadReport rep;
  study::PipelineResult res;
  model::Readings readings;
  study::ResultSource src;
  src.data_file = o.in.data;
  src.format = study::to_string(format);
  src.input_units = units.name == "mps2" ? "m/s^2" : units.name;
  src.unit = units.unit;
  src.gravity_mps2 = cfg.gravity_mps2;
  if (format == study::DataFormat::table) {
    if (o.in.rate_hz > 0) throw Error("--rate re-times a time series; " + o.in.data + " is a pose table");
    const study::PoseTable tab = study::read_pose_table(o.in.data, ropt, &rep);
    cfg.noise_from_residuals = !(tab.has_sd && tab.has_samples);
    const std::vector<calib::PoseObservation> obs = study::observations_of(tab);
    default_methods(cfg.faces || (!obs.empty() && std::all_of(obs.begin(), obs.end(), [](const auto& p) {
                      return p.up_B.has_value();
                    })));
    res = study::run_pipeline_table(obs, cfg);
    fmt::print("{}: {} poses (pose table{})\n", o.in.data, tab.size(),
               cfg.noise_from_residuals ? ", noise from the residuals" : "");
  } else {
    // The gyro columns are kept only for the spin methods (their rate source).
    const bool spin = std::any_of(cfg.methods.begin(), cfg.methods.end(),
                                  [](const std::string& m) { return m.rfind("spin_", 0) == 0; });
    study::Recording rec = o.in.read_recording(true, spin);
    rep = rec.report;
    if (spin && rec.timing == study::Timing::file) rec.readings.gyro_radps = std::move(rec.gyro_radps);
    src.clock = rec.clock;
    src.timing = rec.timing;
    print_clock("calibrate", rec);
    readings = std::move(rec.readings);
    src.sample_rate_hz = readings.sample_rate_hz;
    // The filter the noise method whitens for must fit the file's rate (checked before --out).
    if (cfg.noise.antialias.order > 0 &&
        std::find(cfg.methods.begin(), cfg.methods.end(), "noise") != cfg.methods.end()) {
      try {
        (void)calib::antialias_whitener(cfg.noise.antialias, readings.sample_rate_hz);  // validates, computes
      } catch (const Error& e) {
        throw Error(std::string(o.antialias.empty() ? "the scenario's sensor.antialias" : "--antialias") +
                    ": " + e.what() + " (" + o.in.data + ")");
      }
    }
    default_methods(cfg.faces || !windows.empty());
    res = study::run_pipeline(readings, windows.empty() ? nullptr : &windows, cfg);
    fmt::print("{}: {} samples at {:.6g} Hz, {} static intervals{}\n", o.in.data, readings.size(),
               readings.sample_rate_hz, res.intervals.size(),
               cfg.faces         ? " (poses: the six faces, by direction)"
               : windows.empty() ? " (poses unknown)"
                                 : fmt::format(", {} nominal poses", windows.size()));
  }
  if (res.faces) fmt::print("{}", study::faces_text(*res.faces));
  if (!res.faces_failure.empty())
    fmt::print(stderr, "accelbench calibrate: --schedule faces: {}\n", res.faces_failure);
  print_skipped(o.in.data, rep);
  if (!res.detect_failure.empty())
    fmt::print(stderr, "accelbench calibrate: static-interval detection failed: {}\n", res.detect_failure);

  // Injected truth, where known.
  std::optional<study::InjectedTruth> truth;
  const std::string inj_path = o.in.given_or_beside(o.injected, "injected.yaml");
  if (!inj_path.empty() && units.unit == study::ReadingsUnit::counts)
    fmt::print("note: {} is SI and these estimates are in counts: not compared\n", inj_path);
  else if (!inj_path.empty())
    truth = study::read_injected_yaml(inj_path);

  const study::OutputDir out_dir =
      open_output_dir(o.flags, o.out, study::calibrate_outputs(), {o.in.data, o.schedule, inj_path});
  study::CalibrationRun summary{
      o.in.data, src.format, res.intervals.size(), res.detect_failure, {}, units.unit, true, {}, {}, {}, {}};
  int ok = 0, failed_explicit = 0;
  if (res.outcomes.empty())
    throw Error("no calibration method supports these data" +
                std::string(windows.empty() && format != study::DataFormat::table
                                ? " (no nominal poses: give --schedule)"
                                : ""));
  for (const auto& oc : res.outcomes) {
    summary.methods.push_back({oc.method, oc.ok() ? &*oc.estimate : nullptr, oc.failure});
    if (oc.ok()) {
      const calib::Estimate& e = *oc.estimate;
      const std::string jp = (fs::path(o.out) / study::result_file_name(oc.method)).string();
      study::write_file_atomic(jp, study::result_json(e, src).dump(2) + "\n");
      if (e.linear) {
        study::write_file_atomic((fs::path(o.out) / study::kalibr_file_name(oc.method)).string(),
                                 study::kalibr_imu_yaml(e, src.sample_rate_hz, units.unit));
        try {
          study::write_file_atomic((fs::path(o.out) / study::imu_tk_file_name(oc.method)).string(),
                                   study::imu_tk_calibration(*e.linear, units.unit, oc.method));
        } catch (const Error& ex) {  // a mounting that swaps axes has no imu_tk form: the rest stands
          summary.no_imu_tk.push_back(oc.method);
          fmt::print(stderr, "accelbench calibrate: no {}: {}\n", study::imu_tk_file_name(oc.method),
                     ex.what());
        }
      }
      fmt::print("\n{} -> {}\n", oc.method, jp);
      print_table(e, truth ? &*truth : nullptr, cfg.two_point_axis, units.unit);
      ++ok;
    } else {
      fmt::print("\n{}: FAILED: {}\n", oc.method, oc.failure);
      if (explicit_methods) ++failed_explicit;
    }
  }
  // The primary result and its check: residual table, leave-one-out, verdict.
  std::vector<const calib::Estimate*> estimates;
  for (const auto& oc : res.outcomes) estimates.push_back(oc.ok() ? &*oc.estimate : nullptr);
  summary.primary = study::choose_primary(estimates);
  std::optional<study::CheckReport> check;
  if (summary.primary->index >= 0) {
    const study::MethodOutcome& po = res.outcomes[static_cast<std::size_t>(summary.primary->index)];
    fmt::print("\nprimary result: {}\n", summary.primary->reason);
    if (po.input && po.estimate->linear) {
      check = study::check_report(*po.estimate, *po.input, po.interval_of_pose, units.unit);
      summary.check = &*check;
      fmt::print("\nper-interval check of {} (norm error of each interval mean in noise sd):\n{}", po.method,
                 study::residual_table_text(*check));
    }
  }
  if (res.faces) summary.faces = &*res.faces;
  study::write_file_atomic((fs::path(o.out) / "calibration.json").string(),
                           study::calibration_json(summary).dump(2) + "\n");
  const std::string data_name = study::gnuplot_enhanced_escape(fs::path(o.in.data).filename().string());
  if (format != study::DataFormat::table && readings.size() > 0 && !o.no_plots)
    plot_intervals(readings, res.intervals, (fs::path(o.out) / "intervals").string(),
                   data_name + ": readings and detected static intervals (shaded)", units.unit);
  if (check && !o.no_plots) {
    const auto r = study::plot::render(study::residuals_figure(*check, data_name + ": residuals per pose"),
                                       (fs::path(o.out) / "residuals").string());
    if (!r.rendered) fmt::print(stderr, "accelbench calibrate: no plot: {}\n", r.message);
  }
  if (check) fmt::print("\nverdict: {}\n", check->verdict.text);
  if (ok == 0) throw Error("every method failed (see above)");
  return failed_explicit > 0 ? kExitFailure : kExitOk;
}

}  // namespace

void register_calibrate(CLI::App& app, Runner& run) {
  auto o = std::make_shared<CalibrateOptions>();
  auto* sub = app.add_subcommand(
      "calibrate", "calibrate from recorded or simulated data: result JSON, Kalibr fragment, table, plot");
  sub->add_option("--data,-d", o->in.data, "readings (EuRoC imu0/data.csv, imu_tk text) or a pose table")
      ->required();
  o->in.add_options(sub, false, true);
  sub->add_option("--method,-m", o->methods,
                  "method(s) to run, or all (every method of calib::method_names() the data support); "
                  "default: orientation_free_ladder, and with known poses all as well; with a SCENARIO.yaml "
                  "whose noise is coloured also known_pose_gls and orientation_free_gls");
  sub->add_option("--schedule,-s", o->schedule,
                  "nominal poses: schedule.csv (from simulate), a scenario YAML, or faces (the six "
                  "+-axis faces matched to the intervals by direction; a file named faces: ./faces)");
  sub->add_option("--robust", o->robust,
                  "robust loss on each pose's residual: none, huber or cauchy (default none)")
      ->check(CLI::IsMember({"none", "huber", "cauchy"}));
  sub->add_option("--robust-scale", o->robust_scale_sigma,
                  "scale of the robust loss in noise sd of the pose mean (default 3)");
  sub->add_flag("--exclude-flagged", o->exclude_flagged,
                "re-fit without the intervals the diagnostics flag (one at a time, reported)");
  sub->add_option("--theta0-c", o->theta0_c,
                  "known_pose_thermal: reference temperature of TB and TSF, C (default the scenario's "
                  "theta0_c, else the mean temperature of the intervals)");
  sub->add_flag("--thermal-quadratic", o->thermal_quadratic,
                "known_pose_thermal: fit the quadratic temperature terms too (dropped with a note when the "
                "temperatures do not determine them)");
  sub->add_flag("--noise-orientation", o->noise_orientation,
                "noise: fit each axis's orientation coefficient Nu (per g of its input; N is then the "
                "density at zero input); scenario key calibration.noise.orientation");
  sub->add_flag("--noise-temperature", o->noise_temperature,
                "noise: fit each axis's temperature coefficient Nt (per K about theta0, see --theta0-c; N "
                "is then the density at theta0); scenario key calibration.noise.temperature");
  sub->add_option(
      "--antialias", o->antialias,
      "noise: the sensor's anti-alias filter, ORDER,BANDWIDTH_HZ,PHYSICS_RATE_HZ (Butterworth order 1 or "
      "2, -3 dB frequency, the rate it runs at: a whole multiple of the sample rate), or 0 for none; N "
      "is then estimated from whitened residuals (default: the --schedule scenario's sensor.antialias)");
  sub->add_flag("--tumble-asymmetry", o->tumble_asymmetry,
                "ieee1293_tumble: fit the scale asymmetry dK1_j too (a |cos theta| column per in-plane axis; "
                "refused by name when the positions cannot separate it from K2, e.g. 6 or fewer positions)");
  sub->add_option("--set", o->sets, "override a key of the --schedule scenario: key.path=value (repeatable)")
      ->expected(1)
      ->take_all();
  sub->add_option("--injected", o->injected,
                  "injected.yaml to compare with (default: injected.yaml beside the data)");
  sub->add_option("--out,-o", o->out, "output directory")->required();
  sub->add_option("--gravity-mps2", o->gravity_mps2, "local gravity (default 9.80665 or the scenario's)");
  sub->add_option("--window-s", o->window_s, "detector window (default 0.5 or the scenario's)");
  sub->add_option("--min-interval-s", o->min_interval_s, "shortest static interval kept");
  sub->add_option("--trim-s", o->trim_s, "cut from both ends of each interval");
  sub->add_option("--threshold-factor", o->threshold_factor, "detector threshold factor (0 = automatic)");
  sub->add_flag("--no-plots", o->no_plots,
                "do not write the figures (intervals.* and residuals*: .dat/.gp/.png/.svg)");
  add_output_flags(sub, o->flags);
  sub->callback([&run, o] { run = [o] { return run_calibrate(*o); }; });
}

}  // namespace accelbench::app
