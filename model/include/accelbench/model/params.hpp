#pragma once
// Parameters of the defect-injected accelerometer triad. All deviations zero = ideal sensor.
//
// Per axis i (sensor model spec, section 2), with f_B the true specific force at the sensor:
//
//   u   = T · C_SB · f_B                                   T rows: unit sensitive directions in S
//   x_i = u_i + K2_i u_i² + K3_i u_i³ + Kip_i u_i u_p + Kio_i u_i u_o
//   y_i = K0_i + K1_i (1 + δK1_i sgn u_i) x_i + TB_i (θ−θ0) + K1_i TSF_i (θ−θ0) x_i
//         + noise_i + acquisition (anti-alias filter, clip at ±range, quantize to LSB)
//
// The triad's linear part is M_S = I + M_dev (sensor frame): K1_i = ‖row_i(M_S)‖ and
// T = diag(1/K1) M_S, so any scale/misalignment convention maps onto M_dev
// (see misalignment.hpp). With only K0, M_dev and C_SB set this is y = M f_B + b with
// M = M_S C_SB, b = K0: the 12-parameter linear model.
// For axis i, the pendulous and output axes are p = (i+1) mod 3 and o = (i+2) mod 3.
#include <array>
#include <limits>
#include <string>
#include <vector>

#include "accelbench/model/types.hpp"

namespace accelbench::model {

/// Deterministic defects (spec section 2). Units in the names; zero = off.
struct Deterministic {
  Vec3 K0_mps2 = Vec3::Zero();          ///< bias
  Mat3 M_dev = Mat3::Zero();            ///< scale and misalignment: M_S = I + M_dev (dimensionless)
  Vec3 C_SB_rotvec_rad = Vec3::Zero();  ///< mounting rotation, C_SB = exp([v]×) maps body to sensor axes
  Vec3 dK1_asym = Vec3::Zero();         ///< scale asymmetry δK1 (dimensionless)
  Vec3 K2_per_mps2 = Vec3::Zero();      ///< second-order nonlinearity, 1/(m/s²)
  Vec3 K3_per_mps2sq = Vec3::Zero();    ///< third-order nonlinearity, 1/(m/s²)²
  Vec3 Kip_per_mps2 = Vec3::Zero();     ///< cross-coupling with the pendulous axis, 1/(m/s²)
  Vec3 Kio_per_mps2 = Vec3::Zero();     ///< cross-coupling with the output axis, 1/(m/s²)
  Vec3 TB_mps2_per_K = Vec3::Zero();    ///< temperature bias coefficient
  Vec3 TSF_per_K = Vec3::Zero();        ///< temperature scale-factor coefficient
  double theta0_c = 25.0;               ///< reference temperature of TB, TSF
  /// Size effect: each axis's own offset from the sensor point, body axes (Kalibr's
  /// scale-misalignment-size-effect). Axis i sees f_B + α×r_i + ω×(ω×r_i).
  std::array<Vec3, 3> size_effect_r_B_m = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
};

/// Noise processes (spec section 3), per axis. Zero = off.
struct Stochastic {
  Vec3 noise_density_mps2_rthz = Vec3::Zero();  ///< white noise N; σ_d = N √f_s
  Vec3 bias_instability_mps2 = Vec3::Zero();    ///< Gauss–Markov σ (steady state) B
  Vec3 bias_instability_tau_s = Vec3::Zero();   ///< its correlation time; required when B > 0
  Vec3 random_walk_mps3_rthz = Vec3::Zero();    ///< bias random walk K: b += K √Δt w
  Vec3 turn_on_bias_sd_mps2 = Vec3::Zero();     ///< run-to-run bias, one draw per trial
  /// Noise that depends on orientation and temperature: σ_i ← σ_i (1 + c_u |u_i|/g + c_θ (θ−θ0)).
  Vec3 noise_orientation_coeff = Vec3::Zero();  ///< per g of input on the axis
  Vec3 noise_temperature_coeff_per_K = Vec3::Zero();
  double spike_rate_hz = 0.0;    ///< outliers: Poisson rate per axis
  double spike_size_mps2 = 0.0;  ///< outlier amplitude (sign random)
};

/// Temperature seen by the sensor when the motion carries none.
///   steps (a thermal chamber): set point c_j commanded at t_j; the sensor follows it to first
///   order, θ(t) = c_j + (θ(t_j) − c_j) exp(−(t − t_j)/τ) for t_j ≤ t < t_{j+1}, θ = start_c
///   before t_0 (τ = settle_tau_s; 0 = the set point at once).
struct TemperatureProfile {
  enum class Kind { constant, ramp, table, steps } kind = Kind::constant;
  double start_c = 25.0;          ///< constant value, ramp start, or the value before the first step
  double ramp_c_per_s = 0.0;      ///< ramp slope
  std::vector<double> table_t_s;  ///< table: times (s, increasing) ...; steps: the step times
  std::vector<double> table_c;    ///< ... and temperatures, linearly interpolated; steps: set points
  double settle_tau_s = 0.0;      ///< steps: first-order time constant of the sensor's temperature
};

/// Acquisition chain (spec section 4), applied in this order after the analog model.
struct Acquisition {
  double sample_rate_hz = 100.0;        ///< output rate; must divide the physics rate
  int antialias_order = 0;              ///< 0 = off, 1 or 2 (Butterworth) at the physics rate
  double antialias_bandwidth_hz = 0.0;  ///< -3 dB frequency
  double range_mps2 = std::numeric_limits<double>::infinity();  ///< clip at ±range, flag saturation
  double resolution_mps2 = 0.0;                                 ///< LSB; 0 = no quantization
  double timestamp_jitter_s = 0.0;                              ///< rms jitter of the recorded timestamps
  double drop_probability = 0.0;                                ///< probability that a sample is lost
};

struct SensorParams {
  Deterministic det;
  Stochastic noise;
  Acquisition acq;
  TemperatureProfile temperature;

  /// Throws Error naming the parameter and value for anything invalid (negative density,
  /// range <= 0, resolution < 0, tau <= 0 with B > 0, singular or non-finite M, ...).
  /// physics_rate_hz > 0 also checks that the sample rate divides it.
  void validate(double physics_rate_hz = 0.0) const;
};

}  // namespace accelbench::model
