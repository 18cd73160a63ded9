// The printed summary table of a study.
#include <fmt/format.h>

#include <cmath>

#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/sys/quote.hpp"

namespace accelbench::study {

std::string format_summary_table(const nlohmann::ordered_json& s) {
  // Names and reasons come from scenarios and external programs: printable() keeps their
  // escape sequences and control bytes off the terminal.
  std::string out;
  const auto num = [](const nlohmann::ordered_json& j, const char* k) {
    return j.contains(k) && j[k].is_number() ? j[k].get<double>() : std::nan("");
  };
  const auto g = [](double v) { return std::isfinite(v) ? fmt::format("{:.4g}", v) : std::string("-"); };
  const auto f3 = [](double v) { return std::isfinite(v) ? fmt::format("{:.3f}", v) : std::string("-"); };
  out += fmt::format("{} — seed {}, {} trials{}\n", printable(s.value("scenario_name", "")),
                     s.value("seed", 0ull), s.value("trials", 0ull),
                     s.value("complete", false) ? "" : " (INCOMPLETE)");
  // Per method where the summary has it (crlb.methods), else the study's verdict for all.
  const auto crlb = s.value("crlb", nlohmann::ordered_json::object());
  const auto by_method = crlb.value("methods", nlohmann::ordered_json::object());
  if (!crlb.contains("methods") && !crlb.value("is_bound", true))
    out += "note: coloured or non-Gaussian noise: the white-noise CRLB below is not a bound\n";
  for (const auto& [m, mj] : s.at("methods").items()) {
    const bool rounding = mj.value("se_at_rounding_level", false);
    out += fmt::format("\n{}: {} failures of {} trials, mean NEES {} (dof {})\n", printable(m),
                       mj.value("failures", 0ull), mj.value("trials", 0ull),
                       rounding ? "not meaningful" : g(num(mj, "nees_mean")), mj.value("nees_dof", 0ull));
    if (by_method.contains(m) && !by_method[m].value("is_bound", true)) {
      std::string why;
      for (const auto& c : by_method[m].value("caveats", nlohmann::ordered_json::array()))
        if (c.is_string()) why += (why.empty() ? "" : ", ") + printable(c.get<std::string>());
      out += "  note: crlb_sd is not a bound here: its model leaves out " + why + "\n";
    }
    if (rounding) out += "  note: " + printable(mj.value("note", std::string())) + "\n";
    const auto examples = mj.value("failure_examples", nlohmann::ordered_json::object());
    for (const auto& [reason, count] : mj.at("failure_reasons").items())
      out += fmt::format(
          "  failed {}×: {}{}\n", count.get<std::uint64_t>(), printable(reason),
          examples.contains(reason) ? " (e.g. " + printable(examples[reason].get<std::string>()) + ")" : "");
    out += fmt::format("  {:<10} {:>11} {:>11} {:>11} {:>11} {:>11} {:>7} {:>7}\n", "parameter", "truth",
                       "bias", "sd", "rmse", "crlb_sd", "eff", "cov95");
    for (const auto& [p, pj] : mj.at("parameters").items())
      out += fmt::format("  {:<10} {:>11} {:>11} {:>11} {:>11} {:>11} {:>7} {:>7}\n", printable(p),
                         g(num(pj, "truth_mean")), g(num(pj, "mean_error")), g(num(pj, "sd_error")),
                         g(num(pj, "rmse")), g(num(pj, "crlb_sd")), f3(num(pj, "efficiency")),
                         rounding ? std::string("n/m") : f3(num(pj, "coverage95")));
  }
  return out;
}

}  // namespace accelbench::study
