// Pose presets, explicit-list helpers and the expansion of a ScheduleSpec into unit directions.
#include "accelbench/sim/schedule.hpp"

#include <charconv>
#include <cmath>
#include <string_view>

#include "accelbench/model/rng.hpp"
#include "text.hpp"

namespace accelbench::sim {
namespace {

constexpr double kPi = units::kPi;

std::vector<Vec3> flip_1d() { return {Vec3(0, 0, 1), Vec3(0, 0, -1)}; }

// The paper's planar case: (gz, gx) = (1,0), (−1,0), (0,−1), (0,1) in the body x–z plane.
std::vector<Vec3> planar_4() { return {Vec3(0, 0, 1), Vec3(0, 0, -1), Vec3(-1, 0, 0), Vec3(1, 0, 0)}; }

std::vector<Vec3> six_position() {
  return {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(0, 0, 1), Vec3(0, 0, -1)};
}

// The paper's twenty positions in its order, written with exact constants (φ the golden ratio):
// 1/√3, 1/3, √5/3, 1/(√3 φ), φ²/3, φ/√3, 1/(3 φ²), 2/3. Each row is exactly unit; the printed
// table is these values rounded to 9 digits.
std::vector<Vec3> dodecahedron_20() {
  const double phi = (1.0 + std::sqrt(5.0)) / 2.0;
  const double a = 1.0 / std::sqrt(3.0);          // 0.577350269
  const double b = 1.0 / 3.0;                     // 0.333333333
  const double c = std::sqrt(5.0) / 3.0;          // 0.745355992
  const double d = 1.0 / (std::sqrt(3.0) * phi);  // 0.35682209
  const double e = phi * phi / 3.0;               // 0.872677996
  const double f = phi / std::sqrt(3.0);          // 0.934172359
  const double h = 1.0 / (3.0 * phi * phi);       // 0.127322004
  const double t = 2.0 / 3.0;                     // 0.666666667
  return {Vec3(0, 0, 1),    Vec3(a, b, c),    Vec3(d, e, b),   Vec3(-d, e, b),  Vec3(-a, b, c),
          Vec3(-f, -h, b),  Vec3(-f, h, -b),  Vec3(-a, c, -b), Vec3(0, t, -c),  Vec3(a, c, -b),
          Vec3(f, h, -b),   Vec3(f, -h, b),   Vec3(a, -c, b),  Vec3(0, -t, c),  Vec3(-a, -c, b),
          Vec3(-d, -e, -b), Vec3(-a, -b, -c), Vec3(0, 0, -1),  Vec3(a, -b, -c), Vec3(d, -e, -b)};
}

// Vertices (0, ±1, ±φ) and their cyclic permutations, normalised.
std::vector<Vec3> icosahedron_12() {
  const double phi = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> out;
  for (double s1 : {1.0, -1.0})
    for (double s2 : {1.0, -1.0}) {
      out.emplace_back(0.0, s1, s2 * phi);
      out.emplace_back(s1, s2 * phi, 0.0);
      out.emplace_back(s2 * phi, 0.0, s1);
    }
  for (Vec3& v : out) v.normalize();
  return out;
}

// N directions up_B(θ_k) = Rot(axis, θ_k)ᵀ u0, θ_k = 2πk/N: the body tumbles by +θ_k about its
// axis. u0 is the unit vector perpendicular to the axis closest to +z (+x if the axis is z).
std::vector<Vec3> tumble(int n, const Vec3& axis_B) {
  Vec3 u0 = Vec3::UnitZ() - axis_B.dot(Vec3::UnitZ()) * axis_B;
  if (u0.norm() < 1e-6) u0 = Vec3::UnitX() - axis_B.dot(Vec3::UnitX()) * axis_B;
  u0.normalize();
  std::vector<Vec3> out;
  for (int k = 0; k < n; ++k) {
    const double theta = 2.0 * kPi * k / n;
    Vec3 u = Eigen::AngleAxisd(theta, axis_B).toRotationMatrix().transpose() * u0;
    out.push_back(u.normalized());
  }
  return out;
}

// Golden-angle spiral: z_k = 1 − (2k + 1)/N, azimuth k · π(3 − √5).
std::vector<Vec3> fibonacci(int n) {
  const double golden_angle = kPi * (3.0 - std::sqrt(5.0));
  std::vector<Vec3> out;
  for (int k = 0; k < n; ++k) {
    const double z = 1.0 - (2.0 * k + 1.0) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double az = golden_angle * k;
    out.push_back(Vec3(r * std::cos(az), r * std::sin(az), z).normalized());
  }
  return out;
}

// Uniform on the sphere: a normalised standard-normal 3-vector from the keyed stream.
std::vector<Vec3> random_dirs(int n, std::uint64_t seed) {
  model::RandomStream rng(seed, 0, "sim.schedule.random_poses");
  std::vector<Vec3> out;
  while (static_cast<int>(out.size()) < n) {
    Vec3 v;
    v.x() = rng.normal();
    v.y() = rng.normal();
    v.z() = rng.normal();
    if (v.norm() > 1e-6) out.push_back(v.normalized());
  }
  return out;
}

// Parses the N of "<stem>_N"; returns -1 when name does not start with stem + '_'.
int parse_count(std::string_view name, std::string_view stem) {
  if (name.size() <= stem.size() + 1 || name.substr(0, stem.size()) != stem || name[stem.size()] != '_')
    return -1;
  const std::string_view digits = name.substr(stem.size() + 1);
  int n = 0;
  const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), n);
  if (ec != std::errc() || ptr != digits.data() + digits.size())
    throw Error("schedule.preset: '" + std::string(name) + "': the count after '" + std::string(stem) +
                "_' is not an integer");
  return n;
}

