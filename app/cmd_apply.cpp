// accelbench apply --calib RESULT.json|CALIB.imu_tk.calib --data FILE [--format euroc|imutk]
//                  [--units mps2|g|counts] [--rate HZ] --out FILE
// Corrected readings f = M^-1 (y - b), written in the EuRoC layout: specific force in m/s^2
// whatever the input unit (a calibration of counts maps counts to m/s^2), the file's timestamps
// (or --rate's), and the gyro columns of a EuRoC input passed through unchanged (zeros for imu_tk
// input, which has none).
#include <fmt/core.h>

#include <memory>

#include "accelbench/calib/apply.hpp"  // calib::apply is the correction itself; no study header wraps it
#include "accelbench/study/io/readings.hpp"
#include "accelbench/study/io/result.hpp"
#include "accelbench/study/io/writers.hpp"
#include "commands.hpp"
#include "data_input.hpp"

namespace accelbench::app {
namespace {

struct ApplyOptions {
  DataInput in;
  std::string calib, out;
};

int run_apply(const ApplyOptions& o) {
  const study::CalibrationFile cal = study::read_calibration(o.calib);
  const study::InputUnits units = o.in.input_units();
  // A calibration maps the unit it was fitted in: counts and m/s² cannot be mixed.
  if (cal.unit_known && cal.unit != units.unit)
    throw Error(o.calib + " maps readings in " + study::unit_label(cal.unit) + ", but " + o.in.data +
                " is read as " + study::unit_label(units.unit) + " (--units " + units.name +
                "): give --units " + (cal.unit == study::ReadingsUnit::counts ? "counts" : "mps2 or g"));
  const study::Recording rec = o.in.read_recording(false, true);
  print_read_notes("apply", o.in.data, rec);
  const model::Readings corrected = calib::apply(rec.readings, cal.linear);
  study::write_euroc_file(o.out, corrected, rec.gyro_radps.empty() ? nullptr : &rec.gyro_radps);
  fmt::print(
      "applied {} ({}) to {} samples of {} (readings in {}) -> {} (specific force in m/s^2, EuRoC layout, "
      "gyro columns {})\n",
      o.calib, cal.method, corrected.size(), o.in.data, study::unit_label(units.unit), o.out,
      rec.gyro_radps.empty() ? "0: the input has none" : "as in the input");
  return kExitOk;
}

}  // namespace

void register_apply(CLI::App& app, Runner& run) {
  auto o = std::make_shared<ApplyOptions>();
  auto* sub = app.add_subcommand(
      "apply", "apply a calibration result to readings: corrected specific force (EuRoC CSV)");
  sub->add_option(
         "--calib,-c", o->calib,
         "result JSON of `accelbench calibrate` (a method with a triad correction) or an imu_tk calibration "
         "file (<method>.imu_tk.calib, or imu_tk's own)")
      ->required();
  sub->add_option("--data,-d", o->in.data, "readings (EuRoC or imu_tk)")->required();
  o->in.add_options(sub, true, false);
  sub->add_option("--out,-o", o->out, "output file (EuRoC layout, m/s^2; gyro columns passed through)")
      ->required();
  sub->callback([&run, o] { run = [o] { return run_apply(*o); }; });
}

}  // namespace accelbench::app
