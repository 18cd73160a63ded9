#pragma once
// Keyed random streams: every random draw of the project comes from one of these.
//
//   key     = (seed, trial, stream name, axis)
//   h       = splitmix64 chain over (seed, trial, FNV-1a-64(stream), axis)
//   main    = four xoshiro256++ lanes (Blackman & Vigna 2021) read in turn: word k is lane
//             (k mod 4)'s output number ⌊k / 4⌋, so the lanes step together, in SIMD
//   fix     = one more xoshiro256++
//             the 5 × 256 bits of state are the next twenty splitmix64 outputs after h, lane 0
//             to 3, then fix
//   next_u64()  = main's next word
//   uniform()   = (next_u64() >> 11) · 2⁻⁵³ ∈ [0, 1)
//   normal()    = one ziggurat step (256 layers, ziggurat_tables.hpp) on w = next_u64():
//                 layer i = w & 255, sign = bit 8, U = (w >> 12) · 2⁻⁵² and x = U · X[i];
//                 x < X[i+1] is accepted at once (98.5 % of draws). Otherwise the wedge test,
//                 the tail, and any further steps draw from fix, so main moves by exactly one
//                 output a normal.
//
// None of this depends on the standard library's distributions, so a (seed, trial, stream,
// axis) gives the same sequence on every platform, thread and process. Streams of different
// keys start at independent points of xoshiro256++'s period of 2²⁵⁶ − 1, as its authors
// recommend seeding it (by splitmix64). Because main moves by one word a normal, fill_normal()
// draws a block's words first (four lanes at once) and transforms them after, the fast path.
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace accelbench::model {

/// splitmix64 finaliser (Steele, Lea, Flood 2014) of x + golden gamma.
std::uint64_t splitmix64(std::uint64_t x);
/// FNV-1a, 64 bit, of the bytes of s.
std::uint64_t fnv1a64(std::string_view s);
/// The 64-bit key hash of (seed, trial, stream, axis) that seeds a RandomStream.
std::uint64_t stream_key(std::uint64_t seed, std::uint64_t trial, std::string_view stream, int axis = 0);

/// xoshiro256++ (Blackman & Vigna, "Scrambled linear pseudorandom number generators", 2021).
struct Xoshiro256pp {
  std::uint64_t s[4];
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t operator()() {
    const std::uint64_t out = rotl(s[0] + s[3], 23) + s[0];
    const std::uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return out;
  }
};
class RandomStream {
 public:
  RandomStream(std::uint64_t seed, std::uint64_t trial, std::string_view stream, int axis = 0);

  /// Standard normal deviate N(0, 1).
  double normal();
  /// Uniform deviate in [0, 1) with 53 random bits.
  double uniform();
  /// Raw 64-bit engine output.
  std::uint64_t next_u64();

  /// out[k] = normal() for k < n (same values, same order as n calls of normal()).
  void fill_normal(double* out, std::size_t n);
  /// out[k] = sigma · normal() for k < n.
  void fill_normal(double* out, std::size_t n, double sigma);
  /// out[k] = uniform() for k < n.
  void fill_uniform(double* out, std::size_t n);

 private:
  /// out[k] = the next n words of main, in order.
  void draw_words(std::uint64_t* out, std::size_t n);

  /// lanes_[j][l]: word j of lane l's state.
  alignas(16) std::uint64_t lanes_[4][4];
  /// The four words of the lanes' last step; block_[used_..3] are main's next words.
  std::uint64_t block_[4];
  unsigned used_ = 4;
  Xoshiro256pp fix_;
};

}  // namespace accelbench::model
