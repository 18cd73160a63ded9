#pragma once
// A corpus of recordings as real sensors and loggers produce them, each with its known truth.
//
// The sensor is model/'s forward model (model::SensorParams, simulate_readings): bias K0, scale
// and non-orthogonality M_dev, a mounting rotation C_SB, white noise, range and quantisation
// (LSB = the ADC's step for counts), optional cross-coupling Kip/Kio (pose-dependent second-order
// terms). What the model does not cover is the motion and the logger, built here:
//
//   motion     per pose a dwell (bench: fixed; hand-held: 0.5–1 s pauses), minimum-jerk turns
//              between the poses' up directions; hand-held adds tremor throughout:
//                f_B = exp([δθ(t)]×) g u(t) + a(t),  δθ, a = sums of 8 sinusoids at 5–12 Hz,
//              each of rms `tremor_g` (g·rad for δθ), random phases (seeded);
//              a disturbed pose adds a smooth (Hann) specific-force bump of peak `bump_g` along
//              its up direction over the middle half of that dwell (slow enough that the
//              detector keeps the dwell as one interval: its mean is off, its variance is not).
//   encoding   EuRoC CSV (ns, gyro zeros, m/s²), whitespace text in g (`t ax ay az`), raw
//              counts c = y/LSB (+ 2^(bits−1) unsigned) in a text file (`t c0 c1 c2`).
//   clock      clean (t_k = k/f), jittered (model's timestamp jitter and drops), bursty host
//              stamps: true samples at f delivered in batches 50–500 ms apart, each batch
//              stamped from its arrival 2 ms apart (median step 2 ms).
//
// The truth is linear_truth of the sensor, in the file's units: counts scale M and b by 1/LSB
// and add the offset (its intrinsic set: gains in counts per m/s², bias in counts).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "accelbench/model/accelerometer.hpp"
#include "accelbench/model/linear.hpp"
#include "accelbench/model/misalignment.hpp"
#include "accelbench/model/rng.hpp"
#include "accelbench/model/rotation.hpp"
#include "support/normal_draws.hpp"

