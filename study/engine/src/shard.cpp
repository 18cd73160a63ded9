#include "accelbench/study/engine/shard.hpp"

#include <charconv>

#include "accelbench/model/types.hpp"

namespace accelbench::study {

namespace {
/// ⌊T·i/N⌋ without overflow: T = qN + r gives q·i + ⌊r·i/N⌋, and r·i < N² ≤ 10¹⁸.
std::uint64_t split_point(std::uint64_t trials, int i, int n) {
  const auto N = static_cast<std::uint64_t>(n), I = static_cast<std::uint64_t>(i);
  return (trials / N) * I + (trials % N) * I / N;
}
}  // namespace

std::uint64_t ShardSpec::begin(std::uint64_t trials) const { return split_point(trials, index - 1, count); }

std::uint64_t ShardSpec::end(std::uint64_t trials) const { return split_point(trials, index, count); }

namespace {
bool parse_positive(const std::string& s, int& out) {
  if (s.empty() || s.size() > 9) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && p == s.data() + s.size();
}
}  // namespace

ShardSpec parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  const auto bad = [&](const std::string& why) {
    return Error("--shard '" + text + "': " + why + " (expected I/N with 1 <= I <= N, e.g. 2/4)");
  };
  if (slash == std::string::npos) throw bad("no '/'");
  ShardSpec s;
  if (!parse_positive(text.substr(0, slash), s.index)) throw bad("shard index is not a positive integer");
  if (!parse_positive(text.substr(slash + 1), s.count)) throw bad("shard count is not a positive integer");
  if (s.count < 1) throw bad("shard count must be at least 1");
  if (s.index < 1 || s.index > s.count) throw bad("shard index out of range");
  return s;
}

}  // namespace accelbench::study
