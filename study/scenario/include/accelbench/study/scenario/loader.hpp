#pragma once
// Loading a scenario file: YAML with the unit in every key name, converted to SI once here.
//
// Every key, its unit and default is listed in docs/scenarios.md. Errors are accelbench::Error
// with the file, line and column, the key path, what was expected and, for a misspelt key,
// the nearest valid one:
//   "s.yaml: unknown key 'noise_densty_ug_rthz' at sensor.noise (line 14, col 5); did you mean
//    'noise_density_ug_rthz'?"
#include <string>
#include <vector>

#include "accelbench/model/params.hpp"
#include "accelbench/sim/schedule.hpp"
#include "accelbench/study/scenario/scenario.hpp"
#include "accelbench/study/sys/text.hpp"

namespace accelbench::study {

/// Loads and validates a scenario file. set_overrides are `key.path=value` expressions
/// (as given to --set, key_path.hpp), applied in order before validation; the value is parsed
/// as YAML, so `sensor.bias_mg=[1,2,3]` sets a list. An override of an unknown key is an error.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& set_overrides = {});

/// The same from text; source_name is used in messages (e.g. the file name).
Scenario load_scenario_text(const std::string& yaml_text, const std::string& source_name,
                            const std::vector<std::string>& set_overrides = {});

/// The bytes of a scenario file (Error naming the file when it cannot be read).
std::string read_scenario_text(const std::string& path);

/// The scenario text with the overrides applied and its schedule an explicit list of poses
/// (`up` and `dwell_s` each, in order): the schedule's preset, poses, dwell_s, spins and
/// tumble_axis are replaced, its other keys (transition_s, initial_rest_s, profile, ...) kept;
/// description replaced when not empty. YAML emitted by yaml-cpp (the input's comments are not
/// kept; every scalar of the input is written back as it was, quoted where YAML needs it).
/// Throws Error as load_scenario_text for bad text or overrides.
std::string scenario_text_with_poses(const std::string& yaml_text, const std::string& source_name,
                                     const std::vector<std::string>& set_overrides,
                                     const std::vector<sim::PoseSpec>& poses, const std::string& description);

/// A trial count given on the command line (what: "--trials"), held to the bounds of
/// montecarlo.trials: 1..kMaxTrials. Throws Error naming both otherwise.
void check_trial_count(long long trials, const std::string& what);

/// The method names a scenario may list (calibrators), besides "external:NAME".
const std::vector<std::string>& known_method_names();

}  // namespace accelbench::study
