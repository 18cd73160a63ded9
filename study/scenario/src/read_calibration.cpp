// The calibration section: external estimators, the methods to run, the interval detector.
#include <algorithm>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "accelbench/study/sys/quote.hpp"
#include "accelbench/study/sys/text.hpp"
#include "sections.hpp"

namespace accelbench::study {

const std::vector<std::string>& known_method_names() {
  // calib's methods (the opt-in ones included) but the orientation-free ladder's rungs, which
  // are calibrate's: a study runs the full orientation_free fit.
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& m : calib::extended_method_names())
      if (m != "orientation_free_gain" && m != "orientation_free_ladder") n.push_back(m);
    return n;
  }();
  return names;
}

namespace sections {

using namespace schema;

void read_calibration(const LoadContext& ctx, const YAML::Node& node, json& out, CalibrationConfig& c,
                      const sim::ScheduleSpec& s) {
  MapReader r(ctx, node, "calibration", out);
  // external first, so methods may name them
  c.external.clear();
  if (r.has("external")) {
    const YAML::Node ext = r.node("external");
    if (!ext.IsSequence()) r.fail("external", "expected a list of {name, command}, got " + scalar_text(ext));
    json& je = r.out()["external"] = json::array();
    for (std::size_t i = 0; i < ext.size(); ++i) {
      je.push_back(json::object());
      MapReader e(ctx, ext[i], "calibration.external[" + std::to_string(i) + "]", je.back());
      if (!e.has("name")) e.fail_here("missing required key 'name'");
      if (!e.has("command"))
        e.fail_here("missing required key 'command' (with {readings} {schedule} {out} placeholders)");
      const std::string name = e.string("name", "");
      const std::string cmd = e.string("command", "");
      if (e.has("shell"))
        e.fail("shell",
               "external commands run by argv only, never through a shell, so 'shell' is not a key; a "
               "pipeline or redirection belongs in a script of your own that the command names, e.g. "
               "command: \"sh my_estimator.sh {readings} {out}\"");
      if (cmd.find("{out}") == std::string::npos)
        e.fail("command", "the command must contain the {out} placeholder (where it writes its result JSON)");
      if (cmd.find("{readings}") == std::string::npos)
        e.fail("command", "the command must contain the {readings} placeholder");
      {
        // Run by argv: a command that is not a list of words fails here, not in every trial.
        std::string why;
        try {
          if (split_command_words(cmd).empty()) why = "the command is empty";
        } catch (const Error& ex) {
          why = ex.what();
        }
        if (!why.empty()) e.fail("command", why);
      }
      for (const auto& other : c.external)
        if (other.name == name) e.fail("name", "duplicate external estimator name '" + name + "'");
      e.finish();
      c.external.push_back({name, cmd});
    }
  } else {
    r.out()["external"] = json::array();
  }
  c.external_timeout_s = r.number("external_timeout_s", 30.0, Range::positive());
  if (r.has("methods")) {
    const YAML::Node m = r.node("methods");
    std::vector<std::string> names;
    if (m.IsScalar())
      names.push_back(m.Scalar());
    else if (m.IsSequence() && m.size() > 0) {
      for (std::size_t i = 0; i < m.size(); ++i) {
        if (!m[i].IsScalar())
          ctx.fail("calibration.methods[" + std::to_string(i) + "]", m[i],
                   "expected a method name, got " + scalar_text(m[i]));
        names.push_back(m[i].Scalar());
      }
    } else
      r.fail("methods", "expected a non-empty list of method names, got " + scalar_text(m));
    std::vector<std::string> valid = known_method_names();
    for (const auto& x : c.external) valid.push_back("external:" + x.name);
    valid.push_back("all");
    c.methods.clear();
    for (std::size_t i = 0; i < names.size(); ++i) {
      const std::string& n = names[i];
      const YAML::Node ni = m.IsSequence() ? m[i] : m;
      if (std::find(valid.begin(), valid.end(), n) == valid.end()) {
        const std::string near = nearest_key(n, valid);
        std::string list;
        for (const auto& v : valid) list += (list.empty() ? "" : ", ") + v;
        ctx.fail("calibration.methods" + (m.IsSequence() ? "[" + std::to_string(i) + "]" : std::string()), ni,
                 "unknown method '" + n + "': expected one of " + list +
                     (near.empty() ? "" : "; did you mean '" + near + "'?"));
      }
      if (std::find(c.methods.begin(), c.methods.end(), n) != c.methods.end())
        ctx.fail("calibration.methods", ni, "method '" + n + "' listed twice");
      c.methods.push_back(n);
    }
  }
  r.out()["methods"] = c.methods;
  // Read only when given: the resolved scenario of a study without them stays as it was.
  r.declare({"theta0_c", "thermal_quadratic", "estimate_noise", "noise", "tumble_asymmetry"});
  if (r.has("theta0_c")) c.theta0_c = r.number("theta0_c", 25.0, Range::closed(-273.15, 1000.0));
  if (r.has("thermal_quadratic")) c.thermal_quadratic = r.boolean("thermal_quadratic", false);
  if (r.has("tumble_asymmetry")) c.tumble_asymmetry = r.boolean("tumble_asymmetry", false);
  if (r.has("estimate_noise")) c.estimate_noise = r.boolean("estimate_noise", true);
  if (r.has("noise")) {
    MapReader n(ctx, r.node("noise"), "calibration.noise", r.out()["noise"]);
    c.noise_terms.orientation = n.boolean("orientation", false);
    c.noise_terms.temperature = n.boolean("temperature", false);
    n.finish();
  }
  {
    MapReader d(ctx, r.node("detector"), "calibration.detector", r.out()["detector"]);
    c.detector.window_s = d.number("window_s", 0.5, Range::positive());
    c.detector.min_interval_s = d.number("min_interval_s", 0.5, Range::positive());
    c.detector.trim_s = d.number("trim_s", 0.1, Range::nonneg());
    c.detector.threshold_factor = d.number("threshold_factor", 0.0, Range::nonneg());
    const double need = std::max(c.detector.window_s, c.detector.min_interval_s) + 2 * c.detector.trim_s;
    double dwell = s.dwell_s;
    std::string which = "schedule.dwell_s";
    for (std::size_t k = 0; k < s.poses.size(); ++k)
      if (s.poses[k].dwell_s && *s.poses[k].dwell_s < dwell)
        dwell = *s.poses[k].dwell_s, which = "schedule.poses[" + std::to_string(k) + "].dwell_s";
    if (dwell < need)
      d.fail(c.detector.window_s >= c.detector.min_interval_s ? "window_s" : "min_interval_s",
             which + " = " + fmt_num(dwell) +
                 " s is shorter than the detector needs: max(window_s, min_interval_s) + 2 trim_s = " +
                 fmt_num(need) + " s (lengthen the dwell or shrink the detector)");
    d.finish();
  }
  r.finish();
}

}  // namespace sections
}  // namespace accelbench::study
