#pragma once
// The forward model: true motion at the physics rate -> triad readings at the sensor rate.
//
// Stage order (sensor model spec, sections 2-4):
//  1. deterministic part per axis i (p = i+1, o = i+2 mod 3), M_S = I + M_dev,
//     K1_i = ‖row_i(M_S)‖, t_i = row_i(M_S)/K1_i, C_SB = exp([C_SB_rotvec]×):
//       f_i = f_B + α_B × r_i + ω_B × (ω_B × r_i)           (size effect; r_i = 0: f_i = f_B)
//       u_i = t_i · C_SB f_i
//       x_i = u_i + K2_i u_i² + K3_i u_i³ + Kip_i u_i u_p + Kio_i u_i u_o
//       y_i = K0_i + K1_i (1 + δK1_i sgn u_i) x_i + TB_i (θ−θ0) + K1_i TSF_i (θ−θ0) x_i
//  2. noise, per axis, discretised exactly at the rate r it is generated at
//     (r = f_s without anti-alias filter, the physics rate with it), Δ = 1/r:
//       white        σ_d = N √r · s_k,  s_k = 1 + c_u |u_i|/g + c_θ (θ−θ0)  (|s_k| scales the sd)
//       instability  b_{k+1} = φ b_k + B √(1−φ²) w_k,  φ = exp(−Δ/τ_c),  b_0 ~ N(0, B²)
//       random walk  r_{k+1} = r_k + K √Δ w_k,  r_0 = 0
//       turn-on      one N(0, σ_on²) draw per trial and axis, constant (see turn_on_bias)
//  3. anti-alias low-pass (Butterworth order 1 or 2, bilinear transform with prewarping,
//     started in its steady state for the first input) at the physics rate, then decimation
//     to f_s by taking every R-th sample, R = physics rate / f_s (an integer, else Error)
//  4. spikes: Poisson(rate) outliers of ±size on the sampled output (after the filter: an
//     outlier is one bad sample, not a filtered transient)
//  5. range: clip at ±range, bit i of `saturated` set for a clipped axis
//  6. quantization: y = LSB · round(y / LSB)
//  7. timestamps t_k = t0 + k R dt + j_k, j_k ~ N(0, σ_j²) truncated to ±0.45 period (redrawn,
//     so the stamps stay increasing); each sample dropped with probability p_drop
//  8. temperature (from the motion if it carries one, else the profile) sampled with the readings
//
// Without anti-alias filter the model is evaluated only at the output instants (index k R).
// Each random process has its own RandomStream (seed, trial, name, axis) with names
// "white", "instability", "random_walk", "turn_on", "spikes" (per axis), "jitter", "drops"
// (axis 0); disabled processes draw nothing. So a trial's readings are a pure function of
// (params, motion, seed, trial).
#include <array>
#include <cmath>
#include <cstdint>

#include "accelbench/model/linear.hpp"
#include "accelbench/model/params.hpp"
#include "accelbench/model/readings.hpp"
#include "accelbench/model/types.hpp"

namespace accelbench::model {

struct TrialKey {
  std::uint64_t seed = 1;
  std::uint64_t trial = 0;
};

/// Deterministic part (stage 1) with its derived matrices computed once. Templated on the
/// scalar so that estimators can evaluate it with ceres::Jet.
class DeterministicModel {
 public:
  explicit DeterministicModel(const Deterministic& d);

  /// y (sensor axes) for the specific force f_B, body rate/acceleration (size effect only)
  /// and temperature θ (°C). If u_out is given, the sensitive-axis inputs u are stored.
  template <class T>
  Eigen::Matrix<T, 3, 1> output(const Eigen::Matrix<T, 3, 1>& f_B, const Eigen::Matrix<T, 3, 1>& omega_B,
                                const Eigen::Matrix<T, 3, 1>& alpha_B, const T& theta_c,
                                Eigen::Matrix<T, 3, 1>* u_out = nullptr) const;

  /// True when only K0, M_dev and C_SB are set: y = M f_B + K0 exactly.
  bool is_linear() const { return linear_; }
  bool has_size_effect() const { return size_effect_; }
  /// M = (I + M_dev) C_SB, the linear part.
  const Mat3& M() const { return M_; }
  const Vec3& K0() const { return K0_; }
  /// T C_SB (rows: unit sensitive axes in body frame) and K1.
  const Mat3& TC() const { return TC_; }
  const Vec3& K1() const { return K1_; }

