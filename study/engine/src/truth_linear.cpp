// The linear family: M00..M22, b0..b2 and the intrinsic set, with the bounds of engine/crlb.hpp.
// With coloured noise (bias instability, random walk, anti-alias filter, quantization) the bounds
// are the whole-noise ones (crlb_*_noise); with white noise alone the white ones, bit for bit.
// The bias estimand is b = K0 + turn-on (+ TB (θ − θ0)): the random walk starts at 0 at the
// record's first sample and the Gauss–Markov process has mean 0, so both are noise of the means,
// not part of b.
#include <cmath>
#include <limits>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/study/engine/crlb.hpp"
#include "truth_families.hpp"

namespace accelbench::study {

namespace {

int index_in(const auto& names, const std::string& n) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == n) return static_cast<int>(i);
  return -1;
}

bool coloured(const TruthContext& ctx) { return noise_is_coloured(ctx.truth.params); }

/// Computed once per trial and shared by the methods that need it.
const std::optional<Eigen::MatrixXd>& cached(const TruthContext& ctx, const std::string& key,
                                             const std::function<std::optional<Eigen::MatrixXd>()>& make) {
  auto it = ctx.cache.find(key);
  if (it == ctx.cache.end()) it = ctx.cache.emplace(key, make()).first;
  return it->second;
}

/// Known poses, 12 parameters: the intervals associated with poses, in pose order.
const std::optional<Eigen::MatrixXd>& known12(const TruthContext& ctx) {
  return cached(ctx, "linear.known12", [&] {
    std::vector<CrlbInterval> ivs;
    for (int k : ctx.interval_of_pose)
      if (k >= 0)
        ivs.push_back(to_crlb(ctx.intervals[static_cast<std::size_t>(k)], ctx.readings.sample_rate_hz));
    if (!coloured(ctx)) return crlb_known_pose(ivs);
    try {
      return crlb_known_pose_noise(ctx.truth.params, ivs, ctx.scenario.rig.physics_rate_hz);
    } catch (const Error&) {
      return std::optional<Eigen::MatrixXd>();
    }
  });
}

const std::optional<Eigen::MatrixXd>& intrinsic_known(const TruthContext& ctx) {
  return cached(ctx, "linear.intrinsic_known", [&]() -> std::optional<Eigen::MatrixXd> {
    const auto& c12 = known12(ctx);
    if (!c12) return std::nullopt;
    const Eigen::Matrix<double, 9, 12> J = calib::intrinsic_jacobian(ctx.truth.linear);
    return Eigen::MatrixXd(J * *c12 * J.transpose());
  });
}

/// Unknown poses: every detected interval.
const std::optional<Eigen::MatrixXd>& intrinsic_free(const TruthContext& ctx) {
  return cached(ctx, "linear.intrinsic_free", [&]() -> std::optional<Eigen::MatrixXd> {
    std::vector<CrlbInterval> ivs;
    for (const auto& iv : ctx.intervals) ivs.push_back(to_crlb(iv, ctx.readings.sample_rate_hz));
    try {
      if (coloured(ctx))
        return crlb_orientation_free_noise(ctx.truth.linear, ctx.truth.params, ivs,
                                           ctx.scenario.rig.physics_rate_hz);
      return crlb_orientation_free(ctx.truth.linear, ivs);
    } catch (const Error&) {
      return std::nullopt;
    }
  });
}

}  // namespace

TruthFamily linear_family() {
  TruthFamily f;
  f.name = "linear";
  f.claims = [](const std::string&, const calib::Estimate& e) {
    for (const auto& n : e.names)
      if (index_in(model::linear_names(), n) >= 0 || index_in(model::Intrinsic::names(), n) >= 0) return true;
    return false;
  };
  // The known-pose and orientation-free bounds model the whole noise (crlb_*_noise); quantization
  // only where it acts as noise (crlb_caveats says where it does not).
  f.models = [](const std::string& method, const Scenario&) -> std::optional<unsigned> {
    if (method != "known_pose" && method != "orientation_free" && method != "known_pose_gls" &&
        method != "orientation_free_gls")
      return std::nullopt;
    return static_cast<unsigned>(kCrlbColouredNoise | kCrlbAntialias | kCrlbQuantization);
  };
  f.evaluate = [](const std::string&, const calib::Estimate& e, bool known_pose_bound,
                  const TruthContext& ctx) {
    const bool intr = is_intrinsic_set(e.names);
    const std::optional<Eigen::MatrixXd>* set_bound = nullptr;
    if (intr)
      set_bound = known_pose_bound ? &intrinsic_known(ctx) : &intrinsic_free(ctx);
    else if (known_pose_bound)
      set_bound = &known12(ctx);
    const auto n = static_cast<Eigen::Index>(e.names.size());
    TruthAndBound tb;
    tb.truth = Eigen::VectorXd::Constant(n, kNaN);
    const bool have_bound = set_bound && set_bound->has_value();
    if (have_bound) tb.bound = Eigen::MatrixXd::Constant(n, n, kNaN);
    std::vector<int> idx(e.names.size(), -1);
    for (std::size_t i = 0; i < e.names.size(); ++i) {
      const int k = intr ? index_in(model::Intrinsic::names(), e.names[i])
                         : index_in(model::linear_names(), e.names[i]);
      idx[i] = k;
      if (k >= 0)
        tb.truth[static_cast<Eigen::Index>(i)] = intr ? ctx.truth.intrinsic_vec[k] : ctx.truth.linear_vec[k];
    }
    if (have_bound)
      for (std::size_t i = 0; i < idx.size(); ++i)
        for (std::size_t j = 0; j < idx.size(); ++j)
          if (idx[i] >= 0 && idx[j] >= 0)
            (*tb.bound)(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
                (**set_bound)(idx[i], idx[j]);
    return tb;
  };
  return f;
}

}  // namespace accelbench::study
