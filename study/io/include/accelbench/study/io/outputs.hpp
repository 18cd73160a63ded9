#pragma once
// What each command writes at the top level of its --out (sys/output_dir.hpp decides from these
// what in an existing directory is the command's own, what --force removes and what is left
// alone), and the memory reading a data file takes.
#include <string>
#include <vector>

#include "accelbench/study/sys/memory.hpp"
#include "accelbench/study/sys/output_dir.hpp"

namespace accelbench::study {

/// run (and each shard, sweep point, regress study): trials.csv, summary.json, run_input.json,
/// the figures (hist_*, tilt.*) and the external estimators' .work.
const OutputKind& run_outputs();
/// sweep: sweep.csv and sweep_* figures; points/ is the sweep's own (each point a run directory
/// it reuses or replaces point by point), so it is kept for the same sweep.
const OutputKind& sweep_outputs();
/// merge: trials.csv and summary.json; the entries of a Slurm study (slurm/, logs/, shards/) are
/// left alone, as merge writes into that directory.
const OutputKind& merge_outputs();
/// slurm: slurm/, logs/, shards/, and what its merge job writes (trials.csv, summary.json).
const OutputKind& slurm_outputs();
/// regress: one run directory per scenario key.
OutputKind regress_outputs(const std::vector<std::string>& scenario_keys);
/// simulate: imu.csv, truth.csv, injected.yaml, schedule.csv, scenario.json, readings.*
const OutputKind& simulate_outputs();
/// calibrate: calibration.json, METHOD.json, METHOD.imu.yaml and METHOD.imu_tk.calib per method
/// (calib::extended_method_names()), intervals.*, residuals.*
const OutputKind& calibrate_outputs();
/// tilt: tilt.csv, tilt.json
/// design: schedule.csv, scenario.yaml, design.json, instructions.txt, verify/ (a study per
/// verified schedule), design_verify.{png,svg,gp,dat}
const OutputKind& design_outputs();
const OutputKind& tilt_outputs();
/// allan: allan.csv, allan.json, allan.*
const OutputKind& allan_outputs();

/// The memory `command` needs for its data files (missing ones are skipped), counted from the
/// files: per file its bytes (read whole) and per line (rows x bytes per row: the line kept as
/// text while parsing, the parsed sample, and what the command derives from each sample:
/// calibrate's detector statistics and plot data, apply's corrected copy and its CSV text, allan's
/// static part, tilt's calibrated copy). The rows are counted by reading the file in blocks.
MemoryEstimate data_memory_estimate(const std::string& command, const std::vector<std::string>& files);

/// check_memory(command, data_memory_estimate(command, files), memory_limit(max_memory)).
void check_data_memory(const std::string& command, const std::vector<std::string>& files,
                       const std::string& max_memory);

}  // namespace accelbench::study
