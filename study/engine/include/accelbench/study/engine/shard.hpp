#pragma once
// A shard of a Monte Carlo study: shard I of N runs a contiguous block of the trial indices.
//
//   shard I/N (1-based) of T trials runs trials [⌊(I−1)·T/N⌋, ⌊I·T/N⌋)
//
// Contiguous blocks (not strides) so that merging is a concatenation of the shards'
// trials.csv in shard order, which reproduces the single-process trial order exactly.
#include <cstdint>
#include <string>

namespace accelbench::study {

struct ShardSpec {
  int index = 1;  ///< 1-based
  int count = 1;
  bool whole() const { return count == 1; }
  /// First trial index of this shard out of `trials`.
  std::uint64_t begin(std::uint64_t trials) const;
  /// One past the last trial index of this shard.
  std::uint64_t end(std::uint64_t trials) const;
  std::string str() const { return std::to_string(index) + "/" + std::to_string(count); }
};

/// Parses "I/N" with 1 <= I <= N (whitespace not allowed). Throws Error naming the text
/// and what was expected.
ShardSpec parse_shard(const std::string& text);

}  // namespace accelbench::study
