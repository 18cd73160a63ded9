// Exclusion of disturbed poses: re-fit without the interval flagged worst, one at a time. One at
// a time because a disturbed pose drags the fit towards itself and so inflates the residuals of
// good poses; after its removal they usually fall back below the threshold.
#include <algorithm>
#include <numeric>

#include "accelbench/calib/diagnostics.hpp"
#include "common.hpp"
#include "fit_diagnostics.hpp"
#include "free_fit.hpp"

namespace accelbench::calib::detail {

CalibInput without_poses(const CalibInput& in, const std::vector<std::size_t>& drop) {
  CalibInput out = in;
  out.poses.clear();
  for (std::size_t k = 0; k < in.poses.size(); ++k)
    if (std::find(drop.begin(), drop.end(), k) == drop.end()) out.poses.push_back(in.poses[k]);
  return out;
}

namespace {

// Pose indices of a fit on a subset back to the caller's indices.
void remap(Estimate& e, const std::vector<std::size_t>& kept) {
  FitDiagnostics& D = e.diagnostics;
  for (auto& ic : D.intervals) ic.pose = kept[ic.pose];
  for (auto& k : D.flagged) k = kept[k];
  for (auto& k : D.tied_with_flagged) k = kept[k];
  for (auto& inf : D.influential) inf.pose = kept[inf.pose];
  describe_diagnostics(e);  // the notes name poses: rewrite them with the caller's indices
}

}  // namespace

Estimate with_exclusion(const std::function<Estimate(const CalibInput&)>& fit, const CalibInput& in) {
  CalibInput cur = in;
  cur.exclude_flagged = false;
  cur.diagnostics = true;  // the flags decide what is excluded
  std::vector<std::size_t> kept(in.poses.size());
  std::iota(kept.begin(), kept.end(), std::size_t{0});
  Estimate e = fit(cur);
  const double chi2_dof_before = e.chi2_per_dof;
  const std::size_t limit = in.max_excluded > 0 ? in.max_excluded : in.poses.size() / 4;
  std::vector<std::size_t> excluded;
  std::vector<std::string> what;
  std::string stop;
  while (!e.diagnostics.flagged.empty()) {
    // Leaving out the largest residuals of a systematic misfit would hide it, not fix it.
    const FitDiagnostics& D = e.diagnostics;
    if (e.misfit && D.dof_without_flagged > 0 &&
        chi2_sf(D.chi2_without_flagged, D.dof_without_flagged) < kMisfitP) {
      stop = "not excluded: without the flagged interval(s) chi2/dof would still be " +
             fmt(D.chi2_without_flagged / D.dof_without_flagged) + " (a systematic misfit)";
      break;
    }
    if (excluded.size() >= limit) {
      stop = "stopped at the limit of " + std::to_string(limit) +
             " excluded poses with interval(s) still flagged";
      break;
    }
    // The worst flagged interval: the smallest p-value (largest statistic on ties, e.g. both 0).
    const IntervalCheck* worst = nullptr;
    for (const auto& ic : e.diagnostics.intervals)
      if (ic.flagged && (!worst || ic.p_value < worst->p_value ||
                         (ic.p_value == worst->p_value && ic.statistic > worst->statistic)))
        worst = &ic;
    const std::size_t k = worst->pose;  // index into cur.poses
    const double z = worst->z;
    const CalibInput next = without_poses(cur, {k});
    try {
      Estimate en = fit(next);
      excluded.push_back(kept[k]);
      what.push_back(std::to_string(kept[k]) + " (z = " + fmt(z) + ")");
      kept.erase(kept.begin() + static_cast<std::ptrdiff_t>(k));
      cur = next;
      e = std::move(en);
    } catch (const Error& err) {
      stop = "stopped: without pose " + std::to_string(kept[k]) + " the rest does not determine the model (" +
             err.what() + ")";
      break;
    }
  }
  remap(e, kept);
  std::sort(excluded.begin(), excluded.end());
  e.diagnostics.excluded_poses = excluded;
  std::string note = excluded.empty() ? std::string("exclusion of flagged intervals: none excluded")
                                      : "excluded pose(s) " + join(what) + " and re-fitted: chi2/dof " +
                                            fmt(chi2_dof_before) + " -> " + fmt(e.chi2_per_dof);
  if (!stop.empty()) note += "; " + stop;
  e.diagnostics.notes.push_back(note);
  return e;
}

}  // namespace accelbench::calib::detail
