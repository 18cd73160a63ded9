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

/// The method names a scenario may list (calibrators), besides "external:NAME".
const std::vector<std::string>& known_method_names();

}  // namespace accelbench::study