 private:
  Mat3 M_, TC_;
  Vec3 K0_, K1_, dK1_, K2_, K3_, Kip_, Kio_, TB_, TSF_;
  std::array<Vec3, 3> r_B_;
  double theta0_c_;
  bool linear_, size_effect_, nonlinear_, asym_, thermal_;
};

/// Stage 1 for one sample (convenience; builds a DeterministicModel each call).
template <class T>
Eigen::Matrix<T, 3, 1> deterministic_output(const Deterministic& d, const Eigen::Matrix<T, 3, 1>& f_B,
                                            const Eigen::Matrix<T, 3, 1>& omega_B,
                                            const Eigen::Matrix<T, 3, 1>& alpha_B, const T& temperature_c) {
  return DeterministicModel(d).output(f_B, omega_B, alpha_B, temperature_c);
}

/// The per-trial turn-on bias (stream "turn_on"); the effective bias truth of a trial is
/// K0 + turn_on_bias(p, key). Zero (and no draw) for axes with σ_on = 0.
Vec3 turn_on_bias(const SensorParams& p, TrialKey key);

/// The linear truth of one trial at temperature θ, what an estimator of y = M f + b should
/// recover: M = diag(1 + TSF (θ−θ0)) (I + M_dev) C_SB, b = K0 + turn-on + TB (θ−θ0).
/// (Nonlinear terms, asymmetry and size effect are not part of it.) Its intrinsic set is
/// intrinsic_of(linear_truth(...)).
LinearCalibration linear_truth(const SensorParams& p, TrialKey key, double temperature_c);
inline LinearCalibration linear_truth(const SensorParams& p, TrialKey key) {
  return linear_truth(p, key, p.det.theta0_c);
}

/// Temperature of the profile at time t_s from the start of the motion, °C.
double temperature_at(const TemperatureProfile& profile, double t_s);

/// The motion at the output instants only (every R-th sample), for a motion reused across
/// many trials: simulate_readings on it gives bit-identical readings, without the strided
/// reads of the physics-rate series. Returns the motion unchanged when the anti-alias filter
/// is on (it needs every physics sample). Validates p against the motion's rate.
MotionSeries decimate_for(const SensorParams& p, const MotionSeries& motion);

/// The whole forward model (stages 1-8). Throws Error for invalid parameters (validate) or a
/// motion series that does not fit them (sample rate not dividing the physics rate, missing
/// ω/α with a size effect, mismatched vector lengths).
Readings simulate_readings(const SensorParams& p, const MotionSeries& motion, TrialKey key);

/// Stage 5 on its own: clips every axis of r.y_mps2 at ±range_mps2 and sets bit i of
/// r.saturated (sized to the record) where axis i was clipped. Branch-free.
void clip_to_range(Readings& r, double range_mps2);

// ---------------------------------------------------------------------------------------------

template <class T>
Eigen::Matrix<T, 3, 1> DeterministicModel::output(const Eigen::Matrix<T, 3, 1>& f_B,
                                                  const Eigen::Matrix<T, 3, 1>& omega_B,
                                                  const Eigen::Matrix<T, 3, 1>& alpha_B, const T& theta_c,
                                                  Eigen::Matrix<T, 3, 1>* u_out) const {
  using V = Eigen::Matrix<T, 3, 1>;
  V u;
  if (!size_effect_) {
    u = TC_.template cast<T>() * f_B;
  } else {
    for (int i = 0; i < 3; ++i) {
      const V r = r_B_[static_cast<std::size_t>(i)].template cast<T>();
      const V f_i = f_B + alpha_B.cross(r) + omega_B.cross(omega_B.cross(r));
      u(i) = TC_.row(i).template cast<T>().dot(f_i.transpose());
    }
  }
  if (u_out) *u_out = u;
  const T dtheta = theta_c - T(theta0_c_);
  V y;
  for (int i = 0; i < 3; ++i) {
    const int p = (i + 1) % 3, o = (i + 2) % 3;
    T x = u(i);
    if (nonlinear_) x += u(i) * (K2_(i) * u(i) + K3_(i) * u(i) * u(i) + Kip_(i) * u(p) + Kio_(i) * u(o));
    T scale = T(K1_(i));
    if (asym_) {
      if (u(i) > T(0))
        scale *= T(1 + dK1_(i));
      else if (u(i) < T(0))
        scale *= T(1 - dK1_(i));
    }
    y(i) = T(K0_(i)) + scale * x;
    if (thermal_) y(i) += TB_(i) * dtheta + K1_(i) * TSF_(i) * dtheta * x;
  }
  return y;
}

}  // namespace accelbench::model
