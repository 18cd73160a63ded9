#include "accelbench/study/io/calibration_check.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "accelbench/calib/faces.hpp"

namespace accelbench::study {

namespace {

using nlohmann::json;

json json_num(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }
json opt_num(const std::optional<double>& x) { return x ? json_num(*x) : json(nullptr); }

bool determined(const calib::Estimate& e) { return e.observability.undetermined.empty(); }
bool consistent(const calib::Estimate& e) { return !e.misfit && e.diagnostics.flagged.empty(); }
bool well_conditioned(const calib::Estimate& e) { return !e.diagnostics.ill_conditioned; }

std::string g4(double x) { return std::isfinite(x) ? fmt::format("{:.4g}", x) : std::string("n/a"); }

std::string chi2_words(const calib::Estimate& e) {
  if (!std::isfinite(e.chi2_per_dof)) return "no chi2 test (no residual freedom or no noise information)";
  return fmt::format("chi2/dof {:.4g} on {} dof, p = {:.3g}", e.chi2_per_dof, e.dof, e.chi2_p_value);
}

std::string direction_text(const Vec3& u) {
  const std::string f = calib::face_name(u);
  if (!f.empty() && (f[0] == '+' || f[0] == '-') && f.size() == 2) return f;
  return fmt::format("({:+.3f},{:+.3f},{:+.3f})", u(0), u(1), u(2));
}

}  // namespace

PrimaryChoice choose_primary(const std::vector<const calib::Estimate*>& est) {
  PrimaryChoice c;
  const auto pick = [&](auto&& ok) {
    int best = -1;
    for (std::size_t i = 0; i < est.size(); ++i) {
      const calib::Estimate* e = est[i];
      if (!e || !determined(*e) || !ok(*e)) continue;
      if (best < 0 || e->values.size() > est[static_cast<std::size_t>(best)]->values.size())
        best = static_cast<int>(i);
    }
    return best;
  };
  const char* why = "";
  c.index = pick([](const calib::Estimate& e) { return consistent(e) && well_conditioned(e); });
  if (c.index >= 0) {
    why = "the richest determined, well-conditioned fit consistent with the noise floor";
  } else if ((c.index = pick(well_conditioned)) >= 0) {
    why = "no fit is consistent with the noise floor: the richest determined, well-conditioned one";
  } else if ((c.index = pick([](const calib::Estimate&) { return true; })) >= 0) {
    why = "no fit is well-conditioned: the richest determined one";
  } else {
    c.reason = "no method determined its parameters";
    return c;
  }
  const calib::Estimate& e = *est[static_cast<std::size_t>(c.index)];
  c.reason = fmt::format("{}: {} ({} parameters, {}{})", e.method, why, e.values.size(), chi2_words(e),
                         e.model_selection ? ", rung " + e.model_selection->selected : std::string());
  return c;
}

CheckReport check_report(const calib::Estimate& e, const calib::CalibInput& in,
                         const std::vector<std::size_t>& interval_of_pose, ReadingsUnit unit) {
  CheckReport r;
  r.method = e.method;
  const calib::FitDiagnostics& D = e.diagnostics;
  const double g = in.gravity_mps2;
  for (std::size_t k = 0; k < in.poses.size(); ++k) {
    const calib::PoseObservation& p = in.poses[k];
    ResidualRow row;
    row.pose = k;
    if (k < interval_of_pose.size()) {
      row.interval = interval_of_pose[k];
      if (*row.interval < in.intervals.size()) {
        row.start_s = units::ns_to_s(in.intervals[*row.interval].start_ns);
        row.end_s = units::ns_to_s(in.intervals[*row.interval].end_ns);
      }
    }
    // Noise variance of the mean per axis (white: s²/n); unknown noise gives NaN errors.
    Vec3 var = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
    if (p.samples > 0 && (p.sd_mps2.array() > 0).all()) var = p.sd_mps2.cwiseAbs2() / p.samples;
    const double mn = p.mean_mps2.norm();
    if (unit == ReadingsUnit::mps2 && mn > 0) {
      const Vec3 u = p.mean_mps2 / mn;
      row.before_sigma = (mn - g) / std::sqrt(u.cwiseAbs2().dot(var));
    }
    Vec3 u_cal = p.up_B.value_or(Vec3::UnitZ());
    if (e.linear) {
      const Eigen::Matrix3d Minv = e.linear->M.inverse();
      const Vec3 f = Minv * (p.mean_mps2 - e.linear->b_mps2);
      const double fn = f.norm();
      if (fn > 0) {
        const Eigen::RowVector3d d = (f / fn).transpose() * Minv;
        row.after_sigma = (fn - g) / std::sqrt(d.array().square().matrix().dot(var.transpose()));
        if (!p.up_B) u_cal = f / fn;
      }
    } else {
      row.after_sigma = std::numeric_limits<double>::quiet_NaN();
    }
    row.direction = p.up_B ? direction_text(*p.up_B) : direction_text(u_cal);
    row.excluded = std::find(D.excluded_poses.begin(), D.excluded_poses.end(), k) != D.excluded_poses.end();
    for (std::size_t j = 0; j < D.intervals.size(); ++j) {
      const calib::IntervalCheck& ic = D.intervals[j];
      if (ic.pose != k) continue;
      row.statistic = ic.statistic;
      row.p_value = ic.p_value;
      row.flagged = ic.flagged;
      if (j < D.robust_weight.size()) row.robust_weight = D.robust_weight[j];
    }
    r.rows.push_back(row);
  }
  const std::string refit = e.model_selection ? e.model_selection->selected_method : e.method;
  // One re-fit per pose, each over all the others: quadratic in the poses. Beyond
  // kMaxLeaveOneOutPoses (a long record cut into hundreds of intervals) the re-fits would cost
  // more than the read; the per-interval check above (the deletion statistic) covers each pose.
  if (in.poses.size() > kMaxLeaveOneOutPoses) {
    r.loo_skipped =
        fmt::format("not computed for {} poses (more than {}): the per-interval check stands for it",
                    in.poses.size(), kMaxLeaveOneOutPoses);
  } else {
    try {
      r.loo = calib::leave_one_pose_out(refit, in);
      for (const calib::PosePrediction& pp : r.loo.poses)
        if (pp.determined && pp.pose < r.rows.size()) r.rows[pp.pose].loo_sigma = pp.error_norm_sigma;
    } catch (const Error&) {  // a method without a re-fit form: the rest of the check stands
    }
  }
  r.verdict = calib::verdict(e, in);
  return r;
}

json check_json(const CheckReport& r) {
  json rows = json::array();
  for (const ResidualRow& x : r.rows) {
    rows.push_back({{"pose", x.pose},
                    {"interval", x.interval ? json(*x.interval) : json(nullptr)},
                    {"start_s", x.start_s},
                    {"end_s", x.end_s},
                    {"direction", x.direction},
                    {"norm_error_before_sigma", opt_num(x.before_sigma)},
                    {"norm_error_after_sigma", json_num(x.after_sigma)},
                    {"check_statistic", json_num(x.statistic)},
                    {"check_p_value", json_num(x.p_value)},
                    {"leave_one_out_sigma", opt_num(x.loo_sigma)},
                    {"flagged", x.flagged},
                    {"excluded", x.excluded},
                    {"robust_weight", json_num(x.robust_weight)}});
  }
  json loo = json::array();
  for (const calib::PosePrediction& p : r.loo.poses) {
    json e = {{"pose", p.pose}, {"determined", p.determined}};
    if (p.determined) {
      e["error_sigma"] = {json_num(p.error_sigma(0)), json_num(p.error_sigma(1)), json_num(p.error_sigma(2))};
      e["error_norm_sigma"] = json_num(p.error_norm_sigma);
    } else {
      e["reason"] = p.reason;
    }
    loo.push_back(e);
  }
  const calib::Verdict& v = r.verdict;
  return {{"method", r.method},
          {"residuals",
           {{"units",
             "noise sd of the interval mean's norm (before: raw readings, m/s^2 only; after: "
             "corrected)"},
            {"rows", rows}}},
          {"leave_one_out", r.loo_skipped.empty() ? json{{"rms_sigma", json_num(r.loo.rms_sigma)},
                                                         {"undetermined", r.loo.undetermined},
                                                         {"poses", loo}}
                                                  : json{{"skipped", r.loo_skipped}}},
          {"verdict",
           {{"consistent_with_noise", v.consistent_with_noise},
            {"limited_by", v.limited_by},
            {"worst_parameter", v.worst_parameter},
            {"worst_ratio", json_num(v.worst_ratio)},
            {"dwell_factor", json_num(v.dwell_factor)},
            {"dwell_s", json_num(v.dwell_s)},
            {"current_dwell_s", json_num(v.current_dwell_s)},
            {"missing_faces", v.missing_faces},
            {"largest_gap_deg", json_num(v.largest_gap_deg)},
            {"text", v.text}}}};
}

std::string residual_table_text(const CheckReport& r, std::size_t max_rows) {
  std::vector<std::size_t> shown;
  if (r.rows.size() <= max_rows) {
    for (std::size_t i = 0; i < r.rows.size(); ++i) shown.push_back(i);
  } else {
    for (std::size_t i = 0; i < r.rows.size(); ++i)
      if (r.rows[i].flagged || r.rows[i].excluded) shown.push_back(i);
    std::vector<std::size_t> rest;
    for (std::size_t i = 0; i < r.rows.size(); ++i)
      if (!r.rows[i].flagged && !r.rows[i].excluded) rest.push_back(i);
    std::sort(rest.begin(), rest.end(), [&](std::size_t a, std::size_t b) {
      const double ea = std::abs(r.rows[a].after_sigma), eb = std::abs(r.rows[b].after_sigma);
      return ea > eb || (ea == eb && a < b);
    });
    for (std::size_t i = 0; i < rest.size() && shown.size() < max_rows; ++i) shown.push_back(rest[i]);
    std::sort(shown.begin(), shown.end());
  }
  std::string s = fmt::format("  {:>4} {:>8} {:>18} {:<24} {:>10} {:>10} {:>9}  {}\n", "pose", "interval",
                              "time [s]", "direction", "before[σ]", "after[σ]", "loo[σ]", "flag");
  for (std::size_t i : shown) {
    const ResidualRow& x = r.rows[i];
    const std::string flag = x.excluded                ? "EXCLUDED"
                             : x.flagged               ? fmt::format("FLAGGED (p = {:.2g})", x.p_value)
                             : x.robust_weight < 0.999 ? fmt::format("weight {:.3g}", x.robust_weight)
                                                       : std::string();
    s +=
        fmt::format("  {:>4} {:>8} {:>18} {:<24} {:>10} {:>10} {:>9}  {}\n", x.pose,
                    x.interval ? std::to_string(*x.interval) : std::string("-"),
                    x.end_s > x.start_s ? fmt::format("{:.2f}-{:.2f}", x.start_s, x.end_s) : std::string("-"),
                    x.direction, x.before_sigma ? g4(*x.before_sigma) : std::string("-"), g4(x.after_sigma),
                    x.loo_sigma ? g4(*x.loo_sigma) : std::string("-"), flag);
  }
  if (shown.size() < r.rows.size())
    s += fmt::format("  ({} of {} poses shown: the flagged and the worst; all in calibration.json)\n",
                     shown.size(), r.rows.size());
  if (!r.loo_skipped.empty()) s += "  leave-one-pose-out prediction error: " + r.loo_skipped + "\n";
  if (r.loo.poses.size() > 0)
    s += fmt::format("  leave-one-pose-out prediction error: rms {} σ{}\n", g4(r.loo.rms_sigma),
                     r.loo.undetermined
                         ? fmt::format(" ({} poses not left out: the rest would not determine the model)",
                                       r.loo.undetermined)
                         : std::string());
  return s;
}

std::string std_error_header(const calib::Estimate& e) {
  return e.primary == calib::CovarianceKind::scaled ? "scaled SE" : "std error";
}

std::string fit_quality_text(const calib::Estimate& e) {
  std::string s = "  " + chi2_words(e);
  if (e.misfit)
    s += fmt::format(": MISFIT (p < {:g}); the standard errors above are scaled by sqrt(chi2/dof) = {:.3g}",
                     calib::kMisfitP, std::sqrt(std::max(1.0, e.chi2_per_dof)));
  s += "\n";
  if (e.model_selection)
    for (const calib::RungReport& r : e.model_selection->rungs) {
      s += fmt::format("  rung {} ({} parameters, {} directions){}: {}", r.rung, r.parameters,
                       r.distinct_directions, r.selected ? " SELECTED" : "", r.reason);
      if (!r.test.empty())
        s += fmt::format(" [{} test statistic {:.4g}, p = {:.3g}]", r.test, r.test_statistic, r.test_p_value);
      s += "\n";
    }
  for (const auto& n : e.diagnostics.notes) s += "  check: " + n + "\n";
  return s;
}

json fit_quality_json(const calib::Estimate& e) {
  json j = {{"parameters", e.values.size()},
            {"chi2", json_num(e.chi2)},
            {"dof", e.dof},
            {"chi2_per_dof", json_num(e.chi2_per_dof)},
            {"chi2_p_value", json_num(e.chi2_p_value)},
            {"misfit", e.misfit},
            {"primary_covariance", e.primary == calib::CovarianceKind::scaled ? "scaled" : "white"},
            {"ill_conditioned", e.diagnostics.ill_conditioned},
            {"flagged_poses", e.diagnostics.flagged},
            {"excluded_poses", e.diagnostics.excluded_poses},
            {"notes", e.diagnostics.notes}};
  if (e.model_selection) {
    json rungs = json::array();
    for (const calib::RungReport& r : e.model_selection->rungs)
      rungs.push_back({{"rung", r.rung},
                       {"method", r.method},
                       {"parameters", r.parameters},
                       {"distinct_directions", r.distinct_directions},
                       {"fitted", r.fitted},
                       {"selected", r.selected},
                       {"reason", r.reason},
                       {"chi2", json_num(r.chi2)},
                       {"dof", r.dof},
                       {"p_value", json_num(r.p_value)},
                       {"aic", json_num(r.aic)},
                       {"test", r.test},
                       {"test_statistic", json_num(r.test_statistic)},
                       {"test_p_value", json_num(r.test_p_value)}});
    j["model_selection"] = {{"selected", e.model_selection->selected},
                            {"selected_method", e.model_selection->selected_method},
                            {"level", e.model_selection->level},
                            {"rungs", rungs}};
  }
  return j;
}

}  // namespace accelbench::study
