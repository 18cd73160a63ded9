#include "accelbench/calib/noise_scaling.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/calib/noise.hpp"
#include "accelbench/calib/thermal.hpp"
#include "common.hpp"

namespace accelbench::calib {

namespace {

using detail::fmt;

Eigen::Index count(const NoiseScalingTerms& t) {
  return 1 + (t.orientation ? 1 : 0) + (t.temperature ? 1 : 0);
}

NoiseScalingModel moved(NoiseScalingModel m, const Eigen::VectorXd& step, const NoiseScalingTerms& t) {
  Eigen::Index j = 0;
  m.N_mps2_rthz += step(j++);
  if (t.orientation) m.cu_per_g += step(j++);
  if (t.temperature) m.ct_per_K += step(j++);
  return m;
}

bool admissible(const NoiseScalingModel& m, const std::vector<NoiseScalingPoint>& pts) {
  if (!(m.N_mps2_rthz > 0.0) || !std::isfinite(m.N_mps2_rthz)) return false;
  for (const auto& p : pts)
    if (p.dof > 0.0 && !(m.factor(p) > 0.0)) return false;
  return true;
}

/// The data's own linear correction of the interval means (bias and axis gain), or nothing.
struct LinearCorrection {
  Vec3 b_mps2 = Vec3::Zero();
  Vec3 gain = Vec3::Ones();
  std::string source;  ///< the method that gave it; empty: none (raw |ȳ|/g)
};

LinearCorrection linear_correction(const CalibInput& in) {
  LinearCorrection c;
  CalibInput fit;
  fit.poses = observations(in.intervals);
  fit.gravity_mps2 = in.gravity_mps2;
  fit.diagnostics = false;
  for (const char* method : {"orientation_free", "orientation_free_gain"}) {
    if (!supports(method, fit)) continue;
    try {
      const Estimate e = estimate(method, fit);
      // A fit the intervals do not determine (one pose, too few directions) gives a bias and
      // gain that are noise: the raw means are then the better input.
      if (!e.observability.ok || !e.observability.undetermined.empty() || !e.covariance.allFinite()) continue;
      std::map<std::string, double> v;
      for (std::size_t j = 0; j < e.names.size(); ++j) v[e.names[j]] = e.values(static_cast<Eigen::Index>(j));
      bool ok = true;
      for (int i = 0; i < 3; ++i) {
        static const char *const kGain[3] = {"gain0", "gain1", "gain2"}, *const kBias[3] = {"b0", "b1", "b2"};
        const std::string gi = kGain[i], bi = kBias[i];
        ok = ok && v.count(gi) && v.count(bi) && v[gi] > 0.0 && std::isfinite(v[bi]);
        if (ok) c.gain(i) = v[gi], c.b_mps2(i) = v[bi];
      }
      if (ok) {
        c.source = method;
        return c;
      }
    } catch (const Error&) {
      // not determined by these intervals: try the smaller model, then the raw means
    }
  }
  return LinearCorrection{};
}

std::string span_text(double lo, double hi, const char* unit) {
  return fmt(hi - lo) + " " + unit + " (" + fmt(lo) + " to " + fmt(hi) + " " + unit + ")";
}

}  // namespace

Eigen::VectorXd noise_scaling_gradient(const NoiseScalingModel& m, const NoiseScalingPoint& p,
                                       const NoiseScalingTerms& t) {
  Eigen::VectorXd g(count(t));
  const double h = m.factor(p);
  Eigen::Index j = 0;
  g(j++) = 2.0 / m.N_mps2_rthz;
  if (t.orientation) g(j++) = 2.0 * p.a_g / h;
  if (t.temperature) g(j++) = 2.0 * p.d_K / h;
  return g;
}

Eigen::MatrixXd noise_scaling_information(const NoiseScalingModel& m,
                                          const std::vector<NoiseScalingPoint>& pts,
                                          const NoiseScalingTerms& t) {
  const Eigen::Index P = count(t);
  Eigen::MatrixXd I = Eigen::MatrixXd::Zero(P, P);
  for (const auto& p : pts) {
    if (!(p.dof > 0.0)) continue;
    const Eigen::VectorXd g = noise_scaling_gradient(m, p, t);
    I.noalias() += 0.5 * p.dof * g * g.transpose();
  }
  return I;
}

double noise_scaling_loglik(const NoiseScalingModel& m, const std::vector<NoiseScalingPoint>& pts,
                            const std::vector<double>& s2, double fs) {
  double l = 0.0;
  for (std::size_t k = 0; k < pts.size(); ++k) {
    if (!(pts[k].dof > 0.0)) continue;
    const double h = m.factor(pts[k]);
    const double var = m.N_mps2_rthz * m.N_mps2_rthz * fs * h * h;
    l -= 0.5 * pts[k].dof * (std::log(var) + s2[k] / var);
  }
  return l;
}

NoiseScalingModel fit_noise_scaling(const std::vector<NoiseScalingPoint>& pts, const std::vector<double>& s2,
                                    double fs, const NoiseScalingTerms& t) {
  if (pts.size() != s2.size())
    throw Error("noise: " + std::to_string(pts.size()) + " intervals but " + std::to_string(s2.size()) +
                " residual variances");
  if (!(fs > 0.0) || !std::isfinite(fs))
    throw Error("noise: the readings' sample rate " + fmt(fs) + " Hz: expected > 0");
  double dof = 0.0, pooled = 0.0;
  for (std::size_t k = 0; k < pts.size(); ++k)
    if (pts[k].dof > 0.0) dof += pts[k].dof, pooled += pts[k].dof * s2[k];
  if (!(dof > 0.0) || !(pooled > 0.0))
    throw Error("noise: the static intervals leave no residual variance to fit the noise terms to");
  NoiseScalingModel m;
  m.N_mps2_rthz = std::sqrt(pooled / dof / fs);
  double l = noise_scaling_loglik(m, pts, s2, fs);
  for (int it = 0; it < 100; ++it) {
    Eigen::VectorXd score = Eigen::VectorXd::Zero(count(t));
    for (std::size_t k = 0; k < pts.size(); ++k) {
      if (!(pts[k].dof > 0.0)) continue;
      const double h = m.factor(pts[k]);
      const double var = m.N_mps2_rthz * m.N_mps2_rthz * fs * h * h;
      score += 0.5 * pts[k].dof * (s2[k] / var - 1.0) * noise_scaling_gradient(m, pts[k], t);
    }
    const Eigen::MatrixXd I = noise_scaling_information(m, pts, t);
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(I);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive())
      throw Error("noise: the Fisher information of the noise terms is singular");
    const Eigen::VectorXd step = ldlt.solve(score);
    // Converged when the step changes ℓ by far less than one unit of information.
    if (!(score.dot(step) > 1e-20)) break;
    double scale = 1.0;
    bool taken = false;
    for (int h = 0; h < 40 && !taken; ++h, scale *= 0.5) {
      const NoiseScalingModel next = moved(m, scale * step, t);
      if (!admissible(next, pts)) continue;
      const double ln = noise_scaling_loglik(next, pts, s2, fs);
      if (ln >= l) m = next, l = ln, taken = true;
    }
    if (!taken) break;  // no step up the likelihood: at its maximum to rounding
  }
  return m;
}

