#pragma once
// Readings synthesised for the calibrator tests: piecewise-constant specific force per pose,
// minimum-jerk rotations between poses, y = sensor(f) + σ·noise with model::RandomStream.
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/model/accelerometer.hpp"
#include "accelbench/model/linear.hpp"
#include "accelbench/model/readings.hpp"
#include "accelbench/model/rng.hpp"

namespace accelbench::calib::test {

inline const double kG = units::kStandardGravity_mps2;

/// The source paper's twenty dodecahedron directions (source-paper.md, case 3).
inline std::vector<Vec3> dodecahedron() {
  const double a = 0.577350269189626, b = 0.333333333333333, c = 0.745355992499930, d = 0.356822089773090,
               e = 0.872677996249965, f = 0.934172358962716, h = 0.127322003750035, q = 0.666666666666667;
  std::vector<Vec3> v = {{0, 0, 1},    {a, b, c},    {d, e, b},   {-d, e, b},  {-a, b, c},
                         {-f, -h, b},  {-f, h, -b},  {-a, c, -b}, {0, q, -c},  {a, c, -b},
                         {f, h, -b},   {f, -h, b},   {a, -c, b},  {0, -q, c},  {-a, -c, b},
                         {-d, -e, -b}, {-a, -b, -c}, {0, 0, -1},  {a, -b, -c}, {d, -e, -b}};
  for (auto& x : v) x.normalize();
  return v;
}

inline std::vector<Vec3> six_position() {
  return {Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitY(), Vec3::UnitZ(), -Vec3::UnitZ()};
}

/// N equally spaced directions in the xz plane (tumble about body y), starting at +z.
inline std::vector<Vec3> tumble(int n) {
  std::vector<Vec3> v;
  for (int k = 0; k < n; ++k) {
    const double th = 2 * units::kPi * k / n;
    v.emplace_back(std::sin(th), 0.0, std::cos(th));
  }
  return v;
}

/// Fibonacci sphere directions.
inline std::vector<Vec3> fibonacci(int n) {
  std::vector<Vec3> v;
  const double ga = units::kPi * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < n; ++k) {
    const double z = 1.0 - 2.0 * (k + 0.5) / n, r = std::sqrt(1 - z * z);
    v.emplace_back(r * std::cos(ga * k), r * std::sin(ga * k), z);
  }
  return v;
}

struct SynthSpec {
  std::vector<Vec3> up_B;
  double rate_hz = 100.0;
  double dwell_s = 5.0;
  double transition_s = 2.0;
  double rest_s = 2.0;       ///< initial rest at the first pose
  model::Deterministic det;  ///< the sensor's deterministic part
  Vec3 sigma_mps2 = Vec3::Zero();
  std::uint64_t seed = 1, trial = 0;
  double g = kG;
};

struct Synth {
  model::Readings readings;
  std::vector<NominalWindow> windows;  ///< the dwell windows (pose 0's includes no rest)
  std::vector<std::int64_t> static_begin_ns, static_end_ns;  ///< true static spans per pose
};

/// Unit vector from a to b along the great circle at fraction s (a stable axis for a flip).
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

inline Synth synthesize(const SynthSpec& spec) {
  Synth out;
  const model::DeterministicModel sensor(spec.det);
  const auto dt_ns = static_cast<std::int64_t>(std::llround(1e9 / spec.rate_hz));
  // Piecewise schedule: rest+dwell at pose 0, then (transition, dwell) per pose.
  struct Seg {
    std::int64_t t0, t1;
    int from, to;  // from == to: static
  };
  std::vector<Seg> segs;
  std::int64_t t = 0;
  const auto ns = [](double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); };
  for (std::size_t p = 0; p < spec.up_B.size(); ++p) {
    if (p == 0) {
      segs.push_back({t, t + ns(spec.rest_s + spec.dwell_s), 0, 0});
      out.windows.push_back({spec.up_B[0], t + ns(spec.rest_s), t + ns(spec.rest_s + spec.dwell_s)});
      out.static_begin_ns.push_back(t);
      t += ns(spec.rest_s + spec.dwell_s);
    } else {
      segs.push_back({t, t + ns(spec.transition_s), static_cast<int>(p - 1), static_cast<int>(p)});
      t += ns(spec.transition_s);
      segs.push_back({t, t + ns(spec.dwell_s), static_cast<int>(p), static_cast<int>(p)});
      out.windows.push_back({spec.up_B[p], t, t + ns(spec.dwell_s)});
      out.static_begin_ns.push_back(t);
      t += ns(spec.dwell_s);
    }
    out.static_end_ns.push_back(t);
  }
  const std::int64_t end = t;
  model::RandomStream rng[3] = {model::RandomStream(spec.seed, spec.trial, "white", 0),
                                model::RandomStream(spec.seed, spec.trial, "white", 1),
                                model::RandomStream(spec.seed, spec.trial, "white", 2)};
  out.readings.sample_rate_hz = spec.rate_hz;
  std::size_t seg = 0;
  for (std::int64_t tk = 0; tk < end; tk += dt_ns) {
    while (tk >= segs[seg].t1) ++seg;
    const Seg& s = segs[seg];
    Vec3 up;
    if (s.from == s.to) {
      up = spec.up_B[static_cast<std::size_t>(s.to)];
    } else {
      const double tau = static_cast<double>(tk - s.t0) / static_cast<double>(s.t1 - s.t0);
      const double mj = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
      up = slerp_dir(spec.up_B[static_cast<std::size_t>(s.from)], spec.up_B[static_cast<std::size_t>(s.to)],
                     mj);
    }
    const Vec3 f = spec.g * up;
    Vec3 y = sensor.output(f, Vec3::Zero().eval(), Vec3::Zero().eval(), 25.0);
    for (int i = 0; i < 3; ++i)
      if (spec.sigma_mps2(i) > 0) y(i) += spec.sigma_mps2(i) * rng[i].normal();
    out.readings.t_ns.push_back(tk);
    out.readings.y_mps2.push_back(y);
  }
  return out;
}

