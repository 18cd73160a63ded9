// Truth and bound of the noise method's orientation and temperature terms.
//
// Truth: the limit the estimator reaches on these intervals, the maximum-likelihood fit
// (calib::fit_noise_scaling) to each interval's expected residual variance
//   E[s²_ik] = σ_i² (1 + c_u,i a_ik + c_t,i (θ̄_k − θ0,sensor))² + LSB²/12
//   (the LSB term times white_gain(n_k) when the sums are whitened for a known filter),
// with a_ik = |u_ik|/g of the true input (u = T C_SB f_B, the sensor model's input before
// scale) and the detected intervals' mean temperatures; the fit's d_k is about the study's θ0
// (calibration.theta0_c, else the sensor's), as the pipeline gives the estimator. When the
// fitted terms are the injected ones and there is no quantization, that fit is exact: the
// truth is the injected c_u, c_t and N (converted to the estimate's θ0 when it differs from
// the sensor's: N (1 + c_t Δ), c/(1 + c_t Δ)). When a term the sensor has is not fitted, it is
// the estimator's pseudo-true value (the pooled N of noise.hpp is the case of no term).
// Bound: the inverse of calib::noise_scaling_information at that truth on the same intervals
// (the estimator's own covariance formula, at the truth: one function for both). The within-
// interval temperature change (the mean of h² over the interval against h(θ̄)²) is not modelled.
#include "truth_noise_scaling.hpp"

#include <cmath>
#include <limits>
#include <optional>

#include "accelbench/calib/noise.hpp"
#include "accelbench/calib/noise_scaling.hpp"
#include "accelbench/calib/noise_whitening.hpp"
#include "accelbench/model/linear.hpp"
#include "accelbench/study/engine/pipeline.hpp"

namespace accelbench::study {

bool has_noise_scaling(const calib::Estimate& e) {
  for (const auto& n : e.names)
    if (n.size() == 4 && n[0] == 'N' && (n[1] == 'u' || n[1] == 't') && n[2] == '_') return true;
  return false;
}

QuantizationShare quantization_share(const TruthContext& ctx) {
  const model::Acquisition& a = ctx.truth.params.acq;
  QuantizationShare q;
  q.lsb_var_mps2sq = a.resolution_mps2 > 0.0 ? a.resolution_mps2 * a.resolution_mps2 / 12.0 : 0.0;
  const calib::NoiseOptions options = noise_options(ctx.scenario);
  if (options.antialias.order > 0 && a.sample_rate_hz > 0.0)
    q.whitener = calib::antialias_whitener(options.antialias, a.sample_rate_hz);
  return q;
}

void noise_scaling_truth(const calib::Estimate& e, const TruthContext& ctx, TruthAndBound& out) {
  const model::SensorParams& p = ctx.truth.params;
  const double fs = p.acq.sample_rate_hz;
  const QuantizationShare quantization = quantization_share(ctx);
  const double g = units::kStandardGravity_mps2;
  const double theta_ref = ctx.scenario.calibration.theta0_c.value_or(ctx.scenario.sensor.det.theta0_c);
  // T C_SB = diag(1/K1) M_S C_SB: unit sensitive directions (model/params.hpp).
  const Mat3 M = model::linear_part(p.det).M;
  const Mat3 M_S = Mat3::Identity() + p.det.M_dev;
  Vec3 K1;
  for (int i = 0; i < 3; ++i) K1(i) = M_S.row(i).norm();
  const Mat3 TC = K1.cwiseInverse().asDiagonal() * M;
  const auto n = static_cast<Eigen::Index>(e.names.size());
  for (int i = 0; i < 3; ++i) {
    const std::string ax(1, static_cast<char>('x' + i));
    Eigen::Index jN = -1, ju = -1, jt = -1;
    for (Eigen::Index k = 0; k < n; ++k) {
      const std::string& nm = e.names[static_cast<std::size_t>(k)];
      if (nm == "N_" + ax) jN = k;
      if (nm == "Nu_" + ax) ju = k;
      if (nm == "Nt_" + ax) jt = k;
    }
    if (jN < 0) continue;
    const calib::NoiseScalingTerms terms{ju >= 0, jt >= 0};
    std::vector<calib::NoiseScalingPoint> pts;
    std::vector<double> s2;
    const double sigma = p.noise.noise_density_mps2_rthz[i] * std::sqrt(fs);
    for (const auto& iv : ctx.intervals) {
      calib::NoiseScalingPoint pt;
      pt.dof = iv.samples - calib::IntervalResiduals::kFitted;
      if (!(pt.dof > 0.0)) continue;
      pt.a_g = std::abs(TC.row(i).dot(iv.f_B_mps2)) / g;
      pt.d_K = iv.temperature_c - theta_ref;
      const double h = 1.0 + p.noise.noise_orientation_coeff[i] * pt.a_g +
                       p.noise.noise_temperature_coeff_per_K[i] * (iv.temperature_c - p.det.theta0_c);
      pts.push_back(pt);
      s2.push_back(sigma * sigma * h * h + quantization.of(iv.samples));
    }
    for (Eigen::Index k : {jN, ju, jt})
      if (k >= 0) {
        out.truth[k] = std::numeric_limits<double>::quiet_NaN();
        for (Eigen::Index j = 0; j < n; ++j) (*out.bound)(k, j) = (*out.bound)(j, k) = 0.0;
      }
    if (pts.empty() || !(fs > 0.0) || !(sigma > 0.0 || quantization.lsb_var_mps2sq > 0.0)) {
      for (Eigen::Index k : {jN, ju, jt})
        if (k >= 0)
          for (Eigen::Index j = 0; j < n; ++j)
            (*out.bound)(k, j) = (*out.bound)(j, k) = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    const calib::NoiseScalingModel m = calib::fit_noise_scaling(pts, s2, fs, terms);
    const Eigen::MatrixXd C = calib::noise_scaling_information(m, pts, terms).inverse();
    out.truth[jN] = m.N_mps2_rthz;
    if (ju >= 0) out.truth[ju] = m.cu_per_g;
    if (jt >= 0) out.truth[jt] = m.ct_per_K;
    std::vector<Eigen::Index> idx = {jN};
    if (ju >= 0) idx.push_back(ju);
    if (jt >= 0) idx.push_back(jt);
    for (std::size_t a = 0; a < idx.size(); ++a)
      for (std::size_t b = 0; b < idx.size(); ++b)
        (*out.bound)(idx[a], idx[b]) = C(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b));
  }
}

}  // namespace accelbench::study
