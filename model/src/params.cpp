#include "accelbench/model/params.hpp"

#include <Eigen/LU>
#include <cmath>
#include <sstream>

#include "accelbench/model/text.hpp"

namespace accelbench::model {
namespace {

// Rejected values with 17 digits: every double exactly.
std::string fmt_double(double v) { return num(v, 17); }

[[noreturn]] void fail(const std::string& name, const std::string& value, const std::string& expected) {
  throw Error("sensor parameter " + name + " = " + value + ": expected " + expected);
}

// Names are built only on failure: validate() runs once per simulated trial.
void require_finite(const char* name, double v) {
  if (!std::isfinite(v)) fail(name, fmt_double(v), "a finite number");
}

void require_finite(const char* name, const Vec3& v) {
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(v(i)))
      fail(std::string(name) + "[" + std::to_string(i) + "]", fmt_double(v(i)), "a finite number");
}

void require_nonnegative(const char* name, const Vec3& v) {
  require_finite(name, v);
  for (int i = 0; i < 3; ++i)
    if (v(i) < 0.0) fail(std::string(name) + "[" + std::to_string(i) + "]", fmt_double(v(i)), ">= 0");
}

}  // namespace

void SensorParams::validate(double physics_rate_hz) const {
  // Deterministic part.
  require_finite("det.K0_mps2", det.K0_mps2);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(det.M_dev(r, c)))
        fail("det.M_dev(" + std::to_string(r) + "," + std::to_string(c) + ")", fmt_double(det.M_dev(r, c)),
             "a finite number");
  const Mat3 M_S = Mat3::Identity() + det.M_dev;
  {
    // Singular when the smallest singular value is negligible relative to the largest:
    // use the determinant against the product of row norms (Hadamard's bound).
    const double det_M = M_S.determinant();
    double hadamard = 1.0;
    for (int r = 0; r < 3; ++r) hadamard *= M_S.row(r).norm();
    if (!(hadamard > 0.0) || !(std::abs(det_M) > 1e-9 * hadamard)) {
      std::ostringstream os;
      os.precision(17);
      os << "[" << M_S.row(0) << "; " << M_S.row(1) << "; " << M_S.row(2) << "] (det " << det_M << ")";
      fail("det.M_dev (I + M_dev)", os.str(), "a non-singular matrix (sensitive axes not coplanar)");
    }
  }
  require_finite("det.C_SB_rotvec_rad", det.C_SB_rotvec_rad);
  require_finite("det.dK1_asym", det.dK1_asym);
  require_finite("det.K2_per_mps2", det.K2_per_mps2);
  require_finite("det.K3_per_mps2sq", det.K3_per_mps2sq);
  require_finite("det.Kip_per_mps2", det.Kip_per_mps2);
  require_finite("det.Kio_per_mps2", det.Kio_per_mps2);
  require_finite("det.TB_mps2_per_K", det.TB_mps2_per_K);
  require_finite("det.TSF_per_K", det.TSF_per_K);
  require_finite("det.theta0_c", det.theta0_c);
  require_finite("det.size_effect_r_B_m[0]", det.size_effect_r_B_m[0]);
  require_finite("det.size_effect_r_B_m[1]", det.size_effect_r_B_m[1]);
  require_finite("det.size_effect_r_B_m[2]", det.size_effect_r_B_m[2]);

  // Noise.
  require_nonnegative("noise.noise_density_mps2_rthz", noise.noise_density_mps2_rthz);
  require_nonnegative("noise.bias_instability_mps2", noise.bias_instability_mps2);
  require_finite("noise.bias_instability_tau_s", noise.bias_instability_tau_s);
  for (int i = 0; i < 3; ++i) {
    const double B = noise.bias_instability_mps2(i), tau = noise.bias_instability_tau_s(i);
    if (B > 0.0 && !(tau > 0.0))
      fail("noise.bias_instability_tau_s[" + std::to_string(i) + "]", fmt_double(tau),
           "> 0 because noise.bias_instability_mps2[" + std::to_string(i) + "] = " + fmt_double(B) +
               " > 0 (a bias instability needs its correlation time)");
    if (tau < 0.0) fail("noise.bias_instability_tau_s[" + std::to_string(i) + "]", fmt_double(tau), ">= 0");
  }
  require_nonnegative("noise.random_walk_mps3_rthz", noise.random_walk_mps3_rthz);
  require_nonnegative("noise.turn_on_bias_sd_mps2", noise.turn_on_bias_sd_mps2);
  require_finite("noise.noise_orientation_coeff", noise.noise_orientation_coeff);
  require_finite("noise.noise_temperature_coeff_per_K", noise.noise_temperature_coeff_per_K);
  require_finite("noise.spike_rate_hz", noise.spike_rate_hz);
  if (noise.spike_rate_hz < 0.0) fail("noise.spike_rate_hz", fmt_double(noise.spike_rate_hz), ">= 0");
  require_finite("noise.spike_size_mps2", noise.spike_size_mps2);
  if (noise.spike_size_mps2 < 0.0) fail("noise.spike_size_mps2", fmt_double(noise.spike_size_mps2), ">= 0");

  // Acquisition.
  if (!(acq.sample_rate_hz > 0.0) || !std::isfinite(acq.sample_rate_hz))
    fail("acq.sample_rate_hz", fmt_double(acq.sample_rate_hz), "a finite rate > 0");
  if (physics_rate_hz > 0.0) {
    if (acq.sample_rate_hz > physics_rate_hz * (1.0 + 1e-12))
      fail("acq.sample_rate_hz", fmt_double(acq.sample_rate_hz),
           "at most the physics rate " + fmt_double(physics_rate_hz) + " Hz");
    const double ratio = physics_rate_hz / acq.sample_rate_hz;
    if (std::abs(ratio - std::round(ratio)) > 1e-9 * ratio)
      fail("acq.sample_rate_hz", fmt_double(acq.sample_rate_hz),
           "a rate that divides the physics rate " + fmt_double(physics_rate_hz) + " Hz (ratio " +
               fmt_double(ratio) + " is not an integer)");
  }
  if (acq.antialias_order < 0 || acq.antialias_order > 2)
    fail("acq.antialias_order", std::to_string(acq.antialias_order), "0 (off), 1 or 2");
  if (acq.antialias_order > 0) {
    if (!(acq.antialias_bandwidth_hz > 0.0) || !std::isfinite(acq.antialias_bandwidth_hz))
      fail("acq.antialias_bandwidth_hz", fmt_double(acq.antialias_bandwidth_hz),
           "a finite bandwidth > 0 when acq.antialias_order > 0");
    if (physics_rate_hz > 0.0 && !(acq.antialias_bandwidth_hz < physics_rate_hz / 2))
      fail("acq.antialias_bandwidth_hz", fmt_double(acq.antialias_bandwidth_hz),
           "below the physics Nyquist frequency " + fmt_double(physics_rate_hz / 2) + " Hz");
  }
  if (std::isnan(acq.range_mps2) || !(acq.range_mps2 > 0.0))
    fail("acq.range_mps2", fmt_double(acq.range_mps2), "> 0 (infinity = no range limit)");
  if (!std::isfinite(acq.resolution_mps2) || acq.resolution_mps2 < 0.0)
    fail("acq.resolution_mps2", fmt_double(acq.resolution_mps2), ">= 0 (0 = no quantization)");
  if (!std::isfinite(acq.timestamp_jitter_s) || acq.timestamp_jitter_s < 0.0)
    fail("acq.timestamp_jitter_s", fmt_double(acq.timestamp_jitter_s), ">= 0");
  // Larger jitter would reorder the timestamps (the model truncates the jitter at ±0.45 period).
  if (acq.timestamp_jitter_s > 0.1 / acq.sample_rate_hz)
    fail("acq.timestamp_jitter_s", fmt_double(acq.timestamp_jitter_s),
         "at most a tenth of the sample period (" + fmt_double(0.1 / acq.sample_rate_hz) + " s)");
  if (!std::isfinite(acq.drop_probability) || acq.drop_probability < 0.0 || acq.drop_probability >= 1.0)
    fail("acq.drop_probability", fmt_double(acq.drop_probability), "in [0, 1)");

  // Temperature profile.
  require_finite("temperature.start_c", temperature.start_c);
  require_finite("temperature.ramp_c_per_s", temperature.ramp_c_per_s);
  if (!(std::isfinite(temperature.settle_tau_s) && temperature.settle_tau_s >= 0.0))
    fail("temperature.settle_tau_s", fmt_double(temperature.settle_tau_s), "a finite time >= 0 s");
  // steps keep their times and set points in the table's arrays: the same checks
  if (temperature.kind == TemperatureProfile::Kind::table ||
      temperature.kind == TemperatureProfile::Kind::steps) {
    if (temperature.table_t_s.empty() || temperature.table_t_s.size() != temperature.table_c.size())
      fail("temperature.table_t_s", std::to_string(temperature.table_t_s.size()) + " entries",
           "a non-empty table with as many temperatures (temperature.table_c has " +
               std::to_string(temperature.table_c.size()) + ")");
    for (std::size_t k = 0; k < temperature.table_t_s.size(); ++k) {
      if (!std::isfinite(temperature.table_t_s[k]))
        fail("temperature.table_t_s[" + std::to_string(k) + "]", fmt_double(temperature.table_t_s[k]),
             "a finite time");
      if (!std::isfinite(temperature.table_c[k]))
        fail("temperature.table_c[" + std::to_string(k) + "]", fmt_double(temperature.table_c[k]),
             "a finite temperature");
      if (k > 0 && !(temperature.table_t_s[k] > temperature.table_t_s[k - 1]))
        fail("temperature.table_t_s[" + std::to_string(k) + "]", fmt_double(temperature.table_t_s[k]),
             "strictly increasing times");
    }
  }
}

}  // namespace accelbench::model
