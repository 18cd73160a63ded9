#pragma once
// What an estimated parameter's name means, beside calib::Estimate::names: its SI unit and the
// group it is reported in (tables, result files, sweeps and figures all ask here).
//   M<i><j>          scale (i = j) or misalignment (i ≠ j), dimensionless
//   b<i>, K0*        bias, m/s²
//   gain<i>          axis gain ‖row_i(M)‖, dimensionless
//   angle_*, alpha_*, delta*   angles, rad
//   K2*, Kip*, Kio*  second-order and cross-coupling coefficients, 1/(m/s²)
//   K3*              third-order coefficients, 1/(m/s²)²
//   N_*, B_*, K_*    noise density m/s²/√Hz, bias instability m/s², random walk m/s³/√Hz (noise.hpp)
//   Nu_*, Nt_*       the white noise's orientation (per g) and temperature (per K) coefficients
//   lever_*, size_*  lever arm and size-effect offsets (spin.hpp), m
//   TB*, TSF*        temperature bias (m/s²/K) and scale (1/K) coefficients; TBq*, TSFq* per K²
#include <string>
#include <string_view>

namespace accelbench::calib {

struct ParameterInfo {
  std::string unit;  ///< SI unit as printed ("m/s^2", "rad", "1", ...)
  /// "bias", "scale", "misalignment", "gain", "angle", "noise", "lever_arm", "size_effect" or "other"
  std::string group;
};

ParameterInfo parameter_info(std::string_view name);
inline std::string parameter_unit(std::string_view name) { return parameter_info(name).unit; }
inline std::string parameter_group(std::string_view name) { return parameter_info(name).group; }

}  // namespace accelbench::calib
