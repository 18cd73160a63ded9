// The spin family: lever arm and size effect (calib/spin.hpp). Truth from the scenario's
// mounting lever arm and the trial's size-effect offsets; bound from the Fisher information of
// the joint model (M, b and the points) at the truth, white noise w = n/σ² per axis.
#include <cmath>
#include <limits>

#include "accelbench/calib/spin.hpp"
#include "accelbench/study/engine/crlb.hpp"
#include "accelbench/study/engine/spin_windows.hpp"
#include "truth_families.hpp"

namespace accelbench::study {

namespace {

bool spin_method(const std::string& m) { return m == "spin_lever_arm" || m == "spin_size_effect"; }

TruthAndBound evaluate_spin(const std::string& method, const calib::Estimate& e, bool,
                            const TruthContext& ctx) {
  const bool size_effect = method == "spin_size_effect";
  const auto all_names = calib::spin_parameter_names(size_effect);
  const Eigen::VectorXd theta = calib::spin_parameters_of(
      ctx.scenario.rig.lever_arm_B_m, ctx.truth.params.det.size_effect_r_B_m, size_effect);
  TruthAndBound out;
  const auto n = static_cast<Eigen::Index>(e.names.size());
  out.truth = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::quiet_NaN());
  std::vector<int> index(e.names.size(), -1);
  for (std::size_t a = 0; a < e.names.size(); ++a)
    for (std::size_t j = 0; j < all_names.size(); ++j)
      if (e.names[a] == all_names[j]) {
        index[a] = static_cast<int>(j);
        out.truth(static_cast<Eigen::Index>(a)) = theta(static_cast<Eigen::Index>(j));
      }
  // The bound: the same spin observations and static poses the estimator had, at the truth.
  const std::string key = "spin:" + method;
  auto it = ctx.cache.find(key);
  if (it == ctx.cache.end()) {
    std::optional<Eigen::MatrixXd> cov;
    try {
      const auto spins =
          calib::spin_observations(ctx.readings, spin_windows(ctx.scenario.schedule, ctx.nominal),
                                   ctx.scenario.calibration.detector.trim_s);
      std::vector<Vec3> u, w;
      for (int k : ctx.interval_of_pose) {
        if (k < 0) continue;
        const TruthInterval& iv = ctx.intervals[static_cast<std::size_t>(k)];
        u.push_back(iv.f_B_mps2 / ctx.gravity_mps2);
        w.push_back((iv.samples / iv.sigma_mps2.array().square()).matrix());
      }
      std::vector<Vec3> w_spin;
      for (const auto& s : spins) {
        const Vec3 f = ctx.gravity_mps2 * s.up_B + s.W_B * theta.head<3>();
        const Vec3 sd = white_noise_sigma(ctx.truth.params, f, ctx.scenario.sensor.temperature.start_c);
        w_spin.push_back((s.samples / sd.array().square()).matrix());
      }
      const calib::SpinGeometry geo = calib::spin_geometry(spins, size_effect);
      const Eigen::MatrixXd F = calib::spin_information(ctx.truth.linear.M, theta, geo, u, w, spins, w_spin,
                                                        ctx.gravity_mps2, size_effect);
      const Eigen::MatrixXd C = calib::spin_covariance(F, geo);
      if (C.allFinite()) {
        Eigen::MatrixXd full = Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(all_names.size()),
                                                         static_cast<Eigen::Index>(all_names.size()),
                                                         std::numeric_limits<double>::quiet_NaN());
        for (std::size_t a = 0; a < geo.determined.size(); ++a)
          for (std::size_t b = 0; b < geo.determined.size(); ++b)
            full(geo.determined[a], geo.determined[b]) =
                C(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b));
        cov = full;
      }
    } catch (const Error&) {
      cov.reset();  // no bound where the spins cannot be measured (the estimate then failed too)
    }
    it = ctx.cache.emplace(key, cov).first;
  }
  if (it->second) {
    Eigen::MatrixXd B(n, n);
    for (Eigen::Index a = 0; a < n; ++a)
      for (Eigen::Index b = 0; b < n; ++b)
        B(a, b) = index[static_cast<std::size_t>(a)] < 0 || index[static_cast<std::size_t>(b)] < 0
                      ? std::numeric_limits<double>::quiet_NaN()
                      : (*it->second)(index[static_cast<std::size_t>(a)], index[static_cast<std::size_t>(b)]);
    out.bound = B;
  }
  return out;
}

}  // namespace

TruthFamily spin_family() {
  TruthFamily f;
  f.name = "spin";
  f.claims = [](const std::string& method, const calib::Estimate&) { return spin_method(method); };
  f.models = [](const std::string& method, const Scenario&) -> std::optional<unsigned> {
    return spin_method(method) ? std::optional<unsigned>(0u) : std::nullopt;
  };
  f.evaluate = evaluate_spin;
  return f;
}

}  // namespace accelbench::study
