#pragma once
// Text helpers for messages: the nearest valid name of a misspelt one; a message as a kind.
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

/// text with every number replaced by placeholder ("only 3 poses at 1.5e-06 s" -> "only # poses
/// at # s"), so messages that differ only in their numbers group as one kind. A number is a
/// digit run (with sign, point and exponent) not glued to a preceding letter, digit or '_':
/// names such as M01, gain0 or b2 stay as they are.
std::string mask_numbers(std::string_view text, std::string_view placeholder = "#");

}  // namespace accelbench::study
