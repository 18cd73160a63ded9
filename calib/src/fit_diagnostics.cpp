#include "fit_diagnostics.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <tuple>

#include "accelbench/calib/diagnostics.hpp"
#include "accelbench/calib/stats.hpp"
#include "common.hpp"

namespace accelbench::calib {

double chi2_sf(double x, double dof) { return stats::chi2_sf(x, dof); }
double f_sf(double f, double d1, double d2) { return stats::f_sf(f, d1, d2); }

namespace detail {

namespace {

// Stack-allocated up to the largest model (12 parameters) and a pose's 3 components: the
// diagnostics run inside every estimate, and heap traffic of small dynamic matrices was most of
// their cost.
constexpr int kMaxP = 12;
using RowBlock = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, kMaxP>;  // m × p
using PMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxP, kMaxP>;  // p × p
using PCol = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxP, 1>;                   // p
using PxM = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxP, 3>;       // p × m
using MMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;          // m × m
using MCol = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1>;                       // m
using FBlock = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic>;  // a score test's columns

// Eigenvalues of I − H_kk (in [0, 1]) below this are zero: the pose alone determines that
// combination (leverage 1; without the pose its SE would grow more than 1000 times).
constexpr double kZeroEigen = 1e-6;

struct Restricted {
  std::vector<RowBlock> Xt;                                          // (3 − nu) × p
  std::vector<MCol> rt;                                              // 3 − nu
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 3>> Q;  // 3 × (3 − nu)
  std::vector<int> nu;
};

Restricted restrict(const LinearisedFit& f) {
  Restricted R;
  const std::size_t K = f.X.size();
  for (std::size_t k = 0; k < K; ++k) {
    const auto nu = static_cast<int>(f.Xu[k].cols());
    Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 3> Q;
    if (nu == 0) {
      Q = Eigen::Matrix3d::Identity();
    } else {
      const Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 3> Xu = f.Xu[k];
      const Eigen::HouseholderQR<Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 3>> qr(Xu);
      const Eigen::Matrix3d full = qr.householderQ() * Eigen::Matrix3d::Identity();
      Q = full.rightCols(3 - nu);
    }
    R.Xt.push_back(Q.transpose() * f.X[k]);
    R.rt.push_back(Q.transpose() * f.r[k]);
    R.Q.push_back(Q);
    R.nu.push_back(nu);
  }
  return R;
}

// Scaled to unit diagonal: condition number and variance inflation C_jj I_jj.
void conditioning(const PMat& I, double* kappa, Eigen::VectorXd* inflation) {
  const PCol d = I.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const PMat Is = d.asDiagonal() * I * d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<PMat> es(Is);
  const double lmin = es.eigenvalues().minCoeff(), lmax = es.eigenvalues().maxCoeff();
  *kappa = lmin > 0.0 ? lmax / lmin : std::numeric_limits<double>::infinity();
  const PMat Cs =
      es.eigenvectors() * es.eigenvalues().cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
  *inflation = Cs.diagonal();
}

// F test of a block of extra columns F (per pose, 3 × f) against the rest of the misfit.
MisfitTest score_test(const std::string& term, const Restricted& R, const std::vector<FBlock>& F,
                      const PMat& C, double chi2, int dof) {
  MisfitTest t;
  t.term = term;
  const std::size_t K = F.size();
  const Eigen::Index nf = F.front().cols();
  const Eigen::Index p = C.rows();
  std::vector<FBlock> Ft(K);
  Eigen::MatrixXd XtF = Eigen::MatrixXd::Zero(p, nf);
  for (std::size_t k = 0; k < K; ++k) {
    Ft[k] = R.Q[k].transpose() * F[k];
    XtF += R.Xt[k].transpose() * Ft[k];
  }
  const Eigen::MatrixXd B = C * XtF;  // regression of F on the model's columns
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(nf, nf);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(nf);
  for (std::size_t k = 0; k < K; ++k) {
    const FBlock Fh = Ft[k] - R.Xt[k] * B;
    N += Fh.transpose() * Fh;
    g += Fh.transpose() * R.rt[k];
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(N);
  const double lmax = std::max(es.eigenvalues().maxCoeff(), 1e-300);
  double S = 0.0;
  int rank = 0;
  for (Eigen::Index j = 0; j < nf; ++j) {
    if (es.eigenvalues()(j) <= 1e-9 * lmax) continue;
    const double c = es.eigenvectors().col(j).dot(g);
    S += c * c / es.eigenvalues()(j);
    ++rank;
  }
  t.statistic = S;
  t.dof = rank;
  const int rest = dof - rank;
  if (rank == 0 || rest <= 0 || !(chi2 - S > 0.0)) {
    t.p_value = rank == 0 ? 1.0 : std::numeric_limits<double>::quiet_NaN();
    return t;
  }
  const double F_stat = (S / rank) / ((chi2 - S) / rest);
  t.p_value = stats::f_sf(F_stat, rank, rest);
  t.significant = t.p_value < kMisfitP;
  return t;
}

// T = rᵀ (I − H)⁺ r for one pose with H = X̃ C X̃ᵀ; the pseudo-inverse drops the combinations
// the pose alone determines (eigenvalue 0: leverage 1).
struct Studentised {
  double T = 0.0;
  int dof = 0;
  MCol loo;   // (I − H)⁺ r: the leave-one-out residual
  MMat Minv;  // (I − H)⁺
  bool alone = false;
};
Studentised studentise_h(const MMat& H, const MCol& rt) {
  Studentised s;
  const Eigen::Index m = H.rows();
  s.loo = MCol::Zero(m);
  s.Minv = MMat::Zero(m, m);
  const auto add = [&](double lam, const MCol& v) {
    if (lam <= kZeroEigen) {
      s.alone = true;
      return;
    }
    const double c = v.dot(rt);
    s.T += c * c / lam;
    s.loo += v * (c / lam);
    s.Minv += v * v.transpose() / lam;
    ++s.dof;
  };
  if (m == 1) {  // orientation-free: only the radius is left
    add(1.0 - H(0, 0), MCol::Ones(1));
    return s;
  }
  if (m == 3) {  // known directions: a fixed-size solver, several times faster than a dynamic one
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(Eigen::Matrix3d::Identity() - Eigen::Matrix3d(H));
    for (int j = 0; j < 3; ++j) add(es.eigenvalues()(j), MCol(es.eigenvectors().col(j)));
    return s;
  }
  const Eigen::SelfAdjointEigenSolver<MMat> es(MMat(MMat::Identity(m, m) - H));
  for (Eigen::Index j = 0; j < m; ++j) add(es.eigenvalues()(j), MCol(es.eigenvectors().col(j)));
  return s;
}

// The pose's block of the hat matrix, H = X̃ C X̃ᵀ, by coefficient-based products (the
// matrices are at most 3 × 12: general matrix-product kernels would spend their time packing).
MMat hat_block(const RowBlock& Xt, const PxM& CXt) { return Xt.lazyProduct(CXt); }

Studentised studentise(const RowBlock& Xt, const MCol& rt, const PMat& C) {
  const PxM CXt = C.lazyProduct(Xt.transpose());
  return studentise_h(hat_block(Xt, CXt), rt);
}

std::vector<FBlock> drift_columns(const LinearisedFit& f) {
  const std::size_t K = f.X.size();
  double mean = 0.0, ss = 0.0;
  for (double t : f.t) mean += t;
  mean /= static_cast<double>(K);
  for (double t : f.t) ss += (t - mean) * (t - mean);
  const double sd = ss > 0.0 ? std::sqrt(ss / static_cast<double>(K)) : 1.0;
  std::vector<FBlock> F(K, FBlock::Zero(3, 3));
  for (std::size_t k = 0; k < K; ++k)
    for (int i = 0; i < 3; ++i) F[k](i, i) = f.sqrt_w[k](i) * (f.t[k] - mean) / sd;
  return F;
}

std::vector<FBlock> second_order_columns(const LinearisedFit& f) {
  const std::size_t K = f.X.size();
  const int ab[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
  std::vector<FBlock> F(K, FBlock::Zero(3, 18));
  for (std::size_t k = 0; k < K; ++k)
    for (int i = 0; i < 3; ++i)
      for (int c = 0; c < 6; ++c) F[k](i, 6 * i + c) = f.sqrt_w[k](i) * f.u[k](ab[c][0]) * f.u[k](ab[c][1]);
  return F;
}

std::string pose_list(const std::vector<std::size_t>& poses) {
  std::string s;
  for (std::size_t i = 0; i < poses.size(); ++i) s += (i ? ", " : "") + std::to_string(poses[i]);
  return s;
}

}  // namespace

Eigen::Matrix<double, 3, 2> direction_columns(const Mat3& du, const Vec3& u) { return du * tangent_basis(u); }

void set_goodness_of_fit(Estimate& e, bool noise_known) {
  if (!noise_known || e.dof <= 0 || !std::isfinite(e.chi2)) return;
  e.chi2_per_dof = e.chi2 / e.dof;
  e.chi2_p_value = stats::chi2_sf(e.chi2, e.dof);
  e.misfit = e.chi2_p_value < kMisfitP && e.chi2_per_dof > 1.0;
  if (e.covariance.rows() > 0) e.covariance_scaled = e.covariance * std::max(1.0, e.chi2_per_dof);
  e.primary = e.misfit ? CovarianceKind::scaled : CovarianceKind::white;
  // A fit far better than the noise allows: the intervals' sd hold more than the noise of their
  // means (motion within the dwells, e.g. hand tremor, or noise correlated over the dwell). The
  // white-noise standard errors are then pessimistic; nothing is scaled down.
  if (e.chi2_p_value > 1.0 - kMisfitP && e.chi2_per_dof < 1.0)
    e.notes.push_back("chi2/dof = " + model::num(e.chi2_per_dof, 3) +
                      " is far below 1 (a fit this good has probability " +
                      model::num(1.0 - e.chi2_p_value, 2) +
                      "): the intervals' sd overstate the noise of their means (motion within the dwells "
                      "such as hand tremor, or noise correlated over the dwell), so the standard errors "
                      "are pessimistic");
}

void diagnose(Estimate& e, const LinearisedFit& f, bool noise_known) {
  FitDiagnostics& D = e.diagnostics;
  D.noise = noise_known ? "white (sd/n)" : "from the residuals";
  const std::size_t K = f.X.size();
  if (K == 0) return;
  const Eigen::Index p = f.X.front().cols();
  const Restricted R = restrict(f);
  if (p > kMaxP) {
    D.notes.push_back("diagnostics unavailable: more than " + std::to_string(kMaxP) + " parameters");
    return;
  }
  PMat S = PMat::Zero(p, p);
  for (std::size_t k = 0; k < K; ++k) S.noalias() += R.Xt[k].transpose().lazyProduct(R.Xt[k]);
  const Eigen::LDLT<PMat> ldlt(S);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().array() > 0.0).all()) {
    D.notes.push_back("diagnostics unavailable: the linearised information is singular");
    return;
  }
  const PMat C = ldlt.solve(PMat::Identity(p, p));
  const PMat G = f.G;
  const bool G_identity = G.isIdentity(0.0);  // known_pose and bias_gain report θ itself
  const PMat Crep = G * C * G.transpose();
  const PCol se = Crep.diagonal().cwiseSqrt();
  const PMat Ginv = G.inverse();
  const PMat Irep = Ginv.transpose() * S * Ginv;
  if (!C.allFinite() || !Irep.allFinite()) {
    D.notes.push_back("diagnostics unavailable: non-finite linearisation");
    return;
  }
  D.available = true;
  conditioning(Irep, &D.condition_number, &D.inflation);
  std::vector<std::string> inflated;
  for (Eigen::Index j = 0; j < D.inflation.size(); ++j)
    if (D.inflation(j) > kInflationLimit) inflated.push_back(f.names[static_cast<std::size_t>(j)]);
  D.ill_conditioned = D.condition_number > kConditionLimit || !inflated.empty();

