#pragma once
// The means-level fidelity (run --fidelity means): each trial's static-interval means drawn
// directly from their joint distribution under the sensor model, for studies where the detector
// is not under test. The estimators, their truth and bounds and the statistics downstream are the
// sample level's.
//
// The intervals are one sample-level detection (trial 0's readings, the scenario's detector),
// the same for every trial. For trial t with sensor p_t (its per-trial draws) and interval k
// (n_k samples, truth mean specific force f̄_k, mean temperature θ_k):
//
//   ȳ_k = y_det(f̄_k, θ_k; p_t) + b_on,t + e_k       per axis i: (e_1i..e_Ki) ~ N(0, Σ_i)
//
// y_det the deterministic model of a still body (model::DeterministicModel, no rate terms),
// b_on the trial's turn-on bias, Σ_i the interval means' covariance under the whole noise model
// (interval_mean_covariance: white noise with its orientation and temperature scaling, bias
// instability, random walk, the anti-alias filter, quantization), drawn as L_i z with L_i its
// Cholesky factor and z from the stream "means". The population sd of interval k's samples,
// which the estimators weigh by, is drawn as
//
//   s_k² = v_k · χ²_ν / ν,   ν = n_k − 1,   v_k = E[(1/n_k) Σ_j (e_j − ē_k)²] = c_k − Σ_kk
//
// with c_k the per-sample variance at the interval's middle (for a random walk the mean over the
// interval), so s_k² is right in expectation; its spread is white noise's (χ² by the Wilson–
// Hilferty transform of one normal from the stream "means_sd").
//
// Exact for a still body and additive Gaussian noise. It leaves out what only samples carry: the
// detector (where the intervals are and how long is trial 0's), spikes, clipping, and the
// nonlinearity of quantization when the noise is below one step. Methods that read the samples
// (noise, the spins, external programs) do not run at this fidelity.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/calib/intervals.hpp"
#include "accelbench/model/accelerometer.hpp"
#include "accelbench/model/params.hpp"
#include "accelbench/study/engine/trial.hpp"
#include "accelbench/study/scenario/scenario.hpp"

namespace accelbench::study {

/// The fixed intervals of a means-level study and the noise model's factors for its nominal sensor.
struct MeansLevel {
  std::vector<calib::StaticInterval> intervals;  ///< trial 0's detection; means and sds replaced per trial
  std::vector<Vec3> f_B_mps2;                    ///< truth mean specific force of each interval
  std::vector<double> temperature_c;             ///< mean sensor temperature of each interval
  double sample_rate_hz = 0.0;
  double physics_rate_hz = 0.0;
  model::SensorParams
      nominal;  ///< the scenario's sensor: its factors below are reused by trials whose noise is the same
  std::array<Eigen::MatrixXd, 3> chol;    ///< L_i, lower, Σ_i = L_i L_iᵀ
  std::array<Eigen::VectorXd, 3> within;  ///< v_k per axis
};

/// The fixed intervals from one sample-level detection of the study's truth (trial 0), with the
/// truth mean specific force over each (truth_mean_f: the study's, over inclusive sample stamps).
/// Error naming the cause when the detection fails or finds nothing.
MeansLevel prepare_means_level(const Scenario& scenario, const StudyTruth& truth,
                               const calib::DetectorConfig& detector,
                               const std::function<Vec3(std::int64_t, std::int64_t)>& truth_mean_f);

/// Trial `key.trial`'s intervals: the fixed ones with their means and sds drawn for sensor p.
std::vector<calib::StaticInterval> draw_interval_means(const MeansLevel& m, const model::SensorParams& p,
                                                       const Vec3& turn_on_bias_mps2, model::TrialKey key);

}  // namespace accelbench::study
