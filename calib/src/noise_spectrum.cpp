#include "accelbench/calib/noise_spectrum.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <unsupported/Eigen/FFT>

#include "accelbench/calib/noise_state_space.hpp"
#include "accelbench/model/types.hpp"
#include "common.hpp"

namespace accelbench::calib {

namespace {

constexpr double kPi = 3.14159265358979323846;
using cd = std::complex<double>;

/// Constants of the Gauss–Markov part that do not depend on ω.
struct GmConst {
  double phi = 0.0, one_minus_phi = 1.0, phi_m = 0.0, dphi_dlogtau = 0.0;
};

GmConst gm_const(const RestNoiseParams& p, std::size_t m, double dt_s) {
  GmConst g;
  const double r = dt_s / p.gm_tau_s;
  g.phi = std::exp(-r);
  g.one_minus_phi = -std::expm1(-r);  // keeps precision for Δt ≪ τ_c
  g.phi_m = std::exp(-r * static_cast<double>(m));
  g.dphi_dlogtau = g.phi * r;
  return g;
}

/// S̄ at one bin and its derivatives in (log σ_w², log B², log τ_c, log K²).
struct Bin {
  double S = 0.0;
  double d[4] = {0, 0, 0, 0};
};

/// cos ω_k, sin ω_k and 1 − cos ω_k (= 2 sin²(ω/2), without cancellation) of the bins of m.
struct Trig {
  std::vector<double> c, s, omc;
  explicit Trig(std::size_t m) {
    const std::size_t bins = whittle_bins(m);
    c.resize(bins), s.resize(bins), omc.resize(bins);
    for (std::size_t k = 1; k <= bins; ++k) {
      const double w = 2.0 * kPi * static_cast<double>(k) / static_cast<double>(m), h = std::sin(0.5 * w);
      c[k - 1] = std::cos(w), s[k - 1] = std::sin(w), omc[k - 1] = 2.0 * h * h;
    }
  }
};

Bin eval_bin(const RestNoiseParams& p, const RestTerms& t, const GmConst& g, double c, double s, double omc,
             std::size_t m, double dt_s, bool levels) {
  const double md = static_cast<double>(m);
  Bin b;
  b.d[0] = levels ? p.white_var_mps2sq : p.white_var_mps2sq * (2.0 - 2.0 * (1.0 - 1.0 / md) * c);
  b.S = b.d[0];
  if (t.gauss_markov) {
    const double phi = g.phi, omp = g.one_minus_phi;
    // 1 − a = (1 − φ) + φ(1 − cos ω) + iφ sin ω, written without cancellation.
    const cd one_minus_a(omp + phi * omc, phi * s);
    const cd a(phi * c, -phi * s);
    const cd P = md * one_minus_a - a * (1.0 - g.phi_m);
    const cd inv = 1.0 / one_minus_a, inv2 = inv * inv;
    const cd G = P * inv2 / md;
    const double re_gm1 = G.real() - 1.0;
    const double B2 = p.gm_var_mps2sq;
    const double coef = omp * omp / phi;
    const cd dP = -md - 1.0 + (md + 1.0) * g.phi_m;
    const cd dG = (dP + 2.0 * P * inv) * inv2 / md;
    const cd z(c, -s);
    // Levels: γ(h) = B² φ^|h|, S̄ = B² (2 Re G − 1); differences as in the header.
    const double Sg = levels ? B2 * (2.0 * G.real() - 1.0) : 2.0 * B2 * (omp - coef * re_gm1);
    const double dSg_dphi =
        levels ? 2.0 * B2 * (dG * z).real()
               : 2.0 * B2 * (-1.0 + (omp * (1.0 + phi) / (phi * phi)) * re_gm1 - coef * (dG * z).real());
    b.S += Sg;
    b.d[1] = Sg;
    b.d[2] = dSg_dphi * g.dphi_dlogtau;
  }
  if (t.random_walk && !levels) {
    b.d[3] = p.rw_var_mps3sq_per_hz * dt_s;
    b.S += b.d[3];
  }
  return b;
}

/// Index of each present log parameter in the full (σ, B, τ, K) order.
std::vector<int> present(const RestTerms& t) {
  std::vector<int> idx{0};
  if (t.gauss_markov) idx.insert(idx.end(), {1, 2});
  if (t.random_walk) idx.push_back(3);
  return idx;
}

/// ℓ, score and information at p over the present log parameters (one pass over the bins);
/// periodogram null: the information alone.
struct Pass {
  double loglik = 0.0;
  Eigen::VectorXd score;
  Eigen::MatrixXd info;
  double gm_share = 0.0, rw_share = 0.0;  ///< the terms' largest share of S̄ over the bins
};

Pass pass(const RestNoiseParams& p, const RestTerms& t, std::size_t m, double dt_s, const double* I,
          const Trig& trig, bool levels) {
  const auto idx = present(t);
  const auto n = static_cast<Eigen::Index>(idx.size());
  Pass out;
  out.score = Eigen::VectorXd::Zero(n);
  out.info = Eigen::MatrixXd::Zero(n, n);
  const GmConst g = t.gauss_markov ? gm_const(p, m, dt_s) : GmConst{};
  const std::size_t bins = whittle_bins(m);
  Eigen::Matrix<double, 4, 1> v;
  for (std::size_t k = 1; k <= bins; ++k) {
    const Bin b = eval_bin(p, t, g, trig.c[k - 1], trig.s[k - 1], trig.omc[k - 1], m, dt_s, levels);
    out.gm_share = std::max(out.gm_share, b.d[1] / b.S);
    out.rw_share = std::max(out.rw_share, b.d[3] / b.S);
    for (Eigen::Index j = 0; j < n; ++j) v[j] = b.d[idx[static_cast<std::size_t>(j)]] / b.S;
    const auto vj = v.head(n);
    out.info.noalias() += vj * vj.transpose();
    if (I) {
      const double r = I[k - 1] / b.S;
      out.loglik -= std::log(b.S) + r;
      out.score += (r - 1.0) * vj;
    }
  }
  return out;
}

}  // namespace

Eigen::VectorXd rest_log_params(const RestNoiseParams& p, const RestTerms& t) {
  const double all[4] = {std::log(p.white_var_mps2sq), std::log(p.gm_var_mps2sq), std::log(p.gm_tau_s),
                         std::log(p.rw_var_mps3sq_per_hz)};
  const auto idx = present(t);
  Eigen::VectorXd th(static_cast<Eigen::Index>(idx.size()));
  for (std::size_t j = 0; j < idx.size(); ++j) th[static_cast<Eigen::Index>(j)] = all[idx[j]];
  return th;
}

RestNoiseParams rest_params_at(const Eigen::VectorXd& th, const RestTerms& t, const RestNoiseParams& base) {
  RestNoiseParams p = base;
  const auto idx = present(t);
  for (std::size_t j = 0; j < idx.size(); ++j) {
    const double v = std::exp(th[static_cast<Eigen::Index>(j)]);
    switch (idx[j]) {
      case 0:
        p.white_var_mps2sq = v;
        break;
      case 1:
        p.gm_var_mps2sq = v;
        break;
      case 2:
        p.gm_tau_s = v;
        break;
      default:
        p.rw_var_mps3sq_per_hz = v;
        break;
    }
  }
  if (!t.gauss_markov) p.gm_var_mps2sq = 0.0;
  if (!t.random_walk) p.rw_var_mps3sq_per_hz = 0.0;
  return p;
}

LogTauBounds rest_log_tau_bounds(std::size_t m, double dt_s) {
  return {std::log(kWhittleTauMinSamples * dt_s),
          std::log(static_cast<double>(m) * dt_s / kWhittleTauMaxFraction)};
}

std::size_t smooth_length(std::size_t n) {
  for (std::size_t L = n; L > 0; --L) {
    std::size_t r = L;
    for (std::size_t f : {2u, 3u, 5u, 7u})
      while (r % f == 0) r /= f;
    if (r == 1) return L;
  }
  return 0;
}

std::size_t whittle_length(std::size_t rest_samples) {
  return rest_samples < 2 ? 0 : smooth_length(rest_samples - 1);
}

std::size_t whittle_bins(std::size_t m) { return m < 1 ? 0 : (m - 1) / 2; }

RestSpectrum rest_spectrum(const double* y, std::size_t n, double dt_s) {
  if (n < 8)
    throw Error("noise: the rest has " + std::to_string(n) + " samples; its spectrum needs at least 8");
  if (!(dt_s > 0.0) || !std::isfinite(dt_s))
    throw Error("noise: the rest's sample interval " + detail::fmt(dt_s) + " s: expected > 0");
  RestSpectrum s;
  s.dt_s = dt_s;
  s.m = whittle_length(n);
  std::vector<cd> x(s.m), X;
  Eigen::FFT<double> fft;
  const std::size_t bins = whittle_bins(s.m);
  for (const bool levels : {false, true}) {
    for (std::size_t t = 0; t < s.m; ++t) x[t] = cd(levels ? y[t] - y[0] : y[t + 1] - y[t], 0.0);
    fft.fwd(X, x);
    auto& I = levels ? s.level_periodogram : s.periodogram;
    I.resize(bins);
    for (std::size_t k = 1; k <= bins; ++k) I[k - 1] = std::norm(X[k]) / static_cast<double>(s.m);
  }
  s.levels.resize(s.m + 1);
  for (std::size_t t = 0; t <= s.m; ++t) s.levels[t] = y[t] - y[0];
  return s;
}

double expected_periodogram(const RestNoiseParams& p, std::size_t k, std::size_t m, double dt_s,
                            bool levels) {
  const RestTerms t{p.gm_var_mps2sq > 0.0, p.rw_var_mps3sq_per_hz > 0.0};
  const double w = 2.0 * kPi * static_cast<double>(k) / static_cast<double>(m), h = std::sin(0.5 * w);
  return eval_bin(p, t, t.gauss_markov ? gm_const(p, m, dt_s) : GmConst{}, std::cos(w), std::sin(w),
                  2.0 * h * h, m, dt_s, levels)
      .S;
}

Eigen::MatrixXd whittle_information(const RestNoiseParams& p, const RestTerms& terms, std::size_t m,
                                    double dt_s, bool levels) {
  return pass(p, terms, m, dt_s, nullptr, Trig(m), levels).info;
}

Eigen::MatrixXd spectral_information(const RestNoiseParams& p, const RestTerms& terms, std::size_t m,
                                     double dt_s) {
  const auto idx = present(terms);
  const auto n = static_cast<Eigen::Index>(idx.size());
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(n, n);
  const Trig trig(m);
  const GmConst g = terms.gauss_markov ? gm_const(p, m, dt_s) : GmConst{};
  // 1 − φ² and its derivative in φ, without cancellation for Δt ≪ τ_c.
  const double one_minus_phi2 = g.one_minus_phi * (1.0 + g.phi);
  Eigen::Matrix<double, 4, 1> d, v;
  for (std::size_t k = 1; k <= whittle_bins(m); ++k) {
    const double omc = trig.omc[k - 1], two_omc = 2.0 * omc;
    d.setZero();
    d[0] = two_omc * p.white_var_mps2sq;
    double S = d[0];
    if (terms.gauss_markov) {
      // S_g = 2(1 − cos ω) B² (1 − φ²) / D, D = 1 + φ² − 2φ cos ω = (1 − φ)² + 2φ(1 − cos ω).
      const double D = g.one_minus_phi * g.one_minus_phi + 2.0 * g.phi * omc;
      const double Sg = two_omc * p.gm_var_mps2sq * one_minus_phi2 / D;
      const double dD_dphi = -2.0 * g.one_minus_phi + 2.0 * omc;
      const double dSg_dphi = Sg * (-2.0 * g.phi / one_minus_phi2 - dD_dphi / D);
      d[1] = Sg;
      d[2] = dSg_dphi * g.dphi_dlogtau;
      S += Sg;
    }
    if (terms.random_walk) {
      d[3] = p.rw_var_mps3sq_per_hz * dt_s;
      S += d[3];
    }
    for (Eigen::Index j = 0; j < n; ++j) v[j] = d[idx[static_cast<std::size_t>(j)]] / S;
    info.noalias() += v.head(n) * v.head(n).transpose();
  }
  return info;
}

Eigen::MatrixXd rest_bk_covariance(const RestNoiseParams& p, const RestTerms& terms,
                                   const Eigen::MatrixXd& information) {
  const int q = (terms.gauss_markov ? 2 : 0) + (terms.random_walk ? 1 : 0);
  Eigen::MatrixXd out = Eigen::MatrixXd::Constant(q, q, std::numeric_limits<double>::quiet_NaN());
  if (q == 0) return out;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(information);
  if (!lu.isInvertible()) return out;
  const Eigen::MatrixXd cov = lu.inverse();
  // Rows of B, τ_c and K in the log parameters, and dX/dlog X² = X/2, dτ/dlog τ = τ.
  std::vector<Eigen::Index> row;
  std::vector<double> jac;
  if (terms.gauss_markov) {
    row.push_back(1), jac.push_back(0.5 * std::sqrt(p.gm_var_mps2sq));
    row.push_back(2), jac.push_back(p.gm_tau_s);
  }
  if (terms.random_walk)
    row.push_back(terms.gauss_markov ? 3 : 1), jac.push_back(0.5 * std::sqrt(p.rw_var_mps3sq_per_hz));
  for (int a = 0; a < q; ++a)
    for (int b = 0; b < q; ++b) out(a, b) = jac[a] * jac[b] * cov(row[a], row[b]);
  return out;
}

Eigen::MatrixXd rest_information(const RestNoiseParams& p, const RestTerms& terms, std::size_t m,
                                 double dt_s) {
  // With a walk the fit is the exact maximum, whose information is S's, not S̄'s (the header).
  if (terms.random_walk) return spectral_information(p, terms, m, dt_s);
  return whittle_information(p, terms, m, dt_s, whittle_in_levels(terms));
}

Eigen::MatrixXd rest_bk_bound(const RestNoiseParams& p, const RestTerms& terms, std::size_t m, double dt_s) {
  return rest_bk_covariance(p, terms, rest_information(p, terms, m, dt_s));
}

WhittleFit whittle_fit(const RestSpectrum& s, const RestTerms& terms, const RestNoiseParams& start,
                       bool levels) {
  if (levels && terms.random_walk) throw Error("noise: a random walk has no spectrum in levels");
  const double* I = levels ? s.level_periodogram.data() : s.periodogram.data();
  WhittleFit f;
  f.terms = terms;
  const LogTauBounds tau_bounds = rest_log_tau_bounds(s.m, s.dt_s);
  const double log_tau_lo = tau_bounds.lo, log_tau_hi = tau_bounds.hi;
  const int tau_row = terms.gauss_markov ? 2 : -1;
  Eigen::VectorXd th = rest_log_params(start, terms);
  if (tau_row >= 0) th[tau_row] = std::clamp(th[tau_row], log_tau_lo, log_tau_hi);
  RestNoiseParams p = rest_params_at(th, terms, start);
  const Trig trig(s.m);
  Pass cur = pass(p, terms, s.m, s.dt_s, I, trig, levels);
  for (f.iterations = 0; f.iterations < 60; ++f.iterations) {
    // A small ridge: with a term near zero (or τ_c near either end) F is near singular.
    Eigen::MatrixXd F = cur.info;
    F.diagonal().array() += 1e-9 * cur.info.diagonal().maxCoeff();
    Eigen::VectorXd step = F.ldlt().solve(cur.score);
    if (tau_row >= 0 && ((th[tau_row] <= log_tau_lo && step[tau_row] < 0) ||
                         (th[tau_row] >= log_tau_hi && step[tau_row] > 0))) {
      // τ_c held at its end: a step in the other parameters alone (the constrained maximum).
      F.row(tau_row).setZero();
      F.col(tau_row).setZero();
      F(tau_row, tau_row) = 1.0;
      Eigen::VectorXd g = cur.score;
      g[tau_row] = 0.0;
      step = F.ldlt().solve(g);
    }
    if (!step.allFinite()) break;
    const double big = step.cwiseAbs().maxCoeff();
    if (big > 2.0) step *= 2.0 / big;
    bool accepted = false;
    for (int h = 0; h < 30 && !accepted; ++h, step *= 0.5) {
      Eigen::VectorXd tn = th + step;
      if (tau_row >= 0) tn[tau_row] = std::clamp(tn[tau_row], log_tau_lo, log_tau_hi);
      const RestNoiseParams pn = rest_params_at(tn, terms, p);
      Pass nxt = pass(pn, terms, s.m, s.dt_s, I, trig, levels);
      if (std::isfinite(nxt.loglik) && nxt.loglik >= cur.loglik - 1e-12 * std::abs(cur.loglik)) {
        const double moved = (tn - th).cwiseAbs().maxCoeff(), gain = nxt.loglik - cur.loglik;
        th = tn, p = pn, cur = std::move(nxt), accepted = true;
        if (moved < 1e-7 || (h < 3 && gain < 1e-4)) f.converged = true;
      }
    }
    if (!accepted) {
      f.converged = true;  // no ascent left along the scoring direction: a maximum to rounding
      break;
    }
    // A term whose share of S̄ is below 1e-7 in every bin has gone to zero: its log parameter
    // would only walk on towards −∞ without changing ℓ (the likelihood-ratio test drops it).
    if ((terms.gauss_markov && cur.gm_share < 1e-7) || (terms.random_walk && cur.rw_share < 1e-7))
      f.converged = true;
    if (f.converged) break;
  }
  f.params = p;
  f.loglik = cur.loglik;
  return f;
}

RestNoiseParams whittle_start(const RestSpectrum& s, const double* gm_sd_mps2, const double* gm_tau_s,
                              const double* rw_mps3_rthz) {
  RestNoiseParams p;
  const std::size_t bins = s.periodogram.size();
  const double md = static_cast<double>(s.m);
  const auto omc2 = [&](std::size_t k) {
    return 2.0 - 2.0 * std::cos(2.0 * kPi * static_cast<double>(k) / md);
  };
  double num = 0.0, den = 0.0;
  for (std::size_t k = bins / 2 + 1; k <= bins; ++k) num += s.periodogram[k - 1], den += omc2(k);
  p.white_var_mps2sq = den > 0.0 && num > 0.0 ? num / den : 1e-12;
  const std::size_t low = std::min<std::size_t>(bins, std::max<std::size_t>(8, bins / 500));
  double excess = 0.0;
  for (std::size_t k = 1; k <= low; ++k) excess += s.periodogram[k - 1] - p.white_var_mps2sq * omc2(k);
  const double floor_var = 1e-4 * p.white_var_mps2sq * omc2(low);
  p.rw_var_mps3sq_per_hz = rw_mps3_rthz && *rw_mps3_rthz > 0.0
                               ? *rw_mps3_rthz * *rw_mps3_rthz
                               : std::max(excess / static_cast<double>(low), floor_var) / s.dt_s;
  if (gm_sd_mps2 && gm_tau_s && *gm_sd_mps2 > 0.0 && *gm_tau_s > 0.0) {
    p.gm_var_mps2sq = *gm_sd_mps2 * *gm_sd_mps2;
    p.gm_tau_s = *gm_tau_s;
  } else {
    // A weak Gauss–Markov term at τ_c = T/30: its plateau a tenth of the white part at the corner.
    p.gm_tau_s = md * s.dt_s / 30.0;
    const double r = s.dt_s / p.gm_tau_s;
    p.gm_var_mps2sq = 0.1 * p.white_var_mps2sq * r * r / (-std::expm1(-2.0 * r));
  }
  return p;
}

RestNoiseEstimate rest_noise_estimate(const RestSpectrum& s, const RestNoiseParams& start) {
  RestNoiseEstimate e;
  const double T_s = static_cast<double>(s.m) * s.dt_s;
  const double lo = kWhittleTauMinSamples * s.dt_s, hi = T_s / kWhittleTauMaxFraction;
  // On the differences (the only form with a random walk): the full model and each term alone.
  const WhittleFit full = whittle_fit(s, {true, true}, start);
  const WhittleFit gm_only = whittle_fit(s, {true, false}, full.params);
  const WhittleFit rw_only = whittle_fit(s, {false, true}, full.params);
  const double lr_gm_beyond = 2.0 * (full.loglik - rw_only.loglik),
               lr_rw_beyond = 2.0 * (full.loglik - gm_only.loglik);
  const bool need_gm = lr_gm_beyond > kWhittleLrGaussMarkov, need_rw = lr_rw_beyond > kWhittleLrRandomWalk;
  // Neither needed beside the other: the one that explains the record better alone (a
  // Gauss–Markov term of long τ_c and a walk look alike but at the lowest bins; one parameter
  // more for the Gauss–Markov term: Akaike's penalty).
  const bool pick_gm = need_gm || (!need_rw && gm_only.loglik - 3.0 > rw_only.loglik - 2.0);
  if (need_gm && need_rw) {
    e.fit = full;
    e.lr_gauss_markov = lr_gm_beyond;
    e.lr_random_walk = lr_rw_beyond;
  } else if (pick_gm) {
    // Without a random walk the record is stationary in levels: fit and test there.
    const WhittleFit with_gm = whittle_fit(s, {true, false}, gm_only.params, true);
    const WhittleFit white = whittle_fit(s, {false, false}, with_gm.params, true);
    e.lr_gauss_markov = 2.0 * (with_gm.loglik - white.loglik);
    e.lr_random_walk = lr_rw_beyond;
    e.fit = e.lr_gauss_markov > kWhittleLrGaussMarkov ? with_gm : white;
  } else {
    const WhittleFit white = whittle_fit(s, {false, false}, rw_only.params);
    e.lr_random_walk = 2.0 * (rw_only.loglik - white.loglik);
    e.lr_gauss_markov = lr_gm_beyond;
    e.fit = e.lr_random_walk > kWhittleLrRandomWalk ? rw_only : white;
  }
  const auto not_significant = [](double lr, double level) {
    return "it does not raise the likelihood significantly (2 log LR " + detail::fmt(lr) +
           " <= " + detail::fmt(level) + ", 0.1 % level)";
  };
  if (e.fit.terms.gauss_markov) {
    const double tau = e.fit.params.gm_tau_s;
    if (tau <= lo * (1 + 1e-6) || tau >= hi * (1 - 1e-6)) {
      e.why_no_gauss_markov = "its correlation time reaches the end of what the " + detail::fmt(T_s) +
                              " s rest resolves (2 samples to T/30)";
      if (!e.fit.terms.random_walk && tau >= hi * (1 - 1e-6)) {
        // A Gauss–Markov term at the longest τ_c without a walk is the walk seen through it.
        const WhittleFit white = whittle_fit(s, {false, false}, rw_only.params);
        e.lr_random_walk = 2.0 * (rw_only.loglik - white.loglik);
        e.fit = e.lr_random_walk > kWhittleLrRandomWalk ? rw_only : white;
      } else {
        const RestTerms t{false, e.fit.terms.random_walk};
        e.fit = whittle_fit(s, t, e.fit.params, whittle_in_levels(t));
      }
    }
  } else {
    e.why_no_gauss_markov = not_significant(e.lr_gauss_markov, kWhittleLrGaussMarkov);
  }
  if (!e.fit.terms.random_walk)
    e.why_no_random_walk = not_significant(e.lr_random_walk, kWhittleLrRandomWalk);
  // With a walk the differences' periodogram shares one boundary term across the low bins
  // (noise_spectrum.hpp, Levels): the exact likelihood has none, and its maximum is the estimate.
  if (e.fit.terms.random_walk && s.levels.size() == s.m + 1) {
    const RestExactFit x =
        rest_exact_fit(s.levels.data(), s.levels.size(), s.dt_s, e.fit.terms, e.fit.params);
    if (std::isfinite(x.loglik)) {
      e.fit.params = x.params;
      e.exact = true;
      e.exact_loglik = x.loglik;
      e.exact_iterations = x.iterations;
    }
  }
  e.covariance = rest_bk_bound(e.fit.params, e.fit.terms, s.m, s.dt_s);
  return e;
}

}  // namespace accelbench::calib
