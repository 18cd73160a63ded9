// ieee1293_tumble: per-axis IEEE Std 1293 terms from a multi-point tumble by harmonic regression.
//
// The poses are one tumble plane about a body axis k (up_B · e_k = 0 for all). For each in-plane
// axis j with the other in-plane axis p, θ = atan2(up·e_p, up·e_j) so a_j = g cos θ, a_p = g sin θ,
// and (sensor-model.md §7)
//   m_j(θ) = c0 + c1 cos θ + s1 sin θ + c2 cos 2θ + s2 sin 2θ + c3 cos 3θ
//   c0 = K0 + K1 (K2 + Kpp) g²/2,  c1 = K1 g (1 + ¾ K3 g²),  s1 = K1 δ g,
//   c2 = K1 (K2 − Kpp) g²/2,       s2 = K1 Kjp g²/2,          c3 = K1 K3 g³/4.
// A harmonic column that is zero at every pose is unseen; one in the span of the lower ones (at
// the chosen θ) is aliased onto them. Parameters that depend on an unseen or aliased column are
// refused by name. Inverting: K1 = (c1 − 3 c3)/g, K3 = 4 c3/(K1 g³), δ = s1/(K1 g),
// Kjp = 2 s2/(K1 g²), and with Kpp = 0 (stated assumption) K2 = 2 c2/(K1 g²), K0 = c0 − c2.
// With tumble_asymmetry the column |cos θ| (coefficient a = K1 δK1 g) is fitted after the
// harmonics, so the scale is K1 (1 ± δK1) for positive and negative input, δK1 = a/(K1 g)
// (dK1_j); K1 stays the mean of the two, and c0, c2 are those of the harmonics alone.
#include "accelbench/calib/tumble.hpp"

#include <Eigen/Dense>
#include <functional>

#include "common.hpp"

