#include "accelbench/model/rng.hpp"

#include <cmath>
#include <cstring>

#include "accelbench/model/ziggurat_tables.hpp"

namespace accelbench::model {
namespace {

using namespace ziggurat;

// Two xoshiro256++ lanes, one per element (GCC's vector extensions; one SSE2 register a word).
using U64x2 = std::uint64_t __attribute__((vector_size(16)));

// Two lanes of RandomStream's main engine, their state words in registers.
struct LanePair {
  U64x2 s0, s1, s2, s3;

  // Lanes first and first + 1 of state[j][lane].
  void load(const std::uint64_t (&state)[4][4], int first) {
    std::memcpy(&s0, &state[0][first], sizeof s0);
    std::memcpy(&s1, &state[1][first], sizeof s1);
    std::memcpy(&s2, &state[2][first], sizeof s2);
    std::memcpy(&s3, &state[3][first], sizeof s3);
  }
  void store(std::uint64_t (&state)[4][4], int first) const {
    std::memcpy(&state[0][first], &s0, sizeof s0);
    std::memcpy(&state[1][first], &s1, sizeof s1);
    std::memcpy(&state[2][first], &s2, sizeof s2);
    std::memcpy(&state[3][first], &s3, sizeof s3);
  }
  // One xoshiro256++ step of both lanes; their outputs into out[0], out[1].
  [[gnu::always_inline]] void step(std::uint64_t* out) {
    const U64x2 sum = s0 + s3;
    const U64x2 w = ((sum << 23) | (sum >> 41)) + s0;
    const U64x2 t = s1 << 17;
    s2 ^= s0;
    s3 ^= s1;
    s1 ^= s2;
    s0 ^= s3;
    s2 ^= t;
    s3 = (s3 << 45) | (s3 >> 19);
    std::memcpy(out, &w, sizeof w);
  }
};

// blocks steps of the four lanes of state[j][lane], their words into out[4 b .. 4 b + 3], the
// state in registers meanwhile (as two pairs).
[[gnu::always_inline]] inline void step_lanes(std::uint64_t (&state)[4][4], std::uint64_t* out,
                                              std::size_t blocks) {
  LanePair lo, hi;
  lo.load(state, 0);
  hi.load(state, 2);
  for (std::size_t b = 0; b < blocks; ++b) {
    lo.step(out + 4 * b);
    hi.step(out + 4 * b + 2);
  }
  lo.store(state, 0);
  hi.store(state, 2);
}

inline double to_unit(std::uint64_t x) { return static_cast<double>(x >> 11) * 0x1.0p-53; }

// (w >> 12) · 2⁻⁵² exactly: the 52 bits as the mantissa of a double in [1, 2), less 1.
inline double mantissa_unit(std::uint64_t w) {
  const std::uint64_t bits = 0x3ff0000000000000ULL | (w >> 12);
  double d;
  std::memcpy(&d, &bits, sizeof d);
  return d - 1.0;
}

// The ziggurat's fast step on w: x ≥ 0 in layer w & 255, accepted when below the next edge.
struct Step {
  unsigned layer;
  double x;
  bool accepted;
};
inline Step step(std::uint64_t w) {
  const unsigned i = static_cast<unsigned>(w & 0xff);
  const double x = mantissa_unit(w) * kZigX[i];
  return {i, x, x < kZigX[i + 1]};
}

// Bit 8 of w as the sign of x ≥ 0.
inline double with_sign(double x, std::uint64_t w) {
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  bits ^= (w << 55) & 0x8000000000000000ULL;
  std::memcpy(&x, &bits, sizeof x);
  return x;
}

// The rare rest of a step that was not accepted (|x| ≥ X[i+1]): the tail or the wedge test,
// then new steps until one is accepted, every draw from fix. Returns |normal|.
[[gnu::noinline]] double rejected(Xoshiro256pp& fix, Step s) {
  for (;;) {
    if (s.layer == 0) {
      // Marsaglia's tail beyond R: 1 − U ∈ (0, 1], so the logarithms are finite.
      double a, b;
      do {
        a = -std::log(1.0 - mantissa_unit(fix())) / kZigR;
        b = -std::log(1.0 - mantissa_unit(fix()));
      } while (b + b < a * a);
      return kZigR + a;
    }
    const unsigned i = s.layer;
    const double v = mantissa_unit(fix());
    // The chord through the wedge's corners is y = F[i] + t (F[i+1] − F[i]), t = 0 at X[i] and
    // 1 at X[i+1]. f lies below it where it is convex (x ≥ 1) and above it where it is concave
    // (x ≤ 1), so most of the wedge is decided without exp; the margin of 1e-9 keeps every such
    // decision the one the exp would take.
    const double t = (kZigX[i] - s.x) / (kZigX[i] - kZigX[i + 1]);
    const bool convex = kZigX[i + 1] >= 1.0, concave = kZigX[i] <= 1.0;
    if (concave && v < t - 1e-9) return s.x;
    if (!(convex && v > t + 1e-9)) {
      const double y = kZigF[i] + v * (kZigF[i + 1] - kZigF[i]);
      if (y < std::exp(-0.5 * s.x * s.x)) return s.x;
    }
    s = step(fix());
    if (s.accepted) return s.x;
  }
}

inline double normal_of(std::uint64_t w, Xoshiro256pp& fix) {
  const Step s = step(w);
  if (__builtin_expect(s.accepted, 1)) return with_sign(s.x, w);
  return with_sign(rejected(fix, s), w);
}

}  // namespace

std::uint64_t splitmix64(std::uint64_t x) {
  std::uint64_t z = x + 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::uint64_t fnv1a64(std::string_view s) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : s) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::uint64_t stream_key(std::uint64_t seed, std::uint64_t trial, std::string_view stream, int axis) {
  std::uint64_t h = splitmix64(seed);
  h = splitmix64(h ^ trial);
  h = splitmix64(h ^ fnv1a64(stream));
  h = splitmix64(h ^ static_cast<std::uint64_t>(static_cast<std::int64_t>(axis)));
  return h;
}

RandomStream::RandomStream(std::uint64_t seed, std::uint64_t trial, std::string_view stream, int axis) {
  // Expand the key into 5 × 256 bits by splitmix64: lanes 0 to 3, then fix. splitmix64(0) ≠ 0,
  // so no two consecutive words are zero and no engine starts in its one fixed point.
  std::uint64_t x = stream_key(seed, trial, stream, axis);
  for (int lane = 0; lane < 4; ++lane)
    for (auto& row : lanes_) {
      x = splitmix64(x);
      row[lane] = x;
    }
  for (auto& word : fix_.s) {
    x = splitmix64(x);
    word = x;
  }
}

void RandomStream::draw_words(std::uint64_t* out, std::size_t n) {
  std::size_t k = 0;
  while (k < n && used_ < 4) out[k++] = block_[used_++];
  if (k == n) return;
  const std::size_t blocks = (n - k) / 4;
  step_lanes(lanes_, out + k, blocks);
  k += 4 * blocks;
  if (k < n) {
    step_lanes(lanes_, block_, 1);
    used_ = 0;
    while (k < n) out[k++] = block_[used_++];
  }
}

std::uint64_t RandomStream::next_u64() {
  if (used_ == 4) {
    step_lanes(lanes_, block_, 1);
    used_ = 0;
  }
  return block_[used_++];
}

double RandomStream::normal() { return normal_of(next_u64(), fix_); }

double RandomStream::uniform() { return to_unit(next_u64()); }

// Two passes: main's words into out (the lanes alone in the loop), then each word transformed in
// place; the same values as n calls of normal().
void RandomStream::fill_normal(double* out, std::size_t n) { fill_normal(out, n, 1.0); }

void RandomStream::fill_normal(double* out, std::size_t n, double sigma) {
  static_assert(sizeof(double) == sizeof(std::uint64_t));
  auto* words = reinterpret_cast<std::uint64_t*>(out);
  draw_words(words, n);
  Xoshiro256pp fix = fix_;
  // Two words at a time, the fast step in SSE2 registers (the same operations as step() and
  // with_sign(), so the same bits); a pair with a rejection goes word by word, in order, so fix
  // is drawn from as by n calls of normal().
  using F64x2 = double __attribute__((vector_size(16)));
  const U64x2 one = {0x3ff0000000000000ULL, 0x3ff0000000000000ULL};
  const U64x2 sign_bit = {0x8000000000000000ULL, 0x8000000000000000ULL};
  const F64x2 sigma2 = {sigma, sigma};
  std::size_t k = 0;
  for (; k + 2 <= n; k += 2) {
    U64x2 w;
    std::memcpy(&w, out + k, sizeof w);
    const auto i0 = static_cast<unsigned>(w[0] & 0xff), i1 = static_cast<unsigned>(w[1] & 0xff);
    const U64x2 mantissa = (w >> 12) | one;
    F64x2 u;
    std::memcpy(&u, &mantissa, sizeof u);
    const F64x2 edge = {kZigX[i0], kZigX[i1]}, next = {kZigX[i0 + 1], kZigX[i1 + 1]};
    const F64x2 x = (u - 1.0) * edge;
    if (__builtin_expect(x[0] < next[0] && x[1] < next[1], 1)) {
      U64x2 bits;
      std::memcpy(&bits, &x, sizeof bits);
      bits ^= (w << 55) & sign_bit;
      F64x2 y;
      std::memcpy(&y, &bits, sizeof y);
      y *= sigma2;
      std::memcpy(out + k, &y, sizeof y);
    } else {
      out[k] = sigma * normal_of(w[0], fix);
      out[k + 1] = sigma * normal_of(w[1], fix);
    }
  }
  if (k < n) {
    std::uint64_t w;
    std::memcpy(&w, out + k, sizeof w);
    out[k] = sigma * normal_of(w, fix);
  }
  fix_ = fix;
}

void RandomStream::fill_uniform(double* out, std::size_t n) {
  auto* words = reinterpret_cast<std::uint64_t*>(out);
  draw_words(words, n);
  for (std::size_t k = 0; k < n; ++k) {
    std::uint64_t w;
    std::memcpy(&w, out + k, sizeof w);
    out[k] = to_unit(w);
  }
}

}  // namespace accelbench::model