  // Per pose on the full fit: leverage, leave-one-out error, influence. A change is measured in
  // the primary SE (scaled when the misfit is significant: a misfit moves everything with it).
  const double se_factor = e.misfit ? std::sqrt(std::max(1.0, e.chi2_per_dof)) : 1.0;
  double loo2 = 0.0;
  for (std::size_t k = 0; k < K; ++k) {
    IntervalCheck ic;
    ic.pose = f.pose[k];
    ic.residual_sigma = f.r[k];
    const PxM CXt = C.lazyProduct(R.Xt[k].transpose());
    const MMat H = hat_block(R.Xt[k], CXt);
    ic.leverage = H.trace() + R.nu[k];
    const Studentised st = studentise_h(H, R.rt[k]);
    ic.statistic = st.T;
    ic.dof = st.dof;
    ic.loo_error_sigma = st.loo.norm();
    loo2 += st.loo.squaredNorm();
    // Influence of pose k on each reported parameter.
    // A = G C X̃ᵀ: the change is −A (I − H)⁺ r and the variance without the pose grows by the
    // diagonal of A (I − H)⁺ Aᵀ (Woodbury), so no p × p product per pose.
    const PxM A = G_identity ? CXt : PxM(G.lazyProduct(CXt));
    const PCol drep = -A * st.loo;
    for (Eigen::Index j = 0; j < se.size(); ++j) {
      const double change = drep(j) / (se_factor * se(j));
      if (std::abs(change) > std::abs(ic.max_change_se)) {
        ic.max_change_se = change;
        ic.max_change_parameter = f.names[static_cast<std::size_t>(j)];
      }
    }
    if (st.alone) {
      // What the pose alone determines: along each null direction v of I − H_kk the parameters
      // move by G C X̃ᵀ v per unit residual; those within 1/10 of the largest (in their SE) go
      // undetermined without the pose (the rule of the observability check).
      std::vector<std::string> names;
      const Eigen::Index m = R.Xt[k].rows();
      const Eigen::SelfAdjointEigenSolver<MMat> es(MMat(MMat::Identity(m, m) - H));
      std::vector<bool> undetermined(static_cast<std::size_t>(se.size()), false);
      for (Eigen::Index a = 0; a < m; ++a) {
        if (es.eigenvalues()(a) > kZeroEigen) continue;
        const PCol w = (A * es.eigenvectors().col(a)).cwiseQuotient(se);
        const double wmax = w.cwiseAbs().maxCoeff();
        for (Eigen::Index j = 0; j < w.size(); ++j)
          if (std::abs(w(j)) >= 0.1 * wmax) undetermined[static_cast<std::size_t>(j)] = true;
      }
      for (std::size_t j = 0; j < undetermined.size(); ++j)
        if (undetermined[j]) names.push_back(f.names[j]);
      for (const auto& name : names) {
        Influence inf;
        inf.pose = ic.pose;
        inf.parameter = name;
        inf.undetermined_without = true;
        inf.se_ratio = std::numeric_limits<double>::infinity();
        D.influential.push_back(inf);
      }
    } else {
      const PCol se_k = (se.cwiseAbs2() + (A * st.Minv).cwiseProduct(A).rowwise().sum()).cwiseSqrt();
      for (Eigen::Index j = 0; j < se.size(); ++j) {
        const double change = drep(j) / (se_factor * se(j)), ratio = se_k(j) / se(j);
        if (std::abs(change) > kInfluenceSe || ratio > kInfluenceSeRatio) {
          Influence inf;
          inf.pose = ic.pose;
          inf.parameter = f.names[static_cast<std::size_t>(j)];
          inf.change_se = change;
          inf.se_ratio = ratio;
          D.influential.push_back(inf);
        }
      }
    }
    D.intervals.push_back(ic);
  }
  D.loo_rms_sigma = std::sqrt(loo2 / static_cast<double>(K));