namespace accelbench::calib {

using detail::fmt;
using detail::join;

double tumble_angle(const Vec3& up_B, int j, int p) {
  return std::atan2(up_B.dot(Vec3::Unit(p)), up_B.dot(Vec3::Unit(j)));
}

Eigen::Matrix<double, 1, kTumbleColumns> tumble_row(double th) {
  Eigen::Matrix<double, 1, kTumbleColumns> r;
  r << 1, std::cos(th), std::sin(th), std::cos(2 * th), std::sin(2 * th), std::cos(3 * th);
  return r;
}

double tumble_asymmetry_column(double th) { return std::abs(std::cos(th)); }

std::vector<HarmonicSeen> tumble_columns_seen(const Eigen::MatrixXd& X) {
  std::vector<HarmonicSeen> out(static_cast<std::size_t>(X.cols()));
  const Eigen::Index K = X.rows();
  Eigen::MatrixXd Qb(K, 0);
  for (Eigen::Index c = 0; c < X.cols(); ++c) {
    Eigen::VectorXd v = X.col(c);
    const double n0 = v.norm();
    if (n0 <= 1e-9 * std::sqrt(static_cast<double>(K))) {
      out[static_cast<std::size_t>(c)] = HarmonicSeen::unseen;
      continue;
    }
    if (Qb.cols() > 0) v -= Qb * (Qb.transpose() * v);
    if (v.norm() <= 1e-9 * n0) {
      out[static_cast<std::size_t>(c)] = HarmonicSeen::aliased;
      continue;
    }
    Qb.conservativeResize(Eigen::NoChange, Qb.cols() + 1);
    Qb.col(Qb.cols() - 1) = v.normalized();
    out[static_cast<std::size_t>(c)] = HarmonicSeen::seen;
  }
  return out;
}

Estimate ieee1293_tumble(const CalibInput& in) {
  const std::string method = "ieee1293_tumble";
  detail::check_input(method, in, true, 3);
  const double g = in.gravity_mps2;
  const std::size_t K = in.poses.size();
  const double tol = std::sin(std::max(in.direction_tolerance_rad, 1e-9));
  int k_axis = -1;
  for (int a = 0; a < 3 && k_axis < 0; ++a) {
    bool all = true;
    for (const auto& p : in.poses) all = all && std::abs(p.up_B->dot(Vec3::Unit(a))) <= tol;
    if (all) k_axis = a;
  }
  if (k_axis < 0)
    throw Error(method +
                ": the poses are not one tumble plane about a body axis (no body axis is perpendicular "
                "to every up_B); K0..K3 and the cross terms are undetermined for this schedule");
  const std::vector<Vec3> w = detail::weights(method, in);
  if (in.noise_from_residuals) {
    // handled per axis below (σ̂² = RSS / dof)
  }

  Estimate e = detail::base_estimate(method, in);
  std::vector<double> values;
  std::vector<std::string> reasons;
  std::vector<std::pair<int, Eigen::MatrixXd>> cov_blocks;  // (first index, block)
  const std::string sk = std::to_string(k_axis);
  double rss_all = 0.0;
  int dof_all = 0;

  // The tumble axis sees no input nominally, but its own misalignment toward the plane puts
  // g (t·e_j cos θ + t·e_p sin θ) on it: fitting only a constant would leave that signal in a
  // mean whose weights are estimated, inflating its scatter. So 1, cos θ, sin θ are fitted and
  // K0 is the constant; the two slopes are nuisance.
  {
    const int j0 = (k_axis + 1) % 3, p0 = 3 - j0 - k_axis;
    const Eigen::Index nk = 3;
    if (static_cast<Eigen::Index>(K) <= nk && in.noise_from_residuals)
      throw Error(method + ": noise_from_residuals with " + std::to_string(K) +
                  " poses leaves the tumble axis no residual freedom");
    Eigen::MatrixXd A(static_cast<Eigen::Index>(K), nk);
    Eigen::VectorXd y(static_cast<Eigen::Index>(K));
    for (std::size_t k = 0; k < K; ++k) {
      const double sw = std::sqrt(w[k](k_axis));
      A.row(static_cast<Eigen::Index>(k)) =
          sw * tumble_row(tumble_angle(*in.poses[k].up_B, j0, p0)).head<3>();
      y(static_cast<Eigen::Index>(k)) = sw * in.poses[k].mean_mps2(k_axis);
    }
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
    const Eigen::VectorXd coef = qr.solve(y);
    const Eigen::MatrixXd R = qr.matrixQR().topLeftCorner(nk, nk).triangularView<Eigen::Upper>();
    const Eigen::MatrixXd Rinv = R.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(nk, nk));
    double var = (Rinv * Rinv.transpose())(0, 0);
    if (!std::isfinite(var) || !(std::abs(R(nk - 1, nk - 1)) > 1e-9 * std::abs(R(0, 0))))
      throw Error(method + ": the poses do not separate the tumble axis's constant from its cos θ and sin θ");
    if (in.noise_from_residuals)
      var *= (A * coef - y).squaredNorm() / static_cast<double>(static_cast<Eigen::Index>(K) - nk);
    e.names.push_back("K0_" + sk);
    values.push_back(coef(0));
    Eigen::MatrixXd c(1, 1);
    c(0, 0) = var;
    cov_blocks.emplace_back(static_cast<int>(values.size()) - 1, c);
    for (const char* n : {"K1_", "K2_", "K3_"}) e.observability.undetermined.push_back(n + sk);
    reasons.push_back("axis " + sk + " is the tumble axis: its input is zero at every pose, so only K0_" +
                      sk + " is seen");
  }