void check_count(std::string_view name, int n, int min_n) {
  constexpr int kMax = 100000;
  if (n < min_n || n > kMax)
    throw Error("schedule.preset: '" + std::string(name) + "': count " + std::to_string(n) + ", expected " +
                std::to_string(min_n) + " to " + std::to_string(kMax));
}

void check_unit(const Vec3& v, const std::string& field) {
  if (!v.allFinite()) throw Error(field + ": " + detail::str(v) + " is not finite");
  const double n = v.norm();
  if (std::abs(n - 1.0) > kUnitTolerance)
    throw Error(field + ": " + detail::str(v) + " has norm " + detail::num(n) +
                ", expected a unit vector (|norm - 1| <= 1e-6)");
}

std::vector<Vec3> preset_directions(const ScheduleSpec& spec, std::uint64_t seed) {
  const std::string& p = spec.preset;
  if (p == "flip_1d") return flip_1d();
  if (p == "planar_4") return planar_4();
  if (p == "six_position") return six_position();
  if (p == "dodecahedron_20") return dodecahedron_20();
  if (p == "icosahedron_12") return icosahedron_12();
  if (int n = parse_count(p, "tumble"); n >= 0) {
    check_count(p, n, 2);
    check_unit(spec.tumble_axis_B, "schedule.tumble_axis_B");
    return tumble(n, spec.tumble_axis_B.normalized());
  }
  if (int n = parse_count(p, "fibonacci"); n >= 0) {
    check_count(p, n, 2);
    return fibonacci(n);
  }
  if (int n = parse_count(p, "random"); n >= 0) {
    check_count(p, n, 1);
    return random_dirs(n, seed);
  }
  std::string names;
  for (const std::string& s : preset_names()) names += (names.empty() ? "" : ", ") + s;
  throw Error("schedule.preset: unknown preset '" + p + "', expected one of " + names);
}

}  // namespace

std::vector<std::string> preset_names() {
  return {"flip_1d",        "planar_4", "six_position", "dodecahedron_20",
          "icosahedron_12", "tumble_N", "fibonacci_N",  "random_N"};
}

std::vector<PoseSpec> expand_poses(const ScheduleSpec& spec, std::uint64_t seed) {
  std::vector<PoseSpec> out;
  if (!spec.preset.empty()) {
    if (!spec.poses.empty())
      throw Error("schedule: both preset '" + spec.preset + "' and an explicit list of " +
                  std::to_string(spec.poses.size()) + " poses given, expected one of them");
    for (const Vec3& u : preset_directions(spec, seed)) out.push_back(pose_from_up(u));
    return out;
  }
  if (spec.poses.empty()) throw Error("schedule.poses: empty list and no preset, expected at least one pose");
  out.reserve(spec.poses.size());
  for (std::size_t i = 0; i < spec.poses.size(); ++i) {
    const std::string at = "schedule.poses[" + std::to_string(i) + "]";
    PoseSpec p = spec.poses[i];
    check_unit(p.up_B, at + ".up_B");
    p.up_B.normalize();
    if (p.yaw_rad && !std::isfinite(*p.yaw_rad)) throw Error(at + ".yaw_rad: not finite");
    if (p.dwell_s && !(*p.dwell_s > 0.0 && std::isfinite(*p.dwell_s)))
      throw Error(at + ".dwell_s: " + detail::num(*p.dwell_s) + ", expected a positive duration");
    out.push_back(p);
  }
  return out;
}

PoseSpec pose_from_up(const Vec3& up_B) {
  PoseSpec p;
  p.up_B = up_B;
  return p;
}

Quat tilt_attitude(const Vec3& up_B) {
  const double pitch = std::atan2(-up_B.x(), std::hypot(up_B.y(), up_B.z()));
  const double roll = std::atan2(up_B.y(), up_B.z());
  return Quat(Eigen::AngleAxisd(pitch, Vec3::UnitY()) * Eigen::AngleAxisd(roll, Vec3::UnitX()));
}

Quat pose_attitude(const PoseSpec& pose) {
  const Quat tilt = tilt_attitude(pose.up_B.normalized());
  return (Quat(Eigen::AngleAxisd(pose.yaw_rad.value_or(0.0), Vec3::UnitZ())) * tilt).normalized();
}

Vec3 up_of(const Quat& q_WB) { return q_WB.conjugate() * Vec3::UnitZ(); }

PoseSpec pose_from_quaternion(const Quat& q_WB_in) {
  if (!q_WB_in.coeffs().allFinite() || q_WB_in.norm() < 1e-12)
    throw Error("pose quaternion: " + detail::str(q_WB_in.coeffs()) + " is zero or not finite");
  const Quat q_WB = q_WB_in.normalized();
  PoseSpec p;
  p.up_B = up_of(q_WB).normalized();
  // R_WB · tiltᵀ maps e_z to e_z, so it is a pure rotation about world z: that angle is the yaw.
  const Mat3 Rz = q_WB.toRotationMatrix() * tilt_attitude(p.up_B).toRotationMatrix().transpose();
  p.yaw_rad = std::atan2(Rz(1, 0), Rz(0, 0));
  return p;
}

PoseSpec pose_from_euler_zyx_deg(double yaw_deg, double pitch_deg, double roll_deg) {
  if (!std::isfinite(yaw_deg) || !std::isfinite(pitch_deg) || !std::isfinite(roll_deg))
    throw Error("pose euler_zyx_deg: angles must be finite");
  const double k = units::kDegToRad;
  const Quat q =
      Quat(Eigen::AngleAxisd(yaw_deg * k, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch_deg * k, Vec3::UnitY()) *
           Eigen::AngleAxisd(roll_deg * k, Vec3::UnitX()));
  return pose_from_quaternion(q);
}

}  // namespace accelbench::sim
