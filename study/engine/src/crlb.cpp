#include "accelbench/study/engine/crlb.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "accelbench/calib/information.hpp"
#include "accelbench/model/accelerometer.hpp"
#include "crlb_jacobian.hpp"

namespace accelbench::study {

Mat3 canonical_triad(double a_xy, double a_xz, double a_yz) {
  const double cxy = std::cos(a_xy), sxy = std::sin(a_xy);
  const double cxz = std::cos(a_xz), cyz = std::cos(a_yz);
  if (!(sxy > 1e-9)) throw Error("canonical_triad: angle_xy must be in (0, π), got " + std::to_string(a_xy));
  const double zy = (cyz - cxy * cxz) / sxy;
  const double zz2 = 1.0 - cxz * cxz - zy * zy;
  if (!(zz2 > 0.0)) throw Error("canonical_triad: axis angles admit no triad (coplanar axes)");
  Mat3 T;
  T << 1.0, 0.0, 0.0,  //
      cxy, sxy, 0.0,   //
      cxz, zy, std::sqrt(zz2);
  return T;
}

std::optional<Eigen::MatrixXd> invert_information(const Eigen::MatrixXd& info) {
  // Scale to unit diagonal first: parameters of different units (gain vs m/s²) otherwise
  // make the condition number meaningless.
  const Eigen::VectorXd d = info.diagonal();
  if ((d.array() <= 0.0).any() || !d.allFinite()) return std::nullopt;
  const Eigen::VectorXd s = d.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd scaled = s.asDiagonal() * info * s.asDiagonal();
  if (const auto inv_scaled = calib::inverse_if_well_conditioned(scaled, 1e-12))
    return Eigen::MatrixXd(s.asDiagonal() * *inv_scaled * s.asDiagonal());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(scaled);
  const double lmin = es.eigenvalues().minCoeff(), lmax = es.eigenvalues().maxCoeff();
  if (!(lmin > 1e-12 * lmax)) return std::nullopt;
  const Eigen::MatrixXd inv_scaled =
      es.eigenvectors() * es.eigenvalues().cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
  return Eigen::MatrixXd(s.asDiagonal() * inv_scaled * s.asDiagonal());
}

std::optional<Eigen::MatrixXd> crlb_known_pose(const std::vector<CrlbInterval>& intervals) {
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(12, 12);
  for (const auto& iv : intervals) {
    Eigen::Vector4d h;
    h << iv.f_B_mps2, 1.0;
    const Eigen::Matrix4d hh = h * h.transpose();
    for (int i = 0; i < 3; ++i) {
      if (!(iv.sigma_mps2[i] > 0.0)) return std::nullopt;  // noise-free: no finite bound
      const double w = iv.samples / (iv.sigma_mps2[i] * iv.sigma_mps2[i]);
      // Axis i's parameters: M(i, 0..2) at 3i..3i+2, b_i at 9+i.
      const int idx[4] = {3 * i, 3 * i + 1, 3 * i + 2, 9 + i};
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) info(idx[r], idx[c]) += w * hh(r, c);
    }
  }
  return invert_information(info);
}

