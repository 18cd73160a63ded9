#pragma once
// External estimator programs in a study (`external:NAME`).
//
// The scenario names a command line (calibration.external: [{name, command}]) with
// placeholders, substituted per trial:
//   {readings}  the trial's readings, EuRoC imu0/data.csv layout (ns, gyro columns 0, m/s²)
//   {schedule}  the nominal schedule as JSON: {"gravity_mps2": g, "poses": [{"up_B": [3],
//               "dwell_start_ns": …, "dwell_end_ns": …}]}
//   {out}       where the program writes its result JSON
//   {trial} {seed} {dir}  the trial index, the seed, the trial's scratch directory
//
// Nothing runs without the user's consent: a study whose methods name an external estimator is
// refused (require_external_consent, before anything is written) unless the user allowed it
// (--allow-external, RunOptions::allow_external).
//
// The command runs by argv, never through a shell: split_command_words (sys/quote.hpp) splits
// it into words (blanks, '…', "…", backslash; no expansion), and each placeholder is substituted
// inside its word by the raw value, which is never split or parsed again. A pipeline belongs in
// a script the command names. It runs through run_subprocess (sys/subprocess.hpp) in its
// own process group, stdin from /dev/null, stdout and stderr appended to {dir}/log.txt, with a
// time limit (calibration.external_timeout_s): on timeout the whole group gets SIGKILL, and
// what the program leaves running in its group when it exits is killed too. When the study's
// stop flag is set (SIGINT/SIGTERM under an InterruptGuard) the group gets SIGTERM, then
// SIGKILL, and the trial throws Interrupted (it is not a result: a resumed run runs it again).
// A non-zero exit, a signal, a timeout or an unreadable result is a failed trial with that
// reason; its scratch directory WORK/<file_name_component(method)>/<trial>/ (WORK is
// TrialContext::work_dir, DIR/.work in a study) is kept for inspection, a successful or
// interrupted trial's is removed.
//
// Result JSON, any of:
//  1. the bench's own result schema (accelbench calibrate): "parameters": {"M": [[3×3]],
//     "bias": [3]} and "std_errors" of the same shape (→ M00..M22, b0..b2), or only
//     "intrinsic": {"gain": [3], "axis_angles_deg": {"xy", "xz", "yz"}, "bias": [3]} with
//     "intrinsic_std_errors" (→ gain0..2, angle_xy..angle_yz in rad, b0..b2); an optional
//     "covariance": {"order": [names], "matrix": [[…]]} is used for NEES.
//  2. the flat form: {"parameters": {"<name>": value, …}, "std_errors": {"<name>": se, …}}
//     with the bench's parameter names, SI units (angles in rad).
// "known_poses": false in the result (or a name containing orientation_free) is not needed:
// the parameter names decide which truth and bound a result is compared with.
//
// An external estimator is an Estimator (estimator.hpp) and knows nothing of the registry;
// the registry (registry.cpp) asks external_estimator_for() for every name it resolves.
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "accelbench/calib/estimate.hpp"
#include "accelbench/model/readings.hpp"
#include "accelbench/study/engine/estimator.hpp"
#include "accelbench/study/scenario/scenario.hpp"

namespace accelbench::study {

/// The argv an external estimator's command runs as (see above): its words with the values
/// substituted raw. Throws
/// Error for an unknown placeholder or a command that split_command_words refuses.
std::vector<std::string> external_argv(const ExternalEstimatorSpec& spec,
                                       const std::vector<std::pair<std::string, std::string>>& values);

/// What each external method among methods would run, one line each: "external:NAME runs
/// PROGRAM (command: …)", PROGRAM being the first word. Methods not of the form
/// external:NAME, or naming no entry of calibration.external, run no program and are skipped.
std::vector<std::string> external_programs(const CalibrationConfig& calibration,
                                           const std::vector<std::string>& methods);

/// The consent check of every command that runs a study: throws Error, naming each method and
/// its program and saying how to allow them (--allow-external), when methods (empty: the
/// scenario's calibration.methods) run any external program and allowed is false. what names
/// the command in the message ("run", "sweep", …).
void require_external_consent(const CalibrationConfig& calibration, const std::vector<std::string>& methods,
                              bool allowed, const std::string& what);

/// Parses a result JSON of either form above; Error says what is missing.
calib::Estimate parse_external_result(const nlohmann::json& j, const std::string& method);

/// The Estimator (named name) that runs spec's program per trial. Throws Error for a timeout
/// that is not positive or a command with an unknown placeholder or that cannot be split.
std::shared_ptr<const Estimator> make_external_estimator(const std::string& name,
                                                         const ExternalEstimatorSpec& spec, double timeout_s);

/// The estimator for a method "external:NAME" from the scenario's calibration.external list
/// (listed as NAME or as external:NAME); nullptr when the method does not start with
/// "external:". Throws Error naming the defined ones when NAME is not listed.
std::shared_ptr<const Estimator> external_estimator_for(const std::string& method,
                                                        const std::vector<ExternalEstimatorSpec>& external,
                                                        double timeout_s);

/// EuRoC imu0/data.csv layout (the gyro columns hold 0: the rig's rate is not an input here).
void write_euroc_readings(const std::string& path, const model::Readings& readings);

}  // namespace accelbench::study
