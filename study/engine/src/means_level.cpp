// The means-level fidelity (means_level.hpp has the equations).
#include "accelbench/study/engine/means_level.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <optional>
#include <string>

#include "accelbench/model/rng.hpp"
#include "accelbench/study/engine/crlb.hpp"
#include "accelbench/study/engine/truth.hpp"

namespace accelbench::study {

namespace {

/// The intervals as the bound sees them for sensor p (its white sd with the orientation and
/// temperature scaling in).
std::vector<CrlbInterval> crlb_intervals(const MeansLevel& m, const model::SensorParams& p) {
  std::vector<CrlbInterval> ivs;
  ivs.reserve(m.intervals.size());
  for (std::size_t k = 0; k < m.intervals.size(); ++k)
    ivs.push_back(
        to_crlb(truth_interval(m.intervals[k], m.f_B_mps2[k], p, m.temperature_c[k]), m.sample_rate_hz));
  return ivs;
}

struct Factors {
  std::array<Eigen::MatrixXd, 3> chol;
  std::array<Eigen::VectorXd, 3> within;
};

/// L_i and v_k of sensor p over the intervals.
Factors factors(const MeansLevel& m, const model::SensorParams& p) {
  const std::vector<CrlbInterval> ivs = crlb_intervals(m, p);
  const auto cov = interval_mean_covariance(p, ivs, m.physics_rate_hz);
  // The per-sample variance at each interval's middle: the covariance of one-sample "means".
  std::vector<CrlbInterval> mid = ivs;
  for (auto& c : mid) {
    c.samples = 1.0;
    c.start_s = c.end_s = std::round(0.5 * (c.start_s + c.end_s) * m.sample_rate_hz) / m.sample_rate_hz;
  }
  const auto one = interval_mean_covariance(p, mid, m.physics_rate_hz);
  Factors f;
  for (int i = 0; i < 3; ++i) {
    const Eigen::LLT<Eigen::MatrixXd> llt(cov[static_cast<std::size_t>(i)]);
    if (llt.info() != Eigen::Success)
      throw Error("--fidelity means: the interval means' covariance of axis " + std::to_string(i) +
                  " is not positive definite (an axis without noise?)");
    f.chol[static_cast<std::size_t>(i)] = llt.matrixL();
    f.within[static_cast<std::size_t>(i)] =
        (one[static_cast<std::size_t>(i)].diagonal() - cov[static_cast<std::size_t>(i)].diagonal())
            .cwiseMax(0.0);
  }
  return f;
}

/// Whether sensor p's interval covariance is the nominal one (the same noise, sampling and white sd).
bool same_noise(const MeansLevel& m, const model::SensorParams& p) {
  const auto& a = m.nominal.noise;
  const auto& b = p.noise;
  const auto& qa = m.nominal.acq;
  const auto& qb = p.acq;
  if (a.noise_density_mps2_rthz != b.noise_density_mps2_rthz ||
      a.bias_instability_mps2 != b.bias_instability_mps2 ||
      a.bias_instability_tau_s != b.bias_instability_tau_s ||
      a.random_walk_mps3_rthz != b.random_walk_mps3_rthz ||
      a.noise_orientation_coeff != b.noise_orientation_coeff ||
      a.noise_temperature_coeff_per_K != b.noise_temperature_coeff_per_K ||
      qa.sample_rate_hz != qb.sample_rate_hz || qa.antialias_order != qb.antialias_order ||
      qa.antialias_bandwidth_hz != qb.antialias_bandwidth_hz || qa.resolution_mps2 != qb.resolution_mps2)
    return false;
  // The white sd scales with the sensitive-axis input (through the trial's mounting and
  // misalignment) only where an orientation coefficient is set.
  return a.noise_orientation_coeff.isZero() ||
         (m.nominal.det.M_dev == p.det.M_dev && m.nominal.det.C_SB_rotvec_rad == p.det.C_SB_rotvec_rad);
}

}  // namespace

MeansLevel prepare_means_level(const Scenario& sc, const StudyTruth& truth,
                               const calib::DetectorConfig& detector,
                               const std::function<Vec3(std::int64_t, std::int64_t)>& truth_mean_f) {
  MeansLevel m;
  const TrialData data = simulate_trial(sc, truth, 0);  // the detection the intervals come from
  try {
    m.intervals = calib::detect_static(data.readings, detector);
  } catch (const Error& e) {
    throw Error(std::string("--fidelity means: the sample-level detection of trial 0 failed: ") + e.what());
  }
  if (m.intervals.empty())
    throw Error("--fidelity means: the sample-level detection of trial 0 found no static interval");
  m.sample_rate_hz = data.readings.sample_rate_hz;
  m.physics_rate_hz = sc.rig.physics_rate_hz;
  m.nominal = sc.sensor;
  for (const auto& iv : m.intervals) {
    m.f_B_mps2.push_back(truth_mean_f(iv.start_ns, iv.end_ns));
    m.temperature_c.push_back(interval_temperature_c(iv, sc));
  }
  const Factors f = factors(m, m.nominal);
  m.chol = f.chol;
  m.within = f.within;
  return m;
}

std::vector<calib::StaticInterval> draw_interval_means(const MeansLevel& m, const model::SensorParams& p,
                                                       const Vec3& turn_on_bias_mps2, model::TrialKey key) {
  std::optional<Factors> own;
  if (!same_noise(m, p)) own = factors(m, p);
  const auto& chol = own ? own->chol : m.chol;
  const auto& within = own ? own->within : m.within;
  const model::DeterministicModel det(p.det);
  const auto K = static_cast<Eigen::Index>(m.intervals.size());
  std::vector<calib::StaticInterval> out = m.intervals;
  Eigen::VectorXd z(K), u(K);
  for (int i = 0; i < 3; ++i) {
    model::RandomStream(key.seed, key.trial, "means", i).fill_normal(z.data(), static_cast<std::size_t>(K));
    model::RandomStream(key.seed, key.trial, "means_sd", i)
        .fill_normal(u.data(), static_cast<std::size_t>(K));
    const Eigen::VectorXd e = chol[static_cast<std::size_t>(i)].triangularView<Eigen::Lower>() * z;
    for (Eigen::Index k = 0; k < K; ++k) {
      auto& iv = out[static_cast<std::size_t>(k)];
      if (i == 0) {
        const Vec3 zero = Vec3::Zero();
        iv.mean_mps2 = det.output(m.f_B_mps2[static_cast<std::size_t>(k)], zero, zero,
                                  m.temperature_c[static_cast<std::size_t>(k)]) +
                       turn_on_bias_mps2;
      }
      iv.mean_mps2(i) += e(k);
      // χ²_ν / ν by Wilson–Hilferty: (1 − a + u √a)³, a = 2/(9ν).
      const double nu = std::max(1.0, static_cast<double>(iv.samples) - 1.0), a = 2.0 / (9.0 * nu);
      const double r = std::max(0.0, 1.0 - a + u(k) * std::sqrt(a));
      iv.sd_mps2(i) = std::sqrt(within[static_cast<std::size_t>(i)](k) * r * r * r);
    }
  }
  return out;
}

}  // namespace accelbench::study