  // Backward search for disturbed poses: a pose far off drags the fit and inflates the residuals
  // of good ones, so each pose is checked against the fit without the poses flagged before it
  // (with the noise known, T_k is exactly its statistic against the fit without pose k). The
  // worst beyond the threshold is flagged and taken out, until none is or a quarter are out.
  const double alpha = kIntervalFamilyAlpha / static_cast<double>(K);
  std::vector<bool> out(K, false);
  PMat SW = S;
  PCol gW = PCol::Zero(p);  // Σ over the flagged of X̃ᵀ r̃
  PCol delta = PCol::Zero(p);
  // χ² and residual dof of the fit without the intervals out (first order: θ moved by delta).
  const auto without_out = [&] {
    double chi2 = 0.0;
    int m = 0;
    for (std::size_t k = 0; k < K; ++k) {
      if (out[k]) continue;
      chi2 += (R.rt[k] - R.Xt[k] * delta).squaredNorm();
      m += static_cast<int>(R.rt[k].size());
    }
    return std::pair<double, int>{chi2, m - static_cast<int>(p)};
  };
  for (std::size_t round = 0; round <= K / 4; ++round) {
    // Round 0 is the full fit, whose statistics the loop above has.
    PMat CW;
    if (round > 0) {
      const Eigen::LDLT<PMat> lw(SW);
      if (lw.info() != Eigen::Success || !(lw.vectorD().array() > 0.0).all()) break;
      CW = lw.solve(PMat::Identity(p, p));
      delta = -CW * gW;  // the correction of θ for leaving the flagged out
    }
    // With the noise estimated from these residuals, T_k in their units is measured with a noise
    // that pose k itself inflates (a pose far off hides behind its own residual). So it is
    // divided by the noise estimated without it, (χ² − T_k) / (ν − dof_k), and T_k / dof_k is
    // F(dof_k, ν − dof_k); χ² and ν are those of the fit without the flagged intervals.
    const auto [chi2_round, nu_round] = noise_known ? std::pair<double, int>{0.0, 0} : without_out();
    std::size_t worst = K;
    for (std::size_t k = 0; k < K; ++k) {
      if (out[k]) continue;
      IntervalCheck& ic = D.intervals[k];
      if (round > 0) {
        const Studentised st = studentise(R.Xt[k], R.rt[k] - R.Xt[k] * delta, CW);
        ic.statistic = st.T;
        ic.dof = st.dof;
      }
      if (noise_known) {
        ic.p_value = ic.dof > 0 ? stats::chi2_sf(ic.statistic, ic.dof) : 1.0;
      } else {
        const int nu_without = nu_round - ic.dof;
        const double chi2_without = chi2_round - ic.statistic;
        ic.p_value = 1.0;
        if (ic.dof > 0 && nu_without > 0 && chi2_without > 0.0) {
          ic.statistic *= static_cast<double>(nu_without) / chi2_without;
          ic.p_value = stats::f_sf(ic.statistic / ic.dof, ic.dof, nu_without);
        }
      }
      ic.z = ic.dof > 0 ? stats::normal_upper_quantile(0.5 * ic.p_value) : 0.0;
      if (ic.p_value < alpha &&
          (worst == K || ic.p_value < D.intervals[worst].p_value ||
           (ic.p_value == D.intervals[worst].p_value && ic.statistic > D.intervals[worst].statistic)))
        worst = k;
    }
    if (worst == K || round == K / 4) break;
    for (std::size_t k = 0; k < K; ++k)
      if (!out[k] && k != worst && D.intervals[k].dof == D.intervals[worst].dof &&
          D.intervals[k].statistic >= 0.95 * D.intervals[worst].statistic)
        D.tied_with_flagged.push_back(D.intervals[k].pose);
    out[worst] = true;
    D.intervals[worst].flagged = true;
    D.flagged.push_back(D.intervals[worst].pose);
    SW -= R.Xt[worst].transpose() * R.Xt[worst];
    gW += R.Xt[worst].transpose() * R.rt[worst];
  }
  if (!D.flagged.empty()) {
    // χ² of the fit without the flagged intervals (first order), on its own dof.
    std::tie(D.chi2_without_flagged, D.dof_without_flagged) = without_out();
  }

