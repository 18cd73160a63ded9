#pragma once
// Scenario key paths and the --set overrides written with them.
//
//   path      = key { "." key | "[" N "]" },  key = [A-Za-z_][A-Za-z0-9_]*,  N = 0 … 10⁶
//   override  = path "=" value                value: YAML text (the first '=' splits)
//   e.g. "schedule.poses[2].up=[0,0,1]", "sensor.bias_mg[1]=0.5"
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace accelbench::study {

/// One element of a key path: a map key, or an index into a list (`poses[3]`, `bias_mg[1]`).
struct KeyPathElement {
  std::string key;        ///< empty for an index
  std::size_t index = 0;  ///< used when key is empty
  bool is_index() const { return key.empty(); }
};

/// A parsed `key.path=value` expression.
struct SetOverride {
  std::string expression;  ///< as given
  std::string path;        ///< canonical key path, e.g. "schedule.poses[2].up"
  std::vector<KeyPathElement> elements;
  std::string value_text;  ///< right of the first '=' (parsed as YAML when applied)
};

/// Parses one `key.path=value` expression. Keys are [A-Za-z_][A-Za-z0-9_]*, joined by '.',
/// each optionally followed by [N] indices. Throws Error naming the expression and the
/// position of the fault. Total: never crashes on any input.
SetOverride parse_set_override(std::string_view expression);

/// Canonical path text of elements ("a.b[2].c").
std::string key_path_string(const std::vector<KeyPathElement>& elements);

}  // namespace accelbench::study
