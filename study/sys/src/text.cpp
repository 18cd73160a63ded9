#include "accelbench/study/sys/text.hpp"

#include <algorithm>
#include <cctype>
#include <limits>

namespace accelbench::study {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string nearest_key(std::string_view key, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(key, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  const std::size_t limit = std::max<std::size_t>(2, key.size() / 3);
  return best_d <= limit ? best : std::string();
}

namespace {
bool word_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }
bool digit(char c) { return c >= '0' && c <= '9'; }

/// The end of a number (sign, digits, fraction, exponent) starting at i, or i when none does.
std::size_t number_end(std::string_view s, std::size_t i) {
  std::size_t j = i;
  if (j < s.size() && (s[j] == '-' || s[j] == '+')) ++j;
  const std::size_t m = j;
  while (j < s.size() && digit(s[j])) ++j;
  if (j + 1 < s.size() && s[j] == '.' && digit(s[j + 1])) {
    ++j;
    while (j < s.size() && digit(s[j])) ++j;
  }
  if (j == m) return i;
  if (j < s.size() && (s[j] == 'e' || s[j] == 'E')) {
    std::size_t k = j + 1;
    if (k < s.size() && (s[k] == '-' || s[k] == '+')) ++k;
    if (k < s.size() && digit(s[k])) {
      while (k < s.size() && digit(s[k])) ++k;
      j = k;
    }
  }
  return j;
}
}  // namespace

std::string mask_numbers(std::string_view s, std::string_view placeholder) {
  std::string out;
  std::size_t i = 0;
  while (i < s.size()) {
    const std::size_t j = (i == 0 || !word_char(s[i - 1])) ? number_end(s, i) : i;
    if (j == i) {
      out += s[i++];
    } else {
      out.append(placeholder);
      i = j;
    }
  }
  return out;
}

}  // namespace accelbench::study
