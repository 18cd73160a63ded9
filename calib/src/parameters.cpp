#include "accelbench/calib/parameters.hpp"

namespace accelbench::calib {

namespace {

bool starts(std::string_view s, std::string_view prefix) { return s.substr(0, prefix.size()) == prefix; }

std::string unit_of(std::string_view n) {
  // noise coefficients (noise.hpp): N_x white density, B_x bias instability, K_x random walk
  if (starts(n, "N_")) return "m/s^2/rtHz";
  if (starts(n, "Nu_")) return "1/g";  // orientation coefficient of the white noise (noise_scaling.hpp)
  if (starts(n, "Nt_")) return "1/K";  // its temperature coefficient
  if (starts(n, "B_")) return "m/s^2";
  if (starts(n, "K_")) return "m/s^3/rtHz";
  if (starts(n, "angle_") || starts(n, "alpha_") || starts(n, "delta")) return "rad";
  if (starts(n, "b") || starts(n, "K0")) return "m/s^2";
  if (starts(n, "K2") || starts(n, "Kip") || starts(n, "Kio")) return "1/(m/s^2)";
  if (starts(n, "K3")) return "1/(m/s^2)^2";
  if (starts(n, "lever_") || starts(n, "size_")) return "m";
  if (starts(n, "TSFq")) return "1/K^2";
  if (starts(n, "TSF")) return "1/K";
  if (starts(n, "TBq")) return "m/s^2/K^2";
  if (starts(n, "TB")) return "m/s^2/K";
  return "1";
}

std::string group_of(std::string_view n) {
  if (n.size() == 3 && n[0] == 'M') return n[1] == n[2] ? "scale" : "misalignment";
  if (n.size() == 2 && n[0] == 'b') return "bias";
  if (starts(n, "gain")) return "gain";
  if (starts(n, "angle_")) return "angle";
  if (starts(n, "N_") || starts(n, "B_") || starts(n, "K_") || starts(n, "Nu_") || starts(n, "Nt_"))
    return "noise";
  if (starts(n, "lever_")) return "lever_arm";
  if (starts(n, "size_")) return "size_effect";
  return "other";
}

}  // namespace

ParameterInfo parameter_info(std::string_view name) { return {unit_of(name), group_of(name)}; }

}  // namespace accelbench::calib