void add_noise_scaling(Estimate& e, const NoiseStatistics& st, const CalibInput& in,
                       const NoiseScalingTerms& want) {
  const std::size_t K = st.intervals.size();
  if (in.intervals.size() != K)
    throw Error("noise: " + std::to_string(in.intervals.size()) + " intervals given for " +
                std::to_string(K) + " residual sums (the orientation and temperature terms need both)");
  // The coefficient is per standard g (the sensor model's unit); the gain fit uses local g.
  const double g = units::kStandardGravity_mps2;
  if (!(in.gravity_mps2 > 0.0) || !std::isfinite(in.gravity_mps2))
    throw Error("noise: gravity " + fmt(in.gravity_mps2) + " m/s^2: expected > 0");
  std::vector<std::string> undetermined, reasons, notes;

  // d_k: the intervals' mean temperatures about θ0.
  bool have_t = want.temperature;
  double theta0 = 0.0, t_lo = std::numeric_limits<double>::infinity(), t_hi = -t_lo;
  if (want.temperature) {
    double sum = 0.0;
    for (const auto& s : in.intervals) {
      if (!std::isfinite(s.temperature_c)) have_t = false;
      sum += s.temperature_c;
      t_lo = std::min(t_lo, s.temperature_c);
      t_hi = std::max(t_hi, s.temperature_c);
    }
    if (in.theta0_c && !std::isfinite(*in.theta0_c))
      throw Error("noise: theta0_c = " + fmt(*in.theta0_c) + ", expected a finite temperature in C");
    theta0 = in.theta0_c ? *in.theta0_c : sum / static_cast<double>(K);
    if (!have_t) {
      for (const char* a : detail::kAxis) undetermined.push_back(std::string("Nt_") + a);
      reasons.push_back(
          "the readings carry no temperature (the temperature term needs each interval's mean "
          "temperature)");
    }
  }
  // a_ik: the means through the data's own linear correction.
  LinearCorrection lc;
  if (want.orientation) {
    lc = linear_correction(in);
    notes.push_back(
        lc.source.empty()
            ? "noise inputs |u|/g from the raw interval means (no linear correction is determined "
              "by the intervals: c_u is biased by the bias and scale errors, noise_scaling.hpp)"
            : "noise inputs |u|/g from the interval means corrected by the bias and gain of " + lc.source);
  }

  std::vector<std::string> names_N, names_u, names_t;
  std::vector<NoiseScalingModel> fits(3);
  std::vector<NoiseScalingTerms> used(3);
  std::vector<Eigen::MatrixXd> cov(3);
  for (int i = 0; i < 3; ++i) {
    std::vector<NoiseScalingPoint> pts(K);
    std::vector<double> s2(K, 0.0);
    double a_lo = std::numeric_limits<double>::infinity(), a_hi = -a_lo;
    for (std::size_t k = 0; k < K; ++k) {
      const IntervalResiduals& r = st.intervals[k];
      pts[k].dof = r.samples > IntervalResiduals::kFitted ? r.samples - IntervalResiduals::kFitted : 0.0;
      if (pts[k].dof > 0.0) s2[k] = r.rss_mps2sq[i] / pts[k].dof;
      pts[k].a_g = std::abs(in.intervals[k].mean_mps2[i] - lc.b_mps2[i]) / (lc.gain[i] * g);
      pts[k].d_K = have_t ? in.intervals[k].temperature_c - theta0 : 0.0;
      if (pts[k].dof > 0.0) a_lo = std::min(a_lo, pts[k].a_g), a_hi = std::max(a_hi, pts[k].a_g);
    }
    NoiseScalingTerms t{want.orientation, have_t};
    // Drop the coefficients the intervals do not separate from N, then check the rest again
    // (one null direction would otherwise show on both).
    for (;;) {
      if (!t.any()) break;
      NoiseScalingModel start;
      start.N_mps2_rthz = 1.0;  // the inflation at c = 0 does not depend on N
      const Eigen::VectorXd infl = variance_inflation(noise_scaling_information(start, pts, t));
      bool dropped = false;
      Eigen::Index j = 1;
      const auto check = [&](bool& on, const char* prefix, double lo, double hi, const char* unit,
                             const char* what) {
        if (!on) return;
        const double v = infl(j++);
        if (v <= kNoiseScalingInflationLimit) return;
        on = false;
        dropped = true;
        const std::string name = std::string(prefix) + detail::kAxis[i];
        undetermined.push_back(name);
        const std::string need =
            std::isfinite(v) && hi > lo
                ? "a span of about " + fmt((hi - lo) * std::sqrt(v / kNoiseScalingInflationLimit)) + " " +
                      unit + " (variance inflation " + fmt(v) + " > " + fmt(kNoiseScalingInflationLimit) + ")"
                : std::string("intervals at 2 or more distinct ") + what;
        reasons.push_back(name + " is not separated from N_" + detail::kAxis[i] + ": the intervals' " + what +
                          " span " + span_text(lo, hi, unit) + "; separating them needs " + need);
      };
      check(t.orientation, "Nu_", a_lo, a_hi, "g", "inputs on the axis");
      check(t.temperature, "Nt_", t_lo, t_hi, "C", "temperatures");
      if (!dropped) break;
    }
    used[static_cast<std::size_t>(i)] = t;
    const NoiseScalingModel m = fit_noise_scaling(pts, s2, st.sample_rate_hz, t);
    fits[static_cast<std::size_t>(i)] = m;
    const Eigen::MatrixXd I = noise_scaling_information(m, pts, t);
    cov[static_cast<std::size_t>(i)] = I.inverse();
  }

  // The new parameter list: N block, Nu, Nt, then the rest of e (B, K) as it was.
  std::vector<std::string> names;
  std::vector<double> values;
  // (axis, slot in the axis's parameter vector) per new parameter; axis −1: an old entry.
  std::vector<std::pair<int, Eigen::Index>> where;
  std::vector<Eigen::Index> old_index;
  for (int i = 0; i < 3; ++i) {
    names.push_back(std::string("N_") + detail::kAxis[i]);
    values.push_back(fits[static_cast<std::size_t>(i)].N_mps2_rthz);
    where.emplace_back(i, 0);
    old_index.push_back(-1);
  }
  for (int i = 0; i < 3; ++i)
    if (used[static_cast<std::size_t>(i)].orientation) {
      names.push_back(std::string("Nu_") + detail::kAxis[i]);
      values.push_back(fits[static_cast<std::size_t>(i)].cu_per_g);
      where.emplace_back(i, 1);
      old_index.push_back(-1);
    }
  for (int i = 0; i < 3; ++i)
    if (used[static_cast<std::size_t>(i)].temperature) {
      names.push_back(std::string("Nt_") + detail::kAxis[i]);
      values.push_back(fits[static_cast<std::size_t>(i)].ct_per_K);
      where.emplace_back(i, used[static_cast<std::size_t>(i)].orientation ? 2 : 1);
      old_index.push_back(-1);
    }
  for (std::size_t j = 0; j < e.names.size(); ++j) {
    const std::string& n = e.names[j];
    if (n == "N_x" || n == "N_y" || n == "N_z") continue;
    names.push_back(n);
    values.push_back(e.values(static_cast<Eigen::Index>(j)));
    where.emplace_back(-1, 0);
    old_index.push_back(static_cast<Eigen::Index>(j));
  }
  const auto P = static_cast<Eigen::Index>(names.size());
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(P, P);
  for (Eigen::Index a = 0; a < P; ++a)
    for (Eigen::Index b = 0; b < P; ++b) {
      const auto& wa = where[static_cast<std::size_t>(a)];
      const auto& wb = where[static_cast<std::size_t>(b)];
      if (wa.first >= 0 && wa.first == wb.first)
        C(a, b) = cov[static_cast<std::size_t>(wa.first)](wa.second, wb.second);
      else if (wa.first < 0 && wb.first < 0)
        C(a, b) =
            e.covariance(old_index[static_cast<std::size_t>(a)], old_index[static_cast<std::size_t>(b)]);
    }
  e.names = names;
  e.values = Eigen::Map<const Eigen::VectorXd>(values.data(), P);
  e.covariance = C;
  for (const auto& u : undetermined) e.observability.undetermined.push_back(u);
  for (const auto& r : reasons) e.observability.reason += (e.observability.reason.empty() ? "" : "; ") + r;
  std::string terms;
  if (want.orientation) terms = "Nu (per g of the axis's input)";
  if (want.temperature)
    terms += std::string(terms.empty() ? "" : " and ") + "Nt (per K about theta0 = " + fmt(theta0) + " C, " +
             (in.theta0_c ? "given" : "the mean of the intervals' temperatures") + ")";
  notes.insert(notes.begin(),
               "white noise sd_i = N_i sqrt(f_s) (1 + Nu_i |u_i|/g + Nt_i (theta - theta0)); "
               "terms asked for: " +
                   terms + "; N is the density at u = 0" + (want.temperature ? ", theta = theta0" : "") +
                   "; fitted by maximum likelihood over the intervals' residual variances");
  if (!undetermined.empty()) {
    std::string why;
    for (const auto& r : reasons) why += (why.empty() ? "" : "; ") + r;
    notes.push_back("not determined: " + detail::join(undetermined) + ": " + why);
  }
  for (auto& n : notes) e.notes.push_back(n);
}

}  // namespace accelbench::calib