namespace accelbench::corpus {

namespace fs = std::filesystem;
inline constexpr double kG = units::kStandardGravity_mps2;

enum class Encoding { euroc_mps2, text_g, counts_unsigned, counts_signed };
enum class Clock { clean, jittered, bursty };

struct CaseSpec {
  std::string name;
  std::uint64_t seed = 1;
  std::vector<Vec3> up_B;  ///< the poses' up directions (sensor-body axes), in order
  bool hand_held = false;  ///< 0.5–1 s pauses with tremor instead of bench dwells
  double dwell_s = 3.0;    ///< bench dwell
  double move_s = 1.5;     ///< bench turn (hand-held: 0.6–1.2 s)
  double rest_s = 2.0;     ///< extra rest before the first pose's dwell
  double tremor_g = 0.01;  ///< hand-held tremor rms, rotation and acceleration each
  double noise_mg = 1.5;   ///< white-noise rms per axis at the output rate
  double rate_hz = 100.0;
  Encoding encoding = Encoding::euroc_mps2;
  int bits = 16;              ///< counts: ADC width
  double full_scale_g = 2.0;  ///< counts: ±range; LSB = full_scale_g g / 2^(bits−1)
  Clock clock = Clock::clean;
  int disturbed_pose = -1;            ///< index of the pose whose dwell gets a bump
  double bump_g = 0.002;              ///< along the pose's up: a press on the table, too slow to see
  double cross_coupling_per_g = 0.0;  ///< Kip = −2 Kio per g of input: x_i gains k u_i u_p / g
  int time_decimals = 6;              ///< text files: digits of the time in s
};

struct CaseTruth {
  model::SensorParams sensor;       ///< SI, as simulated
  model::LinearCalibration linear;  ///< in the file's units (m/s² or counts)
  model::Intrinsic intrinsic;       ///< of `linear`
  std::string units_option;         ///< what the user must say: "", "--units g", "--units counts"
  std::size_t samples = 0;
  std::size_t poses = 0;
};

// ---- directions --------------------------------------------------------------------------------

inline std::vector<Vec3> six_faces() {
  return {Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitY(), Vec3::UnitZ(), -Vec3::UnitZ()};
}

/// The cube's eight corner directions.
inline std::vector<Vec3> eight_directions() {
  std::vector<Vec3> v;
  for (int k = 0; k < 8; ++k) v.push_back(Vec3(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1).normalized());
  return v;
}

/// n directions uniform on the sphere (seeded).
inline std::vector<Vec3> random_directions(int n, std::uint64_t seed) {
  model::RandomStream rng(seed, 0, "corpus_directions");
  std::vector<Vec3> v;
  while (static_cast<int>(v.size()) < n) {
    const Vec3 d = test::normal_vec3(rng);
    if (d.norm() > 1e-3) v.push_back(d.normalized());
  }
  return v;
}

/// Each direction `repeats` times, shuffled (Fisher–Yates, seeded), no direction twice in a row.
inline std::vector<Vec3> shuffled_repeats(const std::vector<Vec3>& dirs, int repeats, std::uint64_t seed) {
  model::RandomStream rng(seed, 0, "corpus_shuffle");
  std::vector<Vec3> v;
  for (int r = 0; r < repeats; ++r) v.insert(v.end(), dirs.begin(), dirs.end());
  for (int attempt = 0; attempt < 100; ++attempt) {
    for (std::size_t i = v.size(); i > 1; --i)
      std::swap(v[i - 1], v[static_cast<std::size_t>(rng.uniform() * static_cast<double>(i))]);
    bool ok = true;
    for (std::size_t i = 1; i < v.size(); ++i) ok = ok && v[i].dot(v[i - 1]) < 0.99;
    if (ok) break;
  }
  return v;
}

/// Tilts each direction by a random angle of rms `sd_rad` (a hand placement is a few degrees off).
inline std::vector<Vec3> perturbed(std::vector<Vec3> dirs, double sd_rad, std::uint64_t seed) {
  model::RandomStream rng(seed, 0, "corpus_placement");
  for (Vec3& d : dirs) {
    const Vec3 w = sd_rad / std::sqrt(2.0) * test::normal_vec3(rng);
    d = (model::rotation_from_rotvec(w - w.dot(d) * d) * d).normalized();
  }
  return dirs;
}

// ---- the sensor --------------------------------------------------------------------------------

/// A MEMS-like defective triad: offsets of tens of mg, scale errors of ~1 %, non-orthogonality of
/// a few mrad, a mounting a degree or two off, seeded per case.
inline model::SensorParams sensor_of(const CaseSpec& c) {
  model::RandomStream rng(c.seed, 0, "corpus_sensor");
  model::SensorParams p;
  p.det.K0_mps2 = 0.4 * test::normal_vec3(rng);  // ~40 mg
  const Vec3 scale = 0.01 * test::normal_vec3(rng);
  model::AngleVector ang;
  for (int i = 0; i < 6; ++i) ang(i) = 0.004 * rng.normal();
  p.det.M_dev = model::M_dev_from_angles(scale, ang);
  p.det.C_SB_rotvec_rad = 0.02 * test::normal_vec3(rng);
  const double k = c.cross_coupling_per_g / kG;
  p.det.Kip_per_mps2 = Vec3::Constant(k);
  p.det.Kio_per_mps2 = Vec3::Constant(-0.5 * k);
  p.noise.noise_density_mps2_rthz = Vec3::Constant(c.noise_mg * units::kMilliG_mps2 / std::sqrt(c.rate_hz));
  p.acq.sample_rate_hz = c.rate_hz;
  const bool counts = c.encoding == Encoding::counts_signed || c.encoding == Encoding::counts_unsigned;
  if (counts) {
    const double half = std::ldexp(1.0, c.bits - 1);
    p.acq.resolution_mps2 = c.full_scale_g * kG / half;
    p.acq.range_mps2 = (half - 1) * p.acq.resolution_mps2;
  }
  if (c.clock == Clock::jittered) {
    p.acq.timestamp_jitter_s = 0.05 / c.rate_hz;  // 5 % of a period
    p.acq.drop_probability = 0.002;
  }
  return p;
}

inline bool is_counts(Encoding e) { return e == Encoding::counts_signed || e == Encoding::counts_unsigned; }

inline double counts_offset(const CaseSpec& c) {
  return c.encoding == Encoding::counts_unsigned ? std::ldexp(1.0, c.bits - 1) : 0.0;
}

// ---- the motion --------------------------------------------------------------------------------

/// A sum of 8 sinusoids at 5–12 Hz with random phases, rms `rms` (per component of a Vec3).
class Tremor {
 public:
  Tremor(std::uint64_t seed, const std::string& stream, double rms) {
    model::RandomStream rng(seed, 0, stream);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < kTerms; ++j) {
        w_[i][j] = 2 * units::kPi * (5.0 + 7.0 * rng.uniform());
        phase_[i][j] = 2 * units::kPi * rng.uniform();
      }
    amp_ = rms * std::sqrt(2.0 / kTerms);
  }
  Vec3 at(double t_s) const {
    Vec3 v = Vec3::Zero();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < kTerms; ++j) v(i) += std::sin(w_[i][j] * t_s + phase_[i][j]);
    return amp_ * v;
  }

 private:
  static constexpr int kTerms = 8;
  double w_[3][kTerms], phase_[3][kTerms], amp_ = 0;
};