  const char* col_name[kTumbleColumnsMax] = {"1", "cos θ", "sin θ", "cos 2θ", "sin 2θ", "cos 3θ", "|cos θ|"};
  const int ncol = in.tumble_asymmetry ? kTumbleColumnsMax : kTumbleColumns;
  for (int j = 0; j < 3; ++j) {
    if (j == k_axis) continue;
    const int p = 3 - j - k_axis;
    const std::string sj = std::to_string(j);
    const std::string cross = (p == (j + 1) % 3 ? "Kip_" : "Kio_") + sj;
    const std::string delta = "delta_" + sj + "_" + std::to_string(p);
    Eigen::MatrixXd X(static_cast<Eigen::Index>(K), ncol);
    for (std::size_t k = 0; k < K; ++k) {
      const double th = tumble_angle(*in.poses[k].up_B, j, p);
      X.row(static_cast<Eigen::Index>(k)).head<kTumbleColumns>() = tumble_row(th);
      if (in.tumble_asymmetry)
        X(static_cast<Eigen::Index>(k), kTumbleAsymmetryColumn) = tumble_asymmetry_column(th);
    }
    // Which harmonics the pose set separates (Gram–Schmidt in order of priority).
    const auto what = tumble_columns_seen(X);
    std::array<bool, kTumbleColumnsMax> seen{};
    std::vector<int> cols;
    for (int c = 0; c < ncol; ++c) {
      const auto h = what[static_cast<std::size_t>(c)];
      if (h == HarmonicSeen::unseen)
        reasons.push_back("axis " + sj + ": " + col_name[c] + " is zero at every pose (unseen)");
      if (h == HarmonicSeen::aliased)
        reasons.push_back("axis " + sj + ": " + col_name[c] + " aliases onto lower harmonics at these " +
                          std::to_string(K) + " angles");
      if (h != HarmonicSeen::seen) continue;
      seen[static_cast<std::size_t>(c)] = true;
      cols.push_back(c);
    }
    const auto nc = static_cast<Eigen::Index>(cols.size());
    if (static_cast<Eigen::Index>(K) <= nc && in.noise_from_residuals)
      throw Error(method + ": noise_from_residuals with " + std::to_string(K) + " poses and " +
                  std::to_string(nc) + " harmonics leaves no residual freedom");
    Eigen::MatrixXd A(static_cast<Eigen::Index>(K), nc);
    Eigen::VectorXd y(static_cast<Eigen::Index>(K));
    for (std::size_t k = 0; k < K; ++k) {
      const double sw = std::sqrt(w[k](j));
      for (Eigen::Index c = 0; c < nc; ++c)
        A(static_cast<Eigen::Index>(k), c) =
            sw * X(static_cast<Eigen::Index>(k), cols[static_cast<std::size_t>(c)]);
      y(static_cast<Eigen::Index>(k)) = sw * in.poses[k].mean_mps2(j);
    }
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
    const Eigen::VectorXd coef = qr.solve(y);
    const Eigen::MatrixXd R = qr.matrixQR().topLeftCorner(nc, nc).triangularView<Eigen::Upper>();
    const Eigen::MatrixXd Rinv = R.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(nc, nc));
    Eigen::MatrixXd Ccoef = Rinv * Rinv.transpose();
    const double chi2 = (A * coef - y).squaredNorm();
    if (in.noise_from_residuals) Ccoef *= chi2 / static_cast<double>(static_cast<Eigen::Index>(K) - nc);
    dof_all += static_cast<int>(K) - static_cast<int>(nc);
    for (std::size_t k = 0; k < K; ++k) {
      double fit = 0.0;
      for (Eigen::Index c = 0; c < nc; ++c)
        fit += X(static_cast<Eigen::Index>(k), cols[static_cast<std::size_t>(c)]) * coef(c);
      rss_all += std::pow(in.poses[k].mean_mps2(j) - fit, 2);
    }
    auto position = [&](int c) {
      for (std::size_t q = 0; q < cols.size(); ++q)
        if (cols[q] == c) return static_cast<int>(q);
      return -1;
    };

