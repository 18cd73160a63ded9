#pragma once
// What an accelerometer triad produces, and what a recorded file holds.
#include <cstdint>
#include <vector>

#include "accelbench/model/types.hpp"

namespace accelbench::model {

/// Sampled triad output at the sensor rate. y is in sensor axes, m/s².
struct Readings {
  double sample_rate_hz = 0.0;          ///< nominal rate (the mean rate for a recorded file)
  std::vector<std::int64_t> t_ns;       ///< sample timestamps (strictly increasing)
  std::vector<Vec3> y_mps2;             ///< raw readings per axis, m/s²
  std::vector<double> temperature_c;    ///< sensor temperature, °C (empty if unknown)
  std::vector<std::uint8_t> saturated;  ///< bit i set: axis i clipped at the range (empty if unknown)
  std::vector<Vec3> gyro_radps;         ///< body rate per sample, rad/s (empty: the recording has none)

  std::size_t size() const { return y_mps2.size(); }
};

/// True motion at the sensor, sampled at the physics rate: the forward model's input.
/// f_B is the specific force at the sensor point (lever arm included) in body axes;
/// omega_B / alpha_B are the body's angular rate and acceleration (for the size effect).
struct MotionSeries {
  std::int64_t t0_ns = 0;
  std::int64_t dt_ns = 1'000'000;  ///< physics step (1 kHz default)
  std::vector<Vec3> f_B_mps2;
  std::vector<Vec3> omega_B_radps;
  std::vector<Vec3> alpha_B_radps2;
  std::vector<double> temperature_c;  ///< optional; empty: the sensor's temperature profile applies

  std::size_t size() const { return f_B_mps2.size(); }
  double rate_hz() const { return 1e9 / static_cast<double>(dt_ns); }
};

}  // namespace accelbench::model
