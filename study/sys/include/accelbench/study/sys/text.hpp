#pragma once
// Text helpers for messages: the nearest valid name of a misspelt one.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace accelbench::study {

/// Levenshtein distance (insertions, deletions, substitutions of bytes).
std::size_t edit_distance(std::string_view a, std::string_view b);

/// The candidate nearest to key by edit distance, or "" when none is plausibly meant
/// (distance > max(2, |key|/3)).
std::string nearest_key(std::string_view key, const std::vector<std::string>& candidates);

}  // namespace accelbench::study