    // Which parameters follow from the seen harmonics.
    const bool k1 = seen[1] && seen[5];
    const bool kpp_known = in.tumble_assume_kpp_zero;
    std::vector<std::string> pn;
    std::vector<std::function<double(const Eigen::VectorXd&)>> pf;
    auto c_of = [position](const Eigen::VectorXd& c, int h) { return c(position(h)); };
    auto K1_of = [=](const Eigen::VectorXd& c) { return (c_of(c, 1) - 3.0 * c_of(c, 5)) / g; };
    if (seen[0] && seen[3] && kpp_known) {
      pn.push_back("K0_" + sj);
      pf.push_back([=](const Eigen::VectorXd& c) { return c_of(c, 0) - c_of(c, 3); });
    } else {
      e.observability.undetermined.push_back("K0_" + sj);
      if (!kpp_known)
        reasons.push_back("axis " + sj +
                          ": K0 and K2 share the constant harmonic with Kpp (no Kpp assumption)");
    }
    if (k1) {
      pn.push_back("K1_" + sj);
      pf.push_back(K1_of);
      pn.push_back("K3_" + sj);
      pf.push_back([=](const Eigen::VectorXd& c) { return 4.0 * c_of(c, 5) / (K1_of(c) * g * g * g); });
    } else {
      e.observability.undetermined.push_back("K1_" + sj);
      e.observability.undetermined.push_back("K3_" + sj);
      if (seen[1]) {
        pn.push_back("K1eff_" + sj);  // K1 (1 + K3 g²): the inseparable combination
        pf.push_back([=](const Eigen::VectorXd& c) { return c_of(c, 1) / g; });
        reasons.push_back("axis " + sj + ": K1 and K3 inseparable (cos 3θ folds into cos θ); K1eff_" + sj +
                          " = K1 (1 + K3 g^2) is given instead");
      }
    }
    if (k1 && seen[3] && kpp_known) {
      pn.push_back("K2_" + sj);
      pf.push_back([=](const Eigen::VectorXd& c) { return 2.0 * c_of(c, 3) / (K1_of(c) * g * g); });
    } else {
      e.observability.undetermined.push_back("K2_" + sj);
    }
    if (k1 && seen[4]) {
      pn.push_back(cross);
      pf.push_back([=](const Eigen::VectorXd& c) { return 2.0 * c_of(c, 4) / (K1_of(c) * g * g); });
    } else {
      e.observability.undetermined.push_back(cross);
    }
    if (k1 && seen[2]) {
      pn.push_back(delta);
      pf.push_back([=](const Eigen::VectorXd& c) { return c_of(c, 2) / (K1_of(c) * g); });
    } else {
      e.observability.undetermined.push_back(delta);
    }
    if (in.tumble_asymmetry) {
      const std::string asym = "dK1_" + sj;
      if (k1 && seen[kTumbleAsymmetryColumn]) {
        pn.push_back(asym);
        pf.push_back(
            [=](const Eigen::VectorXd& c) { return c_of(c, kTumbleAsymmetryColumn) / (K1_of(c) * g); });
      } else {
        e.observability.undetermined.push_back(asym);
        if (what[static_cast<std::size_t>(kTumbleAsymmetryColumn)] != HarmonicSeen::seen)
          reasons.push_back("axis " + sj + ": these " + std::to_string(K) +
                            " angles cannot separate the scale asymmetry " + asym + " from K2_" + sj +
                            " and K0_" + sj +
                            " (|cos θ| has no part there beyond the fitted harmonics); 8 or more equally "
                            "spaced positions separate it");
      }
    }
    // Values and covariance by the Jacobian (central differences on the coefficients).
    const int first = static_cast<int>(values.size());
    Eigen::MatrixXd J(static_cast<Eigen::Index>(pn.size()), nc);
    for (std::size_t q = 0; q < pn.size(); ++q) {
      values.push_back(pf[q](coef));
      e.names.push_back(pn[q]);
      for (Eigen::Index c = 0; c < nc; ++c) {
        const double h = 1e-6 * std::max(1e-3, std::abs(coef(c)));
        Eigen::VectorXd cp = coef, cm = coef;
        cp(c) += h;
        cm(c) -= h;
        J(static_cast<Eigen::Index>(q), c) = (pf[q](cp) - pf[q](cm)) / (2 * h);
      }
    }
    cov_blocks.emplace_back(first, J * Ccoef * J.transpose());
  }
  if (in.tumble_assume_kpp_zero)
    e.notes.push_back("Kpp assumed 0 (the device model has no Kpp term) to split K0 from K2 in one plane");
  e.notes.push_back("tumble about body axis " + sk +
                    "; delta_j_p = misalignment of axis j toward p (rad), "
                    "K1 the scale on the input axis");
  if (values.size() <= 1) throw Error(method + ": nothing beyond K0 is determined: " + join(reasons));
  e.values = Eigen::Map<Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
  e.covariance = Eigen::MatrixXd::Zero(e.values.size(), e.values.size());
  for (const auto& [first, block] : cov_blocks)
    e.covariance.block(first, first, block.rows(), block.cols()) = block;
  e.observability.ok = true;
  e.observability.reason = join(reasons);
  e.residual_rms_mps2 = std::sqrt(rss_all / static_cast<double>(2 * K));
  e.dof = dof_all;
  return e;
}

}  // namespace accelbench::calib
