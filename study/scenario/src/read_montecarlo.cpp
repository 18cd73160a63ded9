// The montecarlo section: trial count and per-trial draws (the draws themselves: draws.cpp).
#include <regex>

#include "accelbench/study/scenario/draws.hpp"
#include "accelbench/study/sys/text.hpp"
#include "sections.hpp"

namespace accelbench::study::sections {

using namespace schema;

void read_montecarlo(const LoadContext& ctx, const YAML::Node& node, json& out, MonteCarloConfig& mc) {
  MapReader r(ctx, node, "montecarlo", out);
  mc.trials = static_cast<int>(r.integer("trials", 200, 1, 100'000'000));
  mc.draws.clear();
  json& jd = r.out()["draw"] = json::object();
  if (r.has("draw")) {
    const YAML::Node d = r.node("draw");
    if (!d.IsMap()) r.fail("draw", "expected a map of key -> distribution, got " + scalar_text(d));
    static const std::regex re("^([A-Za-z_][A-Za-z0-9_.]*)(\\[([0-9]+)\\])?$");
    const std::vector<std::string> keys = drawable_keys();
    for (const auto& kv : d) {
      const std::string k = kv.first.as<std::string>();
      const std::string path = "montecarlo.draw." + k;
      std::smatch m;
      if (!std::regex_match(k, m, re))
        ctx.fail(path, kv.first, "expected a scenario key like sensor.bias_mg or sensor.bias_mg[1]");
      const std::string base = m[1].str();
      const Drawable* dr = find_drawable(base);
      if (!dr) {
        const std::string near = nearest_key(base, keys);
        std::string list;
        for (const auto& x : keys) list += (list.empty() ? "" : ", ") + x;
        ctx.fail(path, kv.first,
                 "key '" + base + "' cannot be drawn per trial: expected one of " + list +
                     (near.empty() ? "" : "; did you mean '" + near + "'?"));
      }
      int axis_lo = 0, axis_hi = dr->dims;
      if (m[3].matched) {
        const int a = std::stoi(m[3].str());
        if (a >= dr->dims)
          ctx.fail(path, kv.first,
                   "index " + std::to_string(a) + " out of range: " + base + " has " +
                       std::to_string(dr->dims) + " values");
        axis_lo = a, axis_hi = a + 1;
      }
      MapReader spec(ctx, kv.second, path, jd[k]);
      if (!kv.second.IsMap()) spec.fail_here("expected {dist: fixed|normal|uniform, ...}");
      const std::string dist = spec.string("dist", "", {"fixed", "normal", "uniform"});
      if (dist.empty()) spec.fail_here("missing required key 'dist' (fixed, normal or uniform)");
      spec.declare({"value", "mean", "sd", "low", "high"});
      auto per = [&](const std::string& key, const Range& rg) -> std::vector<double> {
        if (!spec.has(key)) spec.fail_here("dist: " + dist + " needs '" + key + "'");
        const YAML::Node n = kv.second[key];
        std::vector<double> v;
        const int n_ax = axis_hi - axis_lo;
        if (n.IsScalar())
          v.assign(static_cast<std::size_t>(n_ax), parse_number(ctx, path + "." + key, n, rg));
        else
          v = spec.parse_list(path + "." + key, n, static_cast<std::size_t>(n_ax), rg,
                              n_ax == 1 ? "a number" : "a number or one value per axis");
        spec.out()[key] = v;
        return v;
      };
      std::vector<double> a, b;
      ParamDraw::Kind kind = ParamDraw::Kind::fixed;
      if (dist == "fixed") {
        a = per("value", Range::any());
        b.assign(a.size(), 0.0);
        for (const char* bad : {"mean", "sd", "low", "high"})
          if (spec.has(bad))
            spec.fail(bad, std::string("'") + bad + "' does not go with dist: fixed (use value)");
      } else if (dist == "normal") {
        kind = ParamDraw::Kind::normal;
        a = per("mean", Range::any());
        b = per("sd", Range::nonneg());
        for (const char* bad : {"value", "low", "high"})
          if (spec.has(bad))
            spec.fail(bad, std::string("'") + bad + "' does not go with dist: normal (use mean, sd)");
      } else {
        kind = ParamDraw::Kind::uniform;
        a = per("low", Range::any());
        b = per("high", Range::any());
        for (std::size_t i = 0; i < a.size(); ++i)
          if (!(b[i] >= a[i]))
            spec.fail("high", "high (" + fmt_num(b[i]) + ") must be >= low (" + fmt_num(a[i]) + ")");
        for (const char* bad : {"value", "mean", "sd"})
          if (spec.has(bad))
            spec.fail(bad, std::string("'") + bad + "' does not go with dist: uniform (use low, high)");
      }
      spec.finish();
      for (int ax = axis_lo; ax < axis_hi; ++ax) {
        ParamDraw pd;
        pd.key = base + "[" + std::to_string(ax) + "]";
        for (const auto& existing : mc.draws)
          if (existing.key == pd.key) ctx.fail(path, kv.first, "parameter " + pd.key + " is drawn twice");
        pd.kind = kind;
        const std::size_t j = static_cast<std::size_t>(ax - axis_lo);
        pd.a = a[j] * dr->to_si;
        pd.b = b[j] * dr->to_si;
        const auto set = dr->set;
        pd.apply = [set, ax](model::SensorParams& p, double v) { set(p, ax, v); };
        mc.draws.push_back(std::move(pd));
      }
    }
  }
  r.finish();
}

}  // namespace accelbench::study::sections
