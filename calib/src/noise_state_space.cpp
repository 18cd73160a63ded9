#include "accelbench/calib/noise_state_space.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "accelbench/model/types.hpp"
#include "common.hpp"

namespace accelbench::calib {

namespace {

constexpr double kSteadyRelChange = 1e-12;  ///< P settled: the header's criterion
constexpr double kScoreStep = 1e-4;         ///< central differences in the log parameters
constexpr double kNewtonDecrement = 1e-8;   ///< ∇ℓᵀ F⁻¹ ∇ℓ at which the fit stops

}  // namespace

double rest_exact_loglik(const double* y, std::size_t n, double dt_s, const RestNoiseParams& p,
                         const RestTerms& terms, bool steady_state) {
  if (n < 2) throw Error("noise: the exact likelihood needs at least 2 samples, got " + std::to_string(n));
  if (!(dt_s > 0.0) || !std::isfinite(dt_s))
    throw Error("noise: the rest's sample interval " + detail::fmt(dt_s) + " s: expected > 0");
  constexpr double kMinusInf = -std::numeric_limits<double>::infinity();
  const double s2 = p.white_var_mps2sq;
  const double q_l = terms.random_walk ? p.rw_var_mps3sq_per_hz * dt_s : 0.0;
  double phi = 0.0, q_g = 0.0, B2 = 0.0;
  if (terms.gauss_markov) {
    const double r = dt_s / p.gm_tau_s;
    phi = std::exp(-r);
    B2 = p.gm_var_mps2sq;
    q_g = B2 * -std::expm1(-2.0 * r);  // B²(1 − φ²) without cancellation for Δt ≪ τ_c
  }
  if (!(s2 >= 0.0) || !(q_l >= 0.0) || !(B2 >= 0.0) || !std::isfinite(phi)) return kMinusInf;
  // Filtered state after y_0 (the diffuse level conditioned on it).
  double al = y[0], ag = 0.0;
  double Pll = B2 + s2, Plg = -B2, Pgg = B2;
  double ll = 0.0;
  double prev_ll = std::numeric_limits<double>::quiet_NaN(), prev_lg = prev_ll, prev_gg = prev_ll;
  for (std::size_t t = 1; t < n; ++t) {
    // Predict.
    ag *= phi;
    Pll += q_l;
    Plg *= phi;
    Pgg = phi * phi * Pgg + q_g;
    const double S = Pll + 2.0 * Plg + Pgg + s2;
    if (!(S > 0.0) || !std::isfinite(S)) return kMinusInf;
    const double ml = Pll + Plg, mg = Plg + Pgg;  // P Hᵀ
    const double kl = ml / S, kg = mg / S;
    const double size = std::max({std::abs(Pll), std::abs(Plg), std::abs(Pgg)});
    const bool settled = steady_state && std::abs(Pll - prev_ll) <= kSteadyRelChange * size &&
                         std::abs(Plg - prev_lg) <= kSteadyRelChange * size &&
                         std::abs(Pgg - prev_gg) <= kSteadyRelChange * size;
    prev_ll = Pll, prev_lg = Plg, prev_gg = Pgg;
    if (settled) {
      // Steady state: S and the gain held, the innovations recursion alone from here, as
      // a_{u+1} = C a_u + k̃ y_u (C = T (I − k H), k̃ = T k) so that v_u is off the chain of
      // dependent operations (the loop runs at the latency of two multiply-adds a sample).
      const double cll = 1.0 - kl, clg = -kl, cgl = -phi * kg, cgg = phi * (1.0 - kg), pkg = phi * kg;
      double quad = 0.0;
      for (std::size_t u = t; u < n; ++u) {
        const double v = y[u] - al - ag;
        quad += v * v;
        const double al_next = cll * al + clg * ag + kl * y[u];
        ag = cgl * al + cgg * ag + pkg * y[u];
        al = al_next;
      }
      return ll - 0.5 * (static_cast<double>(n - t) * std::log(S) + quad / S);
    }
    // Update.
    const double v = y[t] - al - ag;
    ll -= 0.5 * (std::log(S) + v * v / S);
    al += kl * v;
    ag += kg * v;
    Pll -= ml * kl;
    Plg -= ml * kg;
    Pgg -= mg * kg;
  }
  return ll;
}

RestExactFit rest_exact_fit(const double* y, std::size_t n, double dt_s, const RestTerms& terms,
                            const RestNoiseParams& start) {
  RestExactFit f;
  f.params = start;
  if (n < 2) throw Error("noise: the exact likelihood needs at least 2 samples, got " + std::to_string(n));
  const std::size_t m = n - 1;
  const LogTauBounds tb = rest_log_tau_bounds(m, dt_s);
  const int tau_row = terms.gauss_markov ? 2 : -1;
  const auto L = [&](const Eigen::VectorXd& th) {
    return rest_exact_loglik(y, n, dt_s, rest_params_at(th, terms, start), terms);
  };
  Eigen::VectorXd th = rest_log_params(start, terms);
  if (tau_row >= 0) th[tau_row] = std::clamp(th[tau_row], tb.lo, tb.hi);
  double cur = L(th);
  f.loglik = cur;
  if (!std::isfinite(cur) || !th.allFinite()) return f;
  const Eigen::Index np = th.size();
  // The metric, once at the start: the information of the maximum (rest_information), a few
  // per cent from the exact likelihood's curvature; the start is a fraction of an sd away.
  Eigen::MatrixXd F0 = rest_information(rest_params_at(th, terms, start), terms, m, dt_s);
  F0.diagonal().array() += 1e-9 * F0.diagonal().maxCoeff();
  for (f.iterations = 0; f.iterations < 40; ++f.iterations) {
    Eigen::MatrixXd F = F0;
    Eigen::VectorXd g(np);
    for (Eigen::Index j = 0; j < np; ++j) {
      Eigen::VectorXd a = th, b = th;
      a[j] += kScoreStep, b[j] -= kScoreStep;
      g[j] = (L(a) - L(b)) / (2.0 * kScoreStep);
    }
    if (!g.allFinite()) break;
    Eigen::VectorXd step = F.ldlt().solve(g);
    if (tau_row >= 0 &&
        ((th[tau_row] <= tb.lo && step[tau_row] < 0) || (th[tau_row] >= tb.hi && step[tau_row] > 0))) {
      // τ_c held at its end: the other parameters alone (the constrained maximum).
      F.row(tau_row).setZero();
      F.col(tau_row).setZero();
      F(tau_row, tau_row) = 1.0;
      g[tau_row] = 0.0;
      step = F.ldlt().solve(g);
    }
    if (!step.allFinite()) break;
    if (g.dot(step) < kNewtonDecrement) {
      f.converged = true;
      break;
    }
    const double big = step.cwiseAbs().maxCoeff();
    if (big > 2.0) step *= 2.0 / big;
    bool accepted = false;
    for (int h = 0; h < 30 && !accepted; ++h, step *= 0.5) {
      Eigen::VectorXd tn = th + step;
      if (tau_row >= 0) tn[tau_row] = std::clamp(tn[tau_row], tb.lo, tb.hi);
      const double next = L(tn);
      if (std::isfinite(next) && next >= cur) th = tn, cur = next, accepted = true;
    }
    if (!accepted) {
      f.converged = true;  // no ascent left along the scoring direction: a maximum to rounding
      break;
    }
  }
  f.params = rest_params_at(th, terms, start);
  f.loglik = cur;
  return f;
}

}  // namespace accelbench::calib
