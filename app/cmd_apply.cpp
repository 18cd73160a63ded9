// accelbench apply --calib RESULT.json --data FILE [--format euroc|imutk] [--units g|mps2] --out FILE
// Corrected readings f = M^-1 (y - b), written in the EuRoC layout (m/s^2; gyro columns 0).
#include <fmt/core.h>

#include <memory>

#include "accelbench/calib/apply.hpp"  // calib::apply is the correction itself; no study header wraps it
#include "accelbench/study/io/outputs.hpp"
#include "accelbench/study/io/readings.hpp"
#include "accelbench/study/io/result.hpp"
#include "accelbench/study/io/writers.hpp"
#include "accelbench/study/sys/atomic_write.hpp"
#include "commands.hpp"
#include "data_input.hpp"
#include "output_flags.hpp"

namespace accelbench::app {
namespace {

struct ApplyOptions {
  DataInput in;
  std::string calib, out;
  OutputFlags flags;
};

int run_apply(const ApplyOptions& o) {
  study::check_output_file(o.out, {o.in.data, o.calib}, "apply");
  study::check_data_memory("apply", {o.in.data}, o.flags.max_memory);
  const study::CalibrationFile cal = study::read_result_json(o.calib);
  study::ReadReport rep;
  const model::Readings raw = o.in.read_readings(&rep);
  const model::Readings corrected = calib::apply(raw, cal.linear);
  study::write_file_atomic(o.out, study::euroc_csv(corrected));
  fmt::print("applied {} ({}) to {} samples of {} -> {}\n", o.calib, cal.method, corrected.size(), o.in.data, o.out);
  if (rep.skipped) fmt::print("skipped {} malformed line(s); first: {}\n", rep.skipped, rep.first_skipped.front());
  return kExitOk;
}

}  // namespace

void register_apply(CLI::App& app, Runner& run) {
  auto o = std::make_shared<ApplyOptions>();
  auto* sub = app.add_subcommand("apply", "apply a calibration result to readings: corrected specific force (EuRoC CSV)");
  sub->add_option("--calib,-c", o->calib, "result JSON of `accelbench calibrate` (a method with a triad correction)")->required();
  sub->add_option("--data,-d", o->in.data, "readings (EuRoC or imu_tk)")->required();
  sub->add_option("--format,-f", o->in.format, "euroc | imutk (default: detected)");
  sub->add_option("--units", o->in.units, "unit of the readings in the file: g | mps2 (default mps2)");
  sub->add_option("--out,-o", o->out, "output file (EuRoC layout, m/s^2)")->required();
  sub->add_flag("--skip-bad-lines", o->in.skip_bad_lines, "skip malformed data lines (counted) instead of failing");
  add_output_flags(sub, o->flags, "");
  sub->callback([&run, o] { run = [o] { return run_apply(*o); }; });
}

}  // namespace accelbench::app