inline Vec3 slerp_dir(const Vec3& a, const Vec3& b, double s) {
  Vec3 axis = a.cross(b);
  double angle = std::atan2(axis.norm(), a.dot(b));
  if (axis.norm() < 1e-9) {
    if (a.dot(b) > 0) return a;
    axis = a.unitOrthogonal();
    angle = units::kPi;
  }
  return Eigen::AngleAxisd(s * angle, axis.normalized()) * a;
}

/// The schedule: per pose its dwell [t0, t1) in s; turns fill the gaps.
struct Plan {
  std::vector<double> dwell_t0_s, dwell_t1_s;
  double end_s = 0;
};

inline Plan plan_of(const CaseSpec& c) {
  model::RandomStream rng(c.seed, 0, "corpus_plan");
  Plan p;
  double t = 0;
  for (std::size_t k = 0; k < c.up_B.size(); ++k) {
    if (k > 0) t += c.hand_held ? 0.6 + 0.6 * rng.uniform() : c.move_s;
    const double dwell = c.hand_held ? 0.5 + 0.5 * rng.uniform() : c.dwell_s;
    p.dwell_t0_s.push_back(t);
    t += dwell + (k == 0 ? c.rest_s : 0.0);
    p.dwell_t1_s.push_back(t);
  }
  p.end_s = t + (c.hand_held ? 0.5 : 0.0);
  return p;
}

