// The linear family: M00..M22, b0..b2 and the intrinsic set, with the bounds of engine/crlb.hpp.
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

CrlbInterval to_crlb(const TruthInterval& iv) {
  CrlbInterval c;
  c.f_B_mps2 = iv.f_B_mps2;
  c.samples = iv.samples;
  c.sigma_mps2 = iv.sigma_mps2;
  return c;
}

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
      if (k >= 0) ivs.push_back(to_crlb(ctx.intervals[static_cast<std::size_t>(k)]));
    return crlb_known_pose(ivs);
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
    for (const auto& iv : ctx.intervals) ivs.push_back(to_crlb(iv));
    try {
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
