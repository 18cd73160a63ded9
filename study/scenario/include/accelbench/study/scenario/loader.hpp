#pragma once
// Loading a scenario file: YAML with the unit in every key name, converted to SI once here.
//
// Every key, its unit and default is listed in docs/scenarios.md. Errors are accelbench::Error
// with the file, line and column, the key path, what was expected and, for a misspelt key,
// the nearest valid one:
//   "s.yaml: unknown key 'noise_densty_ug_rthz' at sensor.noise (line 14, col 5); did you mean
//    'noise_density_ug_rthz'?"
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "accelbench/model/params.hpp"
#include "accelbench/study/scenario/scenario.hpp"
#include "accelbench/study/sys/text.hpp"

namespace accelbench::study {

/// Loads and validates a scenario file. set_overrides are `key.path=value` expressions
/// (as given to --set), applied in order before validation; the value is parsed as YAML,
/// so `sensor.bias_mg=[1,2,3]` sets a list. An override of an unknown key is an error.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& set_overrides = {});

/// The same from text; source_name is used in messages (e.g. the file name).
Scenario load_scenario_text(const std::string& yaml_text, const std::string& source_name,
                            const std::vector<std::string>& set_overrides = {});

/// One element of a key path: a map key, or an index into a list (`poses[3]`, `bias_mg[1]`).
struct KeyPathElement {
  std::string key;        ///< empty for an index
  std::size_t index = 0;  ///< used when key is empty
  bool is_index() const { return key.empty(); }
};

/// A parsed `key.path=value` expression.
struct SetOverride {
  std::string expression;             ///< as given
  std::string path;                   ///< canonical key path, e.g. "schedule.poses[2].up"
  std::vector<KeyPathElement> elements;
  std::string value_text;             ///< right of the first '=' (parsed as YAML when applied)
};

/// Parses one `key.path=value` expression. Keys are [A-Za-z_][A-Za-z0-9_]*, joined by '.',
/// each optionally followed by [N] indices. Throws Error naming the expression and the
/// position of the fault. Total: never crashes on any input.
SetOverride parse_set_override(std::string_view expression);

/// Canonical path text of elements ("a.b[2].c").
std::string key_path_string(const std::vector<KeyPathElement>& elements);

/// Keys a Monte Carlo `draw:` section accepts (e.g. "sensor.bias_mg", "sensor.misalignment_deg").
std::vector<std::string> drawable_keys();

/// The sensor parameters of one Monte Carlo trial: scenario.sensor with every montecarlo draw
/// applied. Each draw uses its own stream RandomStream(seed, trial, "draw:" + draw.key).
/// (The turn-on bias is drawn by model::simulate_readings from the same (seed, trial).)
model::SensorParams sensor_for_trial(const Scenario& scenario, std::uint64_t trial);

/// Misalignment in the angle form (the form `misalignment_deg` uses), as a function:
///   angles_rad = [δxy, δxz, δyx, δyz, δzx, δzy], δij = tilt of axis i's sensitive direction
///   toward body axis j: n_i = normalize(e_i + tan δij e_j + tan δik e_k)
///   row_i(I + M_dev) = (1 + s_i) n_i,  s_i the scale-factor error (scale_ppm · 1e-6)
Mat3 M_dev_from_angles(const Vec3& scale, const Eigen::Matrix<double, 6, 1>& angles_rad);
/// The inverse of M_dev_from_angles (for any M_dev whose diagonal of I + M_dev is positive).
void angles_from_M_dev(const Mat3& M_dev, Vec3& scale, Eigen::Matrix<double, 6, 1>& angles_rad);

/// The method names a scenario may list (calibrators), besides "external:NAME".
const std::vector<std::string>& known_method_names();

}  // namespace accelbench::study