/// The true specific force at the output instants t_k = k/f for k in [k0, k1).
inline model::MotionSeries motion_of(const CaseSpec& c, const Plan& plan, std::int64_t k0, std::int64_t k1) {
  const Tremor rot(c.seed, "corpus_tremor_rotation", c.hand_held ? c.tremor_g : 0.0);
  const Tremor acc(c.seed, "corpus_tremor_acceleration", c.hand_held ? c.tremor_g * kG : 0.0);
  model::MotionSeries m;
  m.dt_ns = static_cast<std::int64_t>(std::llround(1e9 / c.rate_hz));
  m.t0_ns = k0 * m.dt_ns;
  m.f_B_mps2.reserve(static_cast<std::size_t>(k1 - k0));
  std::size_t seg = 0;
  const std::size_t n = c.up_B.size();
  for (std::int64_t k = k0; k < k1; ++k) {
    const double t = static_cast<double>(k) / c.rate_hz;
    while (seg + 1 < n && t >= plan.dwell_t0_s[seg + 1]) ++seg;
    Vec3 up = c.up_B[seg];
    if (t >= plan.dwell_t1_s[seg] && seg + 1 < n) {  // turning to the next pose
      const double tau = (t - plan.dwell_t1_s[seg]) / (plan.dwell_t0_s[seg + 1] - plan.dwell_t1_s[seg]);
      up = slerp_dir(c.up_B[seg], c.up_B[seg + 1], tau * tau * tau * (10 - 15 * tau + 6 * tau * tau));
    }
    Vec3 f = kG * up;
    if (c.hand_held) f = model::rotation_from_rotvec(rot.at(t)) * f + acc.at(t);
    if (static_cast<int>(seg) == c.disturbed_pose) {
      const double a = plan.dwell_t0_s[seg], b = plan.dwell_t1_s[seg], q = (b - a) / 4;
      if (t > a + q && t < b - q)
        f += c.bump_g * kG * 0.5 * (1 - std::cos(2 * units::kPi * (t - a - q) / (2 * q))) * c.up_B[seg];
    }
    m.f_B_mps2.push_back(f);
  }
  return m;
}

// ---- the logger --------------------------------------------------------------------------------

/// Host stamps of a bursty logger for n samples at rate f: batches 50–500 ms apart, 2 ms steps.
inline std::vector<std::int64_t> bursty_stamps(std::size_t n, double rate_hz, std::uint64_t seed) {
  model::RandomStream rng(seed, 0, "corpus_bursts");
  std::vector<std::int64_t> t(n);
  std::size_t k = 0;
  double arrival_s = 0.05;
  while (k < n) {
    arrival_s += 0.05 + 0.45 * rng.uniform();
    // the samples taken up to the arrival (true times k/f), stamped on arrival, 2 ms apart
    std::int64_t stamp = units::s_to_ns(arrival_s);
    for (; k < n && static_cast<double>(k) / rate_hz < arrival_s - 0.004; ++k) {
      t[k] = stamp;
      stamp += 2'000'000;
    }
    arrival_s = std::max(arrival_s, units::ns_to_s(stamp - 2'000'000));  // the next batch after this one
  }
  return t;
}

inline void write_line(std::FILE* f, const CaseSpec& c, std::int64_t t_ns, const Vec3& y, double lsb,
                       double offset) {
  switch (c.encoding) {
    case Encoding::euroc_mps2:
      std::fprintf(f, "%lld,0,0,0,%.9g,%.9g,%.9g\n", static_cast<long long>(t_ns), y(0), y(1), y(2));
      break;
    case Encoding::text_g:
      std::fprintf(f, "%.*f %.8f %.8f %.8f\n", c.time_decimals, units::ns_to_s(t_ns), y(0) / kG, y(1) / kG,
                   y(2) / kG);
      break;
    default: {
      long long cnt[3];
      for (int i = 0; i < 3; ++i) cnt[i] = std::llround(y(i) / lsb + offset);
      std::fprintf(f, "%.*f %lld %lld %lld\n", c.time_decimals, units::ns_to_s(t_ns), cnt[0], cnt[1], cnt[2]);
    }
  }
}