/// A defective but linear sensor used across the tests.
inline model::Deterministic linear_sensor() {
  model::Deterministic d;
  d.K0_mps2 = Vec3(0.05, -0.12, 0.08);
  d.M_dev << 0.004, 0.0021, -0.0013, 0.0, -0.006, 0.0032, 0.0, 0.0, 0.0075;
  d.M_dev(1, 0) = -0.0017;
  d.M_dev(2, 0) = 0.0009;
  d.M_dev(2, 1) = -0.0024;
  d.C_SB_rotvec_rad = Vec3(0.01, -0.02, 0.015);
  return d;
}

/// A table of interval means as detect_static reduces an interval: per direction n white-noise
/// samples of sd sigma (per axis) around model(g u), reduced to mean and population sd.
/// `model` is the sensor's response to the specific force (m/s² in, reading out).
inline CalibInput noisy_table(const std::function<Vec3(const Vec3&)>& model, const std::vector<Vec3>& dirs,
                              const Vec3& sigma, int n, std::uint64_t seed, std::uint64_t trial, bool with_up,
                              double g = kG) {
  CalibInput in;
  in.gravity_mps2 = g;
  model::RandomStream rng(seed, trial, "table");
  std::vector<double> buf(static_cast<std::size_t>(3 * n));
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    const Vec3 u = dirs[k].normalized();
    rng.fill_normal(buf.data(), buf.size(), 1.0);
    Vec3 sum = Vec3::Zero(), ss = Vec3::Zero();
    for (int j = 0; j < n; ++j) sum += Vec3(buf[3 * j], buf[3 * j + 1], buf[3 * j + 2]).cwiseProduct(sigma);
    const Vec3 mean_noise = sum / n;
    for (int j = 0; j < n; ++j)
      ss += (Vec3(buf[3 * j], buf[3 * j + 1], buf[3 * j + 2]).cwiseProduct(sigma) - mean_noise).cwiseAbs2();
    PoseObservation p;
    p.mean_mps2 = model(g * u) + mean_noise;
    p.sd_mps2 = (ss / n).cwiseSqrt();
    p.samples = n;
    p.t_ns = static_cast<std::int64_t>(k) * 10'000'000'000;  // one pose every 10 s
    if (with_up) p.up_B = u;
    in.poses.push_back(p);
  }
  return in;
}

inline CalibInput noisy_table(const model::LinearCalibration& truth, const std::vector<Vec3>& dirs,
                              double sigma, int n, std::uint64_t seed, std::uint64_t trial, bool with_up) {
  return noisy_table([&](const Vec3& f) { return truth.forward(f); }, dirs, Vec3::Constant(sigma), n, seed,
                     trial, with_up);
}

/// Every reading y' = a y + c: means a m + c, sd |a| sd (g and up_B unchanged).
inline CalibInput transformed(const CalibInput& in, double a, const Vec3& c) {
  CalibInput out = in;
  for (auto& p : out.poses) {
    p.mean_mps2 = a * p.mean_mps2 + c;
    p.sd_mps2 = std::abs(a) * p.sd_mps2;
  }
  return out;
}

/// A sensor whose rows are orthogonal (gains and a mounting rotation, no non-orthogonality):
/// the bias_gain rung is then the right model for orientation-free data.
inline model::LinearCalibration orthogonal_sensor() {
  model::LinearCalibration c;
  c.M = Vec3(1.004, 0.994, 1.0075).asDiagonal() * model::rotation_from_rotvec(Vec3(0.01, -0.02, 0.015));
  c.b_mps2 = Vec3(0.05, -0.12, 0.08);
  return c;
}

}  // namespace accelbench::calib::test
