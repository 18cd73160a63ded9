#pragma once
// Applying a --set override to the scenario's YAML tree, before the schema reads it (private:
// yaml-cpp is the loader's own dependency).
#include <yaml-cpp/yaml.h>

#include "accelbench/study/scenario/key_path.hpp"

namespace accelbench::study {

/// Sets the node at o.path to o.value_text parsed as YAML, creating missing maps and lists on
/// the way; a per-axis scalar indexed [0..2] is widened to [v, v, v] first. Throws Error naming
/// the expression when the value is not YAML, a step is not a map or list, or an index is out
/// of range.
void apply_override(YAML::Node root, const SetOverride& o);

}  // namespace accelbench::study
