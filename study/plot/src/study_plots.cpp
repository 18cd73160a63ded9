#include "accelbench/study/plot/study_plots.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "accelbench/calib/parameters.hpp"
#include "accelbench/model/types.hpp"
#include "accelbench/study/io/trials_csv.hpp"
#include "accelbench/study/plot/plot.hpp"
#include "accelbench/study/sys/quote.hpp"

namespace accelbench::study {

namespace fs = std::filesystem;

std::vector<std::string> write_study_plots(const std::string& dir, const nlohmann::ordered_json& summary,
                                           const std::string& trials_csv, const TiltTable& tilt) {
  std::vector<std::string> figures;
  const int kBins = 40;
  struct Hist {
    double half = 0.0, crlb = kNaN;
    std::vector<std::uint64_t> counts;
    std::uint64_t n = 0, outside = 0;
  };
  std::map<std::string, std::map<std::string, Hist>> hists;
  std::vector<std::pair<std::string, std::vector<std::string>>> order;
  for (const auto& [m, mj] : summary.at("methods").items()) {
    std::vector<std::string> ps;
    for (const auto& item : mj.at("parameters").items()) {
      const std::string p = item.key();
      const auto& pj = item.value();
      const auto num = [&](const char* k) { return pj.at(k).is_number() ? pj.at(k).get<double>() : kNaN; };
      const double rmse = num("rmse"), crlb = num("crlb_sd");
      double scale = std::isfinite(crlb) ? std::max(rmse, crlb) : rmse;
      if (!(scale > 0) || !std::isfinite(scale)) continue;
      Hist h;
      h.half = 4.0 * scale;
      h.crlb = crlb;
      h.counts.assign(kBins, 0);
      hists[m][p] = h;
      ps.push_back(p);
    }
    if (!ps.empty()) order.emplace_back(m, ps);
  }
  if (!order.empty()) {
    read_trials_csv(trials_csv, [&](const TrialResult& t) {
      for (const auto& mr : t.methods) {
        auto mit = hists.find(mr.method);
        if (!mr.ok || mit == hists.end()) continue;
        for (const auto& p : mr.params) {
          auto pit = mit->second.find(p.name);
          if (pit == mit->second.end() || !std::isfinite(p.error)) continue;
          Hist& h = pit->second;
          ++h.n;
          const double u = (p.error + h.half) / (2 * h.half) * kBins;
          if (u < 0 || u >= kBins)
            ++h.outside;
          else
            ++h.counts[static_cast<std::size_t>(u)];
        }
      }
    });
  }
  // One figure per method and parameter group, a panel per parameter: the error counts per
  // bin (boxes) and the count the CRLB normal N(0, crlb_sd²) predicts (line).
  for (const auto& [m, ps] : order) {
    std::map<std::string, plot::Figure> figs;
    std::vector<std::string> group_order;
    for (const auto& p : ps) {
      const std::string g = calib::parameter_group(p);
      if (!figs.count(g)) {
        group_order.push_back(g);
        figs[g].title = gnuplot_enhanced_escape(m) + ": " + gnuplot_enhanced_escape(g) +
                        " errors (estimate - truth; bars) and N(0, CRLB^2) (line)";
      }
      const Hist& h = hists[m][p];
      const double w = 2 * h.half / kBins;
      plot::Panel panel;
      panel.title = gnuplot_enhanced_escape(p);
      panel.xlabel = "error";
      panel.ylabel = "trials per bin";
      plot::Series bars{"errors", {}, {}, "boxes", "#4477aa", 1.0, ""};
      plot::Series pdf{"CRLB normal", {}, {}, "lines", "#cc3311", 2.0, ""};
      for (int b = 0; b < kBins; ++b) {
        const double c = -h.half + (b + 0.5) * w;
        bars.x.push_back(c);
        bars.y.push_back(static_cast<double>(h.counts[static_cast<std::size_t>(b)]));
      }
      if (std::isfinite(h.crlb) && h.crlb > 0)
        for (int k = 0; k <= 200; ++k) {
          const double x = -h.half + 2 * h.half * k / 200.0;
          pdf.x.push_back(x);
          pdf.y.push_back(static_cast<double>(h.n) * w * std::exp(-0.5 * x * x / (h.crlb * h.crlb)) /
                          (h.crlb * std::sqrt(2 * units::kPi)));
        }
      panel.series.push_back(std::move(bars));
      if (!pdf.x.empty()) panel.series.push_back(std::move(pdf));
      figs[g].panels.push_back(std::move(panel));
    }
    for (const auto& g : group_order) {
      plot::Figure& f = figs[g];
      f.width_px = 900;
      f.height_px = 260 * static_cast<int>(f.panels.size()) + 40;
      // Method names come from the scenario (external:NAME): one safe file-name component.
      const std::string base = (fs::path(dir) / file_name_component("hist_" + m + "_" + g)).string();
      const plot::Result r = plot::render(f, base);
      if (r.rendered) {
        figures.push_back(base + ".png");
        figures.push_back(base + ".svg");
      }
    }
  }
  if (!tilt.rows.empty()) {
    plot::Figure f;
    f.width_px = 900;
    plot::Panel panel;
    panel.title =
        fmt::format("tilt error per pose, trial {}: raw readings and after calibration", tilt.trial);
    panel.xlabel = "pose";
    panel.ylabel = "tilt error (deg)";
    panel.logy = true;
    panel.key = "outside right";
    plot::Series raw{"raw readings", {}, {}, "linespoints", "#777777", 1.0, ""};
    for (const auto& r : tilt.rows) {
      raw.x.push_back(r.pose + 1);
      raw.y.push_back(r.before_deg);
    }
    panel.series.push_back(std::move(raw));
    for (std::size_t i = 0; i < tilt.methods.size(); ++i) {
      plot::Series after{
          "after " + gnuplot_enhanced_escape(tilt.methods[i]), {}, {}, "linespoints", "", 1.0, ""};
      for (const auto& r : tilt.rows)
        if (std::isfinite(r.after_deg[i])) {
          after.x.push_back(r.pose + 1);
          after.y.push_back(r.after_deg[i]);
        }
      if (!after.x.empty()) panel.series.push_back(std::move(after));
    }
    f.panels.push_back(std::move(panel));
    const std::string base = (fs::path(dir) / "tilt").string();
    if (plot::render(f, base).rendered) {
      figures.push_back(base + ".png");
      figures.push_back(base + ".svg");
    }
  }
  return figures;
}

}  // namespace accelbench::study