  if (e.misfit && e.dof > 2) {
    D.misfit_tests.push_back(score_test("drift", R, drift_columns(f), C, e.chi2, e.dof));
    D.misfit_tests.push_back(score_test("second_order", R, second_order_columns(f), C, e.chi2, e.dof));
  }
  describe_diagnostics(e);
}

void describe_diagnostics(Estimate& e) {
  FitDiagnostics& D = e.diagnostics;
  if (!D.available) return;  // keeps the note saying why
  D.notes.clear();
  const bool noise_known = D.noise == "white (sd/n)";
  std::vector<std::string> inflated;
  for (Eigen::Index j = 0; j < D.inflation.size(); ++j)
    if (D.inflation(j) > kInflationLimit) inflated.push_back(e.names[static_cast<std::size_t>(j)]);
  // In words. σ units are those of the noise model in use.
  const std::string units = noise_known ? "noise sd of the mean" : "noise sd estimated from the residuals";
  if (e.misfit) {
    D.notes.push_back(
        "chi2/dof = " + fmt(e.chi2_per_dof) + " on " + std::to_string(e.dof) +
        " dof (p = " + fmt_p(e.chi2_p_value) +
        "): the fit is far above the noise floor the intervals' sd/n imply; standard errors scaled by "
        "sqrt(chi2/dof) = " +
        fmt(std::sqrt(e.chi2_per_dof)) + " are primary (covariance_scaled)");
    std::vector<std::string> causes;
    if (!D.flagged.empty()) {
      const int dof_rest = D.dof_without_flagged;
      const double p_rest = dof_rest > 0 ? stats::chi2_sf(D.chi2_without_flagged, dof_rest) : 1.0;
      // Flagged intervals explain the misfit only when the rest is consistent; otherwise they are
      // merely the largest residuals of a systematic misfit, and are not called its cause.
      if (dof_rest <= 0 || p_rest >= kMisfitP)
        causes.push_back("a disturbed pose: interval(s) " + pose_list(D.flagged) + " beyond the threshold" +
                         (dof_rest > 0 ? "; without them chi2/dof would be about " +
                                             fmt(D.chi2_without_flagged / dof_rest) + " (consistent)"
                                       : std::string()));
      else
        D.notes.push_back("interval(s) " + pose_list(D.flagged) +
                          " have the largest residuals, but without them chi2/dof would still be " +
                          fmt(D.chi2_without_flagged / dof_rest) +
                          ": the misfit is systematic, not one disturbed pose");
    }
    {
      for (const auto& t : D.misfit_tests) {
        if (!t.significant) continue;
        if (t.term == "drift")
          causes.push_back("drift: a linear trend in time per axis explains a significant part (F test p = " +
                           fmt_p(t.p_value) + "; bias or gain changing with time or temperature)");
        else
          causes.push_back(
              "nonlinearity or cross-coupling: second-order terms u_a u_b per axis explain a "
              "significant part (F test p = " +
              fmt_p(t.p_value) + "); the linear model lacks them");
      }
    }
    if (causes.empty())
      causes.push_back(
          "no single cause stands out: the noise of the means may exceed sd^2/n (correlated noise, "
          "vibration, too short a settling), or the model lacks a term");
    D.notes.push_back("likely causes: " + join(causes));
  } else if (!D.flagged.empty()) {
    std::string s = "interval(s) " + pose_list(D.flagged) + " beyond the 1 % family-wise threshold (z = ";
    bool first = true;
    for (const auto& ic : D.intervals)
      if (ic.flagged) {
        s += (first ? "" : ", ") + fmt(ic.z);
        first = false;
      }
    D.notes.push_back(s + " in " + units + "): a disturbed pose?");
  }
  if (!D.tied_with_flagged.empty())
    D.notes.push_back("interval(s) " + pose_list(D.tied_with_flagged) +
                      " are as far from the fit as the flagged " + pose_list(D.flagged) +
                      ": which of them is disturbed cannot be told (repeat the pose)");
  if (D.ill_conditioned) {
    std::string s = "ill-conditioned: condition number " + fmt(D.condition_number) + " (limit " +
                    fmt(kConditionLimit) + ")";
    if (!inflated.empty())
      s += "; variance inflated more than " + fmt(kInflationLimit) + "x: " + join(inflated);
    D.notes.push_back(s);
  }
  // One note per pose that something rests on.
  for (std::size_t a = 0; a < D.influential.size();) {
    std::size_t b = a;
    std::vector<std::string> undet, weak;
    while (b < D.influential.size() && D.influential[b].pose == D.influential[a].pose) {
      const Influence& inf = D.influential[b];
      if (inf.undetermined_without)
        undet.push_back(inf.parameter);
      else
        weak.push_back(inf.parameter + " (SE x" + fmt(inf.se_ratio) + ", moves " + fmt(inf.change_se) +
                       " SE)");
      ++b;
    }
    const std::string pose = "pose " + std::to_string(D.influential[a].pose);
    if (!undet.empty()) D.notes.push_back(join(undet) + " rest on " + pose + ": undetermined without it");
    if (!weak.empty()) D.notes.push_back(pose + " carries " + join(weak));
    a = b;
  }
  if (!D.robust_loss.empty()) {
    std::vector<std::string> down;
    for (std::size_t k = 0; k < D.robust_weight.size() && k < D.intervals.size(); ++k)
      if (D.robust_weight[k] < 0.999)
        down.push_back(std::to_string(D.intervals[k].pose) + " (weight " + fmt(D.robust_weight[k]) + ")");
    D.notes.push_back("robust loss " + D.robust_loss +
                      "; downweighted poses: " + (down.empty() ? std::string("none") : join(down)));
  }
}

}  // namespace detail
}  // namespace accelbench::calib
