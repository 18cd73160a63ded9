// The orientation-free model ladder: bias_gain (6) → bias_gain_orthogonality (9).
#include <algorithm>
#include <cmath>

#include "accelbench/calib/diagnostics.hpp"
#include "accelbench/calib/normalisation.hpp"
#include "accelbench/calib/stats.hpp"
#include "common.hpp"
#include "fit_diagnostics.hpp"
#include "free_fit.hpp"

namespace accelbench::calib {

using detail::fmt;
using detail::fmt_p;

namespace {

constexpr detail::FreeRung kRungs[2] = {detail::FreeRung::bias_gain,
                                        detail::FreeRung::bias_gain_orthogonality};

// Fits every rung the directions allow, then chooses by the test of each richer rung against
// the one below.
Ladder climb(const CalibInput& in) {
  Ladder L;
  const std::size_t distinct = distinct_directions(in.poses);
  for (const auto rung : kRungs) {
    RungReport r;
    r.rung = detail::rung_name(rung);
    r.method = detail::rung_method(rung);
    r.parameters = detail::rung_parameters(rung);
    r.distinct_directions = distinct;
    std::optional<Estimate> fit;
    if (distinct < static_cast<std::size_t>(r.parameters)) {
      r.reason = "refused: " + std::to_string(distinct) + " distinct directions, " +
                 std::to_string(r.parameters) +
                 " needed (one equation per direction once the directions are unknown)";
    } else {
      try {
        fit = detail::fit_free(in, rung);
        r.fitted = true;
        r.chi2 = fit->chi2;
        r.dof = fit->dof;
        r.p_value = fit->chi2_p_value;
        r.aic = fit->chi2 + 2.0 * r.parameters;
      } catch (const Error& err) {
        r.reason = std::string("refused: ") + err.what();
      }
    }
    L.rungs.push_back(r);
    L.fits.push_back(std::move(fit));
  }
  if (!L.fits[0]) {
    std::string why;
    for (const auto& r : L.rungs) why += "; " + r.rung + ": " + r.reason;
    throw Error("orientation_free_ladder: no rung is determined" + why);
  }
  // Test each fitted rung against the selected one below it.
  std::size_t sel = 0;
  for (std::size_t j = 1; j < L.rungs.size(); ++j) {
    RungReport& r = L.rungs[j];
    if (!L.fits[j]) continue;
    const Estimate& lo = *L.fits[sel];
    const Estimate& hi = *L.fits[j];
    const int dp = r.parameters - L.rungs[sel].parameters;
    const double d_chi2 = std::max(0.0, lo.chi2 - hi.chi2);
    // The LR statistic is χ²(Δp) only when the noise model holds; with a misfit (or the noise
    // estimated from the residuals) it is inflated by the same factor as χ²/dof, so the F ratio.
    const bool lr = !in.noise_from_residuals && !hi.misfit;
    if (lr) {
      r.test = "LR";
      r.test_statistic = d_chi2;
      r.test_p_value = stats::chi2_sf(d_chi2, dp);
    } else if (hi.dof > 0) {
      r.test = "F";
      r.test_statistic = (d_chi2 / dp) / (hi.chi2 / hi.dof);
      r.test_p_value = stats::f_sf(r.test_statistic, dp, hi.dof);
    } else {
      r.test = "F";
      r.test_p_value = std::numeric_limits<double>::quiet_NaN();
    }
    const std::string test =
        r.test + " test " +
        (r.test == "LR" ? "delta chi2 = " + fmt(d_chi2) + " on " + std::to_string(dp) + " dof"
                        : "F = " + fmt(r.test_statistic) + " on (" + std::to_string(dp) + ", " +
                              std::to_string(hi.dof) + ") dof") +
        ", p = " + fmt_p(r.test_p_value);
    if (r.test_p_value < kLadderLevel) {
      r.reason = "selected over " + L.rungs[sel].rung + ": its extra parameters are needed (" + test + " < " +
                 fmt(kLadderLevel) + ")";
      L.rungs[sel].reason = "fitted; not selected: " + r.rung + " explains significantly more";
      sel = j;
    } else if (std::isnan(r.test_p_value)) {
      r.reason = "fitted; not selected: no residual freedom to test whether its extra parameters are needed";
    } else {
      r.reason = "fitted; not selected: its extra parameters are not needed (" + test +
                 " >= " + fmt(kLadderLevel) + ")";
    }
  }
  for (std::size_t j = 0; j < L.rungs.size(); ++j) {
    L.rungs[j].selected = j == sel;
    if (j == sel && L.rungs[j].reason.empty())
      L.rungs[j].reason = "selected: the richest rung the data determine and need";
  }
  Estimate e = *L.fits[sel];
  e.method = "orientation_free_ladder";
  ModelSelection ms;
  ms.rungs = L.rungs;
  ms.selected = L.rungs[sel].rung;
  ms.selected_method = L.rungs[sel].method;
  ms.level = kLadderLevel;
  e.notes.insert(e.notes.begin(), "model ladder: rung " + ms.selected + " (" +
                                      std::to_string(L.rungs[sel].parameters) + " parameters) selected");
  for (const auto& r : L.rungs) e.notes.push_back("rung " + r.rung + ": " + r.reason);
  e.model_selection = ms;
  L.selected = std::move(e);
  return L;
}

}  // namespace

Ladder orientation_free_ladder(const CalibInput& in) {
  if (!in.exclude_flagged) return climb(in);
  // Exclusion is decided by the richest rung that fits (a misfit of the poorer one is not a
  // disturbed pose), then the ladder climbs again on the same poses so that the rungs' χ² are
  // comparable.
  CalibInput base = in;
  base.exclude_flagged = false;
  std::optional<Estimate> richest;
  for (int j = 1; j >= 0 && !richest; --j) {
    try {
      const auto rung = kRungs[j];
      richest =
          detail::with_exclusion([rung](const CalibInput& x) { return detail::fit_free(x, rung); }, base);
    } catch (const Error&) {
    }
  }
  if (!richest || richest->diagnostics.excluded_poses.empty()) {
    Ladder L = climb(base);
    if (richest) L.selected.diagnostics.notes.push_back("exclusion of flagged intervals: none excluded");
    return L;
  }
  const std::vector<std::size_t> drop = richest->diagnostics.excluded_poses;
  Ladder L = climb(detail::without_poses(base, drop));
  std::vector<std::size_t> kept;
  for (std::size_t k = 0; k < in.poses.size(); ++k)
    if (std::find(drop.begin(), drop.end(), k) == drop.end()) kept.push_back(k);
  const auto remap = [&](Estimate& e) {
    for (auto& ic : e.diagnostics.intervals) ic.pose = kept[ic.pose];
    for (auto& k : e.diagnostics.flagged) k = kept[k];
    for (auto& k : e.diagnostics.tied_with_flagged) k = kept[k];
    for (auto& inf : e.diagnostics.influential) inf.pose = kept[inf.pose];
    e.diagnostics.excluded_poses = drop;
    detail::describe_diagnostics(e);
    e.diagnostics.notes.push_back(richest->diagnostics.notes.back());  // what the exclusion did
  };
  remap(L.selected);
  for (auto& f : L.fits)
    if (f) remap(*f);
  return L;
}

}  // namespace accelbench::calib