/// Simulates the case and writes it to `file`; returns its truth. Long records are simulated
/// in chunks of 10⁶ samples (trial = chunk: independent noise), so memory stays small.
inline CaseTruth write_case(const CaseSpec& c, const fs::path& file) {
  CaseTruth truth;
  truth.sensor = sensor_of(c);
  truth.poses = c.up_B.size();
  const double lsb = truth.sensor.acq.resolution_mps2, offset = counts_offset(c);
  truth.linear = model::linear_truth(truth.sensor, model::TrialKey{c.seed, 0});
  if (is_counts(c.encoding)) {
    truth.linear.M /= lsb;
    truth.linear.b_mps2 = truth.linear.b_mps2 / lsb + Vec3::Constant(offset);
    truth.units_option = "--units counts";
  } else if (c.encoding == Encoding::text_g) {
    truth.units_option = "--units g";
  }
  truth.intrinsic = model::intrinsic_of(truth.linear);

  const Plan plan = plan_of(c);
  const auto n = static_cast<std::int64_t>(std::floor(plan.end_s * c.rate_hz));
  std::FILE* f = std::fopen(file.c_str(), "w");
  if (!f) throw Error("cannot write " + file.string());
  std::vector<char> buf(1 << 20);
  std::setvbuf(f, buf.data(), _IOFBF, buf.size());
  if (c.encoding == Encoding::euroc_mps2)
    std::fprintf(f,
                 "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
                 "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n");
  else
    std::fprintf(f, "# %s: t [s], then %s\n", c.name.c_str(),
                 c.encoding == Encoding::text_g ? "ax ay az [g]" : "raw counts x y z");
  std::vector<std::int64_t> host_stamps;
  if (c.clock == Clock::bursty) host_stamps = bursty_stamps(static_cast<std::size_t>(n), c.rate_hz, c.seed);
  const std::int64_t chunk = 1'000'000;
  for (std::int64_t k0 = 0; k0 < n; k0 += chunk) {
    const std::int64_t k1 = std::min(n, k0 + chunk);
    const model::Readings r =
        model::simulate_readings(truth.sensor, motion_of(c, plan, k0, k1),
                                 model::TrialKey{c.seed, static_cast<std::uint64_t>(k0 / chunk)});
    // a bursty logger's stamps replace the sensor's (no drops there: sample i is index k0 + i)
    for (std::size_t i = 0; i < r.size(); ++i)
      write_line(f, c, host_stamps.empty() ? r.t_ns[i] : host_stamps[static_cast<std::size_t>(k0) + i],
                 r.y_mps2[i], lsb, offset);
    truth.samples += r.size();
  }
  if (std::fclose(f) != 0) throw Error("cannot write " + file.string());
  return truth;
}

// ---- the corpus --------------------------------------------------------------------------------

/// File name of a case: the encoding's extension.
inline std::string file_name(const CaseSpec& c) {
  return c.name + (c.encoding == Encoding::euroc_mps2 ? ".csv" : ".txt");
}

