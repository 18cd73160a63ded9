#include <algorithm>
#include <cmath>
#include <utility>

#include "accelbench/study/plot/study_plots.hpp"
#include "accelbench/study/sys/quote.hpp"

namespace accelbench::study {

namespace {

// Aggregate initialisation: GCC 12's -Wrestrict misfires on assigning literals member by member.
plot::Series band(double x0, double x1, double y, std::string title) {
  return plot::Series{std::move(title),       {x0, x1}, {y, y},          std::string("lines"),
                      std::string("#7f8c8d"), 1.0,      std::string("2")};
}

plot::Series points(std::string title, std::string color) {
  return plot::Series{std::move(title), {}, {}, std::string("points"), std::move(color), 1.0, std::string()};
}

}  // namespace

plot::Figure residuals_figure(const CheckReport& r, const std::string& title) {
  plot::Figure fig;
  fig.title = title;
  // Calibrated and raw errors in panels of their own: the raw ones are often thousands of σ and
  // would flatten the calibrated ones on a shared axis.
  plot::Panel after_panel, before_panel;
  // built by appends (GCC 12's -Wrestrict misfires on "..." + std::string); the method's name
  // shown literally (an '_' would be a subscript in enhanced text; external names are any text)
  after_panel.title = std::string("after calibration (");
  after_panel.title.append(gnuplot_enhanced_escape(r.method)).append(")");
  before_panel.title = "before calibration (raw readings)";
  for (plot::Panel* p : {&after_panel, &before_panel}) {
    p->xlabel = "pose";
    p->ylabel = "norm error [noise sd]";
  }
  plot::Series after = points("calibrated", "#2e86c1"), flagged = points("flagged or excluded", "#c0392b"),
               before = points("raw", "#c0392b");
  flagged.width = 2.0;
  for (const ResidualRow& x : r.rows) {
    const auto k = static_cast<double>(x.pose);
    if (x.before_sigma && std::isfinite(*x.before_sigma)) {
      before.x.push_back(k);
      before.y.push_back(*x.before_sigma);
    }
    if (!std::isfinite(x.after_sigma)) continue;
    plot::Series& s = x.flagged || x.excluded ? flagged : after;
    s.x.push_back(k);
    s.y.push_back(x.after_sigma);
  }
  // Half a pose of margin, so the first and last points and the ±3 sd lines are not on the frame.
  double x_hi = 0.0, y_lo = -4.0, y_hi = 4.0;
  for (const plot::Series* s : {&after, &flagged}) {
    for (double x : s->x) x_hi = std::max(x_hi, x);
    for (double y : s->y) y_lo = std::min(y_lo, y - 0.5), y_hi = std::max(y_hi, y + 0.5);
  }
  const std::pair<double, double> xr{-0.5, x_hi + 0.5};
  after_panel.xrange = before_panel.xrange = xr;
  after_panel.yrange = std::pair<double, double>{y_lo, y_hi};
  after_panel.series.push_back(std::move(after));
  if (!flagged.x.empty()) after_panel.series.push_back(std::move(flagged));
  after_panel.series.push_back(band(xr.first, xr.second, 3.0, "+3 sd"));
  after_panel.series.push_back(band(xr.first, xr.second, -3.0, "-3 sd"));
  fig.panels.push_back(std::move(after_panel));
  if (!before.x.empty()) {
    before_panel.series.push_back(std::move(before));
    before_panel.key = "off";
    fig.panels.push_back(std::move(before_panel));
  }
  return fig;
}

}  // namespace accelbench::study
