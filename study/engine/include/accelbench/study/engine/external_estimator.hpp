#pragma once
// External estimator programs in a study (`external:NAME`).
//
// The scenario names a command line (calibration.external: [{name, command}]) with
// placeholders, substituted per trial by shell-quoted paths:
//   {readings}  the trial's readings, EuRoC imu0/data.csv layout (ns, gyro columns 0, m/s²)
//   {schedule}  the nominal schedule as JSON: {"gravity_mps2": g, "poses": [{"up_B": [3],
//               "dwell_start_ns": …, "dwell_end_ns": …}]}
//   {out}       where the program writes its result JSON
//   {trial} {seed} {dir}  the trial index, the seed, the trial's scratch directory
// and run by /bin/sh -c through run_subprocess (sys/subprocess.hpp) in its own process group,
// stdin from /dev/null, stdout and stderr appended to {dir}/log.txt, with a time limit
// (calibration.external_timeout_s): on timeout the whole group gets SIGKILL, and what the
// program leaves running in its group when it exits is killed too. A non-zero exit, a signal,
// a timeout or an unreadable result is a failed trial with that reason.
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
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "accelbench/calib/estimate.hpp"
#include "accelbench/model/readings.hpp"
#include "accelbench/study/engine/estimator.hpp"

namespace accelbench::study {

/// Substitutes {name} placeholders by shell-quoted values; an unknown placeholder is an Error.
std::string substitute_placeholders(const std::string& command,
                                    const std::vector<std::pair<std::string, std::string>>& values);

/// Parses a result JSON of either form above; Error says what is missing.
calib::Estimate parse_external_result(const nlohmann::json& j, const std::string& method);

/// The Estimator that runs a program per trial. Throws Error for a timeout that is not
/// positive or a command with an unknown placeholder.
std::shared_ptr<const Estimator> make_external_estimator(const std::string& name, const std::string& command,
                                                         double timeout_s);

/// The estimator for a method "external:NAME" from the scenario's calibration.external list
/// of {name, command} (listed as NAME or as external:NAME); nullptr when the method does not
/// start with "external:". Throws Error naming the defined ones when NAME is not listed.
std::shared_ptr<const Estimator> external_estimator_for(
    const std::string& method, const std::vector<std::pair<std::string, std::string>>& external,
    double timeout_s);

/// EuRoC imu0/data.csv layout (the gyro columns hold 0: the rig's rate is not an input here).
void write_euroc_readings(const std::string& path, const model::Readings& readings);

}  // namespace accelbench::study