namespace detail {

OrientationFreeJacobian::OrientationFreeJacobian(const model::LinearCalibration& truth) : truth_(truth) {
  const model::Intrinsic in = model::intrinsic_of(truth);
  k_ = in.gain;
  const double ang[3] = {in.angle_xy_rad, in.angle_xz_rad, in.angle_yz_rad};
  T_ = canonical_triad(ang[0], ang[1], ang[2]);
  KT_ = k_.asDiagonal() * T_;
  KT_inv_ = KT_.inverse();
  // ∂T/∂angle_j by central differences: T is a smooth closed form, and a step of 1e-6 rad
  // leaves a relative error near 1e-10 in the bound, far below Monte Carlo resolution.
  for (int j = 0; j < 3; ++j) {
    const double h = 1e-6;
    double ap[3] = {ang[0], ang[1], ang[2]}, am[3] = {ang[0], ang[1], ang[2]};
    ap[j] += h;
    am[j] -= h;
    dT_[j] = (canonical_triad(ap[0], ap[1], ap[2]) - canonical_triad(am[0], am[1], am[2])) / (2 * h);
  }
}

bool OrientationFreeJacobian::of(const Vec3& f_B_mps2, Eigen::Matrix<double, 3, 11>* J) const {
  const Vec3 v = KT_inv_ * (truth_.M * f_B_mps2);
  const double vn = v.norm();
  if (!(vn > 0.0)) return false;
  // Orthonormal tangent basis of the sphere at v.
  const Vec3 u = v / vn;
  const Vec3 a = std::abs(u.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 t1 = (a - a.dot(u) * u).normalized();
  const Vec3 t2 = u.cross(t1);
  J->setZero();
  const Vec3 Tv = T_ * v;
  for (int i = 0; i < 3; ++i) (*J)(i, i) = Tv[i];                              // gains
  for (int j = 0; j < 3; ++j) J->col(3 + j) = k_.asDiagonal() * (dT_[j] * v);  // angles
  J->block<3, 3>(0, 6) = Mat3::Identity();                                     // biases
  J->col(9) = KT_ * t1 * vn;                                                   // direction
  J->col(10) = KT_ * t2 * vn;
  return true;
}

}  // namespace detail

std::optional<Eigen::MatrixXd> crlb_orientation_free(const model::LinearCalibration& truth,
                                                     const std::vector<CrlbInterval>& intervals) {
  const detail::OrientationFreeJacobian jac(truth);
  Eigen::Matrix<double, 9, 9> info = Eigen::Matrix<double, 9, 9>::Zero();
  for (const auto& iv : intervals) {
    Eigen::Matrix<double, 3, 11> J;
    if (!jac.of(iv.f_B_mps2, &J)) return std::nullopt;
    Eigen::Vector3d w;
    for (int i = 0; i < 3; ++i) {
      if (!(iv.sigma_mps2[i] > 0.0)) return std::nullopt;
      w[i] = iv.samples / (iv.sigma_mps2[i] * iv.sigma_mps2[i]);
    }
    const Eigen::Matrix<double, 11, 11> Ik = J.transpose() * w.asDiagonal() * J;
    const Eigen::Matrix2d Ivv = Ik.block<2, 2>(9, 9);
    const double det = Ivv.determinant();
    if (!(det > 1e-300)) return std::nullopt;
    info += Ik.topLeftCorner<9, 9>() - Ik.block<9, 2>(0, 9) * Ivv.inverse() * Ik.block<2, 9>(9, 0);
  }
  // The Schur pieces are symmetric in exact arithmetic; symmetrise the rounding.
  const Eigen::MatrixXd sym = 0.5 * (info + info.transpose());
  return invert_information(sym);
}

Vec3 white_noise_sigma(const model::SensorParams& sensor, const Vec3& f_B_mps2, double temperature_c) {
  // The sensitive-axis inputs as the sensor model forms them (T C_SB f, without the scale).
  Vec3 u;
  model::DeterministicModel(sensor.det)
      .output<double>(f_B_mps2, Vec3::Zero(), Vec3::Zero(), temperature_c, &u);
  Vec3 s;
  for (int i = 0; i < 3; ++i) {
    const double base = sensor.noise.noise_density_mps2_rthz[i] * std::sqrt(sensor.acq.sample_rate_hz);
    const double factor =
        1.0 + sensor.noise.noise_orientation_coeff[i] * std::abs(u[i]) / units::kStandardGravity_mps2 +
        sensor.noise.noise_temperature_coeff_per_K[i] * (temperature_c - sensor.det.theta0_c);
    s[i] = base * factor;
  }
  return s;
}

std::vector<std::string> crlb_caveats(const model::SensorParams& s, unsigned modelled) {
  std::vector<std::string> c;
  const auto any = [](const Vec3& v) { return (v.array() != 0.0).any(); };
  const auto add = [&](CrlbTerm term, bool on, const char* why) {
    if (on && !(modelled & term)) c.push_back(why);
  };
  add(kCrlbColouredNoise, any(s.noise.bias_instability_mps2), "bias instability (coloured noise)");
  add(kCrlbColouredNoise, any(s.noise.random_walk_mps3_rthz), "bias random walk (coloured noise)");
  add(kCrlbAntialias, s.acq.antialias_order > 0, "anti-alias filter (correlated samples)");
  add(kCrlbQuantization, s.acq.resolution_mps2 > 0.0, "quantization");
  // Rounding is noise (LSB²/12 a sample, independent of the signal) only when the noise before it
  // spans the LSB: for Gaussian noise of sd σ the error's mean depends on the signal by about
  // e^{−2π²σ²/LSB²} of an LSB, 3e-9 at σ = LSB. Below that it is a signal-dependent bias.
  if ((modelled & kCrlbQuantization) && s.acq.resolution_mps2 > 0.0) {
    // The white noise's per-sample sd after the filter: N √(min(f_s, 2 B_n)), B_n the
    // Butterworth's noise bandwidth f_c (π/2n)/sin(π/2n).
    double rate_hz = s.acq.sample_rate_hz;
    if (s.acq.antialias_order > 0) {
      const double x = units::kPi / (2.0 * s.acq.antialias_order);
      rate_hz = std::min(rate_hz, 2.0 * s.acq.antialias_bandwidth_hz * x / std::sin(x));
    }
    const double sd_min = s.noise.noise_density_mps2_rthz.minCoeff() * std::sqrt(rate_hz);
    if (sd_min < s.acq.resolution_mps2)
      c.push_back(
          "quantization (the LSB exceeds the noise's per-sample sd: rounding is a signal-dependent bias)");
  }
  add(kCrlbSpikes, s.noise.spike_rate_hz > 0.0 && s.noise.spike_size_mps2 > 0.0,
      "spikes (non-Gaussian noise)");
  add(kCrlbTiming, s.acq.timestamp_jitter_s > 0.0 || s.acq.drop_probability > 0.0,
      "timing jitter or dropped samples");
  const auto& d = s.det;
  add(kCrlbNonlinear,
      any(d.K2_per_mps2) || any(d.K3_per_mps2sq) || any(d.Kip_per_mps2) || any(d.Kio_per_mps2),
      "nonlinear terms (K2, K3, cross-coupling)");
  add(kCrlbAsymmetry, any(d.dK1_asym), "scale asymmetry");
  add(kCrlbTemperature, any(d.TB_mps2_per_K) || any(d.TSF_per_K), "temperature terms (TB, TSF)");
  return c;
}

}  // namespace accelbench::study