/// The classes a calibrator is held against (each a few seconds of CI at most).
inline std::vector<CaseSpec> corpus_cases() {
  std::vector<CaseSpec> v;
  auto add = [&](CaseSpec c) { v.push_back(std::move(c)); };
  {  // six faces, each three times in random order, EuRoC in m/s², clean clock
    CaseSpec c;
    c.name = "six_faces_euroc";
    c.seed = 101;
    c.up_B = perturbed(shuffled_repeats(six_faces(), 3, c.seed), 0.03, c.seed);
    add(c);
  }
  {  // the cube's eight corners, text in g, jittered stamps with dropped samples
    CaseSpec c;
    c.name = "eight_directions_g";
    c.seed = 102;
    c.up_B = perturbed(eight_directions(), 0.03, c.seed);
    c.encoding = Encoding::text_g;
    c.clock = Clock::jittered;
    c.dwell_s = 4.0;
    add(c);
  }
  {  // 16 random directions, unsigned 16-bit counts (mid-scale offset), 16384 counts/g
    CaseSpec c;
    c.name = "random16_uint16";
    c.seed = 103;
    c.up_B = random_directions(16, c.seed);
    c.encoding = Encoding::counts_unsigned;
    c.bits = 16;
    add(c);
  }
  {  // 14 random directions, signed 16-bit counts, bursty host clock
    CaseSpec c;
    c.name = "random14_int16_bursty";
    c.seed = 104;
    c.up_B = random_directions(14, c.seed);
    c.encoding = Encoding::counts_signed;
    c.bits = 16;
    c.clock = Clock::bursty;
    c.dwell_s = 4.0;
    add(c);
  }
  {  // six faces twice, unsigned 12-bit (1024 counts/g, 1 mg noise ~ 1 LSB)
    CaseSpec c;
    c.name = "six_faces_uint12";
    c.seed = 105;
    c.up_B = perturbed(shuffled_repeats(six_faces(), 2, c.seed), 0.03, c.seed);
    c.encoding = Encoding::counts_unsigned;
    c.bits = 12;
    c.noise_mg = 1.5;
    add(c);
  }
  {  // 20 random directions, signed 12-bit, jittered
    CaseSpec c;
    c.name = "random20_int12_jittered";
    c.seed = 106;
    c.up_B = random_directions(20, c.seed);
    c.encoding = Encoding::counts_signed;
    c.bits = 12;
    c.clock = Clock::jittered;
    add(c);
  }
  {  // 24 random directions, unsigned 8-bit (64 counts/g: 15.6 mg LSB, 20 mg noise)
    CaseSpec c;
    c.name = "random24_uint8";
    c.seed = 107;
    c.up_B = random_directions(24, c.seed);
    c.encoding = Encoding::counts_unsigned;
    c.bits = 8;
    c.noise_mg = 20.0;
    c.dwell_s = 4.0;
    add(c);
  }
  {  // six faces three times, signed 8-bit
    CaseSpec c;
    c.name = "six_faces_int8";
    c.seed = 108;
    c.up_B = perturbed(shuffled_repeats(six_faces(), 3, c.seed), 0.03, c.seed);
    c.encoding = Encoding::counts_signed;
    c.bits = 8;
    c.noise_mg = 20.0;
    c.dwell_s = 4.0;
    add(c);
  }
  {  // hand-held: 0.5–1 s pauses with tremor, 24 directions, EuRoC
    CaseSpec c;
    c.name = "hand_held_random24";
    c.seed = 109;
    c.up_B = random_directions(24, c.seed);
    c.hand_held = true;
    c.tremor_g = 0.01;
    add(c);
  }
  {  // hand-held six faces twice, text in g
    CaseSpec c;
    c.name = "hand_held_six_faces_g";
    c.seed = 110;
    c.up_B = perturbed(shuffled_repeats(six_faces(), 2, c.seed), 0.05, c.seed);
    c.hand_held = true;
    c.tremor_g = 0.005;
    c.encoding = Encoding::text_g;
    add(c);
  }
  {  // one disturbed pose among 16 random directions
    CaseSpec c;
    c.name = "disturbed_pose_random16";
    c.seed = 111;
    c.up_B = random_directions(16, c.seed);
    c.dwell_s = 6.0;
    c.disturbed_pose = 7;
    add(c);
  }
  {  // cross-coupling (second order in the pose): chi2/dof >> 1
    CaseSpec c;
    c.name = "nonlinear_random24";
    c.seed = 112;
    c.up_B = random_directions(24, c.seed);
    c.cross_coupling_per_g = 4e-3;
    add(c);
  }
  return v;
}

/// The long record: 10 million samples of unsigned 16-bit counts at 1 kHz (30 poses, ~5.5 min
/// dwell each), short text lines.
inline CaseSpec ten_million_case() {
  CaseSpec c;
  c.name = "ten_million_uint16";
  c.seed = 199;
  c.up_B = random_directions(30, c.seed);
  c.rate_hz = 1000.0;
  c.encoding = Encoding::counts_unsigned;
  c.bits = 16;
  c.move_s = 2.0;
  c.dwell_s = (1e4 - 29 * c.move_s - c.rest_s) / 30.0;  // 10,000 s at 1 kHz
  c.time_decimals = 3;
  return c;
}

}  // namespace accelbench::corpus
