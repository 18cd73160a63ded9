// accelbench tilt --calib RESULT.json|CALIB.imu_tk.calib --data FILE [--units mps2|g|counts] [--rate HZ]
//                 [--keep-stamps] [--truth truth.csv] [--out DIR]
// The paper's inverse problem: roll and pitch per static interval from the raw and the
// calibrated readings, and the tilt error before and after calibration when the truth is known
// (truth.csv beside the data, or --truth). Tilt error = angle between the estimated and the true
// gravity direction in body axes.
#include <fmt/core.h>

#include <filesystem>
#include <memory>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/study/io/outputs.hpp"
#include "accelbench/study/io/result.hpp"
#include "accelbench/study/io/tilt_report.hpp"  // also calib::detect_static, via calib/intervals.hpp
#include "accelbench/study/io/writers.hpp"
#include "accelbench/study/sys/atomic_write.hpp"
#include "commands.hpp"
#include "data_input.hpp"
#include "output_flags.hpp"

namespace accelbench::app {
namespace fs = std::filesystem;
namespace {

struct TiltOptions {
  DataInput in;
  std::string calib, truth, out;
  double window_s = 0.0, min_interval_s = 0.0, trim_s = -1.0;
  OutputFlags flags;
};

int run_tilt(const TiltOptions& o) {
  study::check_data_memory("tilt", {o.in.data, o.in.given_or_beside(o.truth, "truth.csv")},
                           o.flags.max_memory);
  const study::CalibrationFile cal = study::read_calibration(o.calib);
  const study::InputUnits units = o.in.input_units();
  if (cal.unit_known && cal.unit != units.unit)
    throw Error(o.calib + " maps readings in " + study::unit_label(cal.unit) + ", but " + o.in.data +
                " is read as " + study::unit_label(units.unit) + " (--units " + units.name + ")");
  const study::Recording rec = o.in.read_recording(true);
  print_read_notes("tilt", o.in.data, rec);
  const model::Readings& raw = rec.readings;
  calib::DetectorConfig det;
  if (o.window_s > 0) det.window_s = o.window_s;
  if (o.min_interval_s > 0) det.min_interval_s = o.min_interval_s;
  if (o.trim_s >= 0) det.trim_s = o.trim_s;
  const auto intervals = calib::detect_static(raw, det);

  std::optional<study::TruthTable> truth;
  const std::string truth_path = o.in.given_or_beside(o.truth, "truth.csv");
  if (!truth_path.empty()) truth = study::read_truth_csv(truth_path);
  const study::TiltReport rep = study::tilt_report(intervals, cal.linear, truth ? &*truth : nullptr);

  fmt::print("{} ({}) on {}: {} static intervals{}\n", o.calib, cal.method, o.in.data, intervals.size(),
             truth ? ", truth from " + truth_path
                   : std::string(" (no truth: give --truth truth.csv for tilt errors)"));
  fmt::print("  {:>3} {:>9} {:>9} {:>10} {:>10} {:>10} {:>10}{}\n", "#", "start_s", "end_s", "roll_raw",
             "pitch_raw", "roll_cal", "pitch_cal",
             truth ? fmt::format(" {:>10} {:>10} {:>11} {:>11}", "roll_true", "pitch_true", "err_before",
                                 "err_after")
                   : "");
  for (const study::TiltRow& r : rep.rows) {
    const std::string extra =
        r.truth ? fmt::format(" {:>10.4f} {:>10.4f} {:>11.4f} {:>11.4f}", r.truth->roll_true_deg,
                              r.truth->pitch_true_deg, r.truth->error_before_deg, r.truth->error_after_deg)
                : "";
    fmt::print("  {:>3} {:>9.3f} {:>9.3f} {:>10.4f} {:>10.4f} {:>10.4f} {:>10.4f}{}\n", r.interval, r.start_s,
               r.end_s, r.roll_raw_deg, r.pitch_raw_deg, r.roll_cal_deg, r.pitch_cal_deg, extra);
  }
  if (rep.rms_before_deg)
    fmt::print("tilt error rms over {} intervals: before calibration {:.4f} deg, after {:.4f} deg\n",
               rep.rows.size(), *rep.rms_before_deg, *rep.rms_after_deg);
  if (units.unit == study::ReadingsUnit::counts)
    fmt::print(
        "note: the raw roll and pitch are of the readings in counts, ADC offset included: only the "
        "calibrated "
        "ones are tilts\n");
  if (!calib::needs_known_poses(cal.method))
    fmt::print(
        "note: {} calibrates in the triad's own frame; its tilt is relative to that frame, not "
        "the body's\n",
        cal.method);
  if (!o.out.empty()) {
    const study::OutputDir out_dir =
        open_output_dir(o.flags, o.out, study::tilt_outputs(), {o.in.data, o.calib, truth_path});
    study::write_file_atomic((fs::path(o.out) / "tilt.csv").string(), study::tilt_csv(rep));
    study::write_file_atomic((fs::path(o.out) / "tilt.json").string(),
                             study::tilt_json(rep, o.calib, cal.method, o.in.data).dump(2) + "\n");
    fmt::print("wrote {}/tilt.csv and tilt.json\n", o.out);
  }
  return kExitOk;
}

}  // namespace

void register_tilt(CLI::App& app, Runner& run) {
  auto o = std::make_shared<TiltOptions>();
  auto* sub = app.add_subcommand(
      "tilt",
      "roll and pitch per static interval, tilt error before/after calibration when the truth is known");
  sub->add_option("--calib,-c", o->calib,
                  "result JSON of `accelbench calibrate` or an imu_tk calibration file")
      ->required();
  sub->add_option("--data,-d", o->in.data, "readings (EuRoC or imu_tk)")->required();
  o->in.add_options(sub, true, true);
  sub->add_option("--truth", o->truth, "truth.csv (default: truth.csv beside the data, if any)");
  sub->add_option("--out,-o", o->out, "also write DIR/tilt.csv and DIR/tilt.json");
  sub->add_option("--window-s", o->window_s, "detector window");
  sub->add_option("--min-interval-s", o->min_interval_s, "shortest static interval kept");
  sub->add_option("--trim-s", o->trim_s, "cut from both ends of each interval");
  add_output_flags(sub, o->flags);
  sub->callback([&run, o] { run = [o] { return run_tilt(*o); }; });
}

}  // namespace accelbench::app
