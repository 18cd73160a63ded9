// Truth family "thermal": known_pose_thermal's M, b, TB, TSF (and the quadratic terms) at the
// estimate's reference temperature, and the Cramér–Rao bound of its measurement model.
//
// The sensor's coefficients are about its own θ0 (params.det.theta0_c); at the estimate's
// reference θr (d = θr − θ0), with the model linear in Δθ:
//   b(θr) = K0 + turn-on + TB d,   M(θr) = diag(1 + TSF d) M,   TSF(θr) = TSF / (1 + TSF d),
//   TB unchanged, TBq = TSFq = 0 (the simulated sensor has no quadratic term).
// Bound: calib::thermal_information at that truth over the intervals associated with a pose
// (the estimator's own input), f = the truth mean specific force, Δ = the interval's mean
// temperature − θr, w = samples/σ² per axis; inverted.
#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "accelbench/calib/thermal.hpp"
#include "truth_families.hpp"

namespace accelbench::study {

namespace {

calib::ThermalModel thermal_truth(const TrialTruth& t, double theta_ref_c) {
  const auto& det = t.params.det;
  const double d = theta_ref_c - det.theta0_c;
  calib::ThermalModel m;
  const Vec3 scale = Vec3::Ones() + det.TSF_per_K * d;
  m.M = scale.asDiagonal() * t.linear.M;
  m.b_mps2 = t.linear.b_mps2 + det.TB_mps2_per_K * d;
  m.TB_mps2_per_K = det.TB_mps2_per_K;
  m.TSF_per_K = det.TSF_per_K.cwiseQuotient(scale);
  return m;
}

}  // namespace

TruthFamily thermal_truth_family() {
  TruthFamily f;
  f.name = "thermal";
  f.claims = [](const std::string& method, const calib::Estimate& e) {
    return method == "known_pose_thermal" || e.method == "known_pose_thermal";
  };
  f.models = [](const std::string& method, const Scenario&) -> std::optional<unsigned> {
    return method == "known_pose_thermal" ? std::optional<unsigned>(kCrlbTemperature) : std::nullopt;
  };
  f.evaluate = [](const std::string&, const calib::Estimate& e, bool, const TruthContext& ctx) {
    const double theta_ref = e.theta0_c ? *e.theta0_c : ctx.truth.params.det.theta0_c;
    const bool quadratic = e.index("TBq0") >= 0;
    const calib::ThermalModel m = thermal_truth(ctx.truth, theta_ref);
    const std::vector<std::string> names = calib::thermal_names(quadratic);
    const Eigen::VectorXd tv = calib::thermal_vector(m, quadratic);
    const auto idx = [&](const std::string& n) -> Eigen::Index {
      for (std::size_t j = 0; j < names.size(); ++j)
        if (names[j] == n) return static_cast<Eigen::Index>(j);
      return -1;
    };
    TruthAndBound out;
    const auto P = static_cast<Eigen::Index>(e.names.size());
    out.truth = Eigen::VectorXd::Constant(P, kNaN);
    for (Eigen::Index i = 0; i < P; ++i) {
      const Eigen::Index j = idx(e.names[static_cast<std::size_t>(i)]);
      if (j >= 0) out.truth(i) = tv(j);
    }
    // The bound, once per trial and reference.
    const std::string key = "thermal:" + std::to_string(theta_ref) + (quadratic ? ":q" : "");
    auto it = ctx.cache.find(key);
    if (it == ctx.cache.end()) {
      std::vector<calib::ThermalPoint> pts;
      for (int k : ctx.interval_of_pose) {
        if (k < 0) continue;
        const TruthInterval& iv = ctx.intervals[static_cast<std::size_t>(k)];
        calib::ThermalPoint p;
        p.f_mps2 = iv.f_B_mps2;
        p.dtheta_K = iv.temperature_c - theta_ref;
        p.w = (iv.samples / iv.sigma_mps2.array().square()).matrix();
        pts.push_back(p);
      }
      std::optional<Eigen::MatrixXd> bound;
      if (!pts.empty()) {
        const Eigen::MatrixXd H = calib::thermal_information(m, pts, quadratic);
        const Eigen::VectorXd infl = calib::variance_inflation(H);
        if (infl.allFinite())
          bound = Eigen::MatrixXd(H.ldlt().solve(Eigen::MatrixXd::Identity(H.rows(), H.cols())));
      }
      it = ctx.cache.emplace(key, std::move(bound)).first;
    }
    if (it->second) {
      const Eigen::MatrixXd& C = *it->second;
      out.bound = Eigen::MatrixXd::Constant(P, P, kNaN);
      for (Eigen::Index a = 0; a < P; ++a)
        for (Eigen::Index b = 0; b < P; ++b) {
          const Eigen::Index ja = idx(e.names[static_cast<std::size_t>(a)]);
          const Eigen::Index jb = idx(e.names[static_cast<std::size_t>(b)]);
          if (ja >= 0 && jb >= 0) (*out.bound)(a, b) = C(ja, jb);
        }
    }
    return out;
  };
  return f;
}

}  // namespace accelbench::study
