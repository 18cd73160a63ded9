#pragma once
// Shared vocabulary: vector types, constants and unit conversions (SI inside the code).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace accelbench {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

/// Every library error: a message that names the parameter, file, line or key at fault.
/// Thrown by library code and caught at the study/ or app/ boundary: the library reports
/// errors, it never ends the process itself.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace units {
inline constexpr double kStandardGravity_mps2 = 9.80665;
inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;
inline constexpr double kMilliG_mps2 = 1e-3 * kStandardGravity_mps2;  // 1 mg
inline constexpr double kMicroG_mps2 = 1e-6 * kStandardGravity_mps2;  // 1 µg
inline constexpr std::int64_t kNsPerS = 1'000'000'000;
inline constexpr double ns_to_s(std::int64_t t_ns) { return static_cast<double>(t_ns) * 1e-9; }
/// Rounds to the nearest ns; durations are integers in the code, seconds only at the edge.
inline std::int64_t s_to_ns(double t_s) {
  return static_cast<std::int64_t>(t_s * 1e9 + (t_s >= 0 ? 0.5 : -0.5));
}
}  // namespace units

}  // namespace accelbench
