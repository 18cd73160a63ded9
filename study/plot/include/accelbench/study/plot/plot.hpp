#pragma once
// A small gnuplot runner: figures are data files plus a script, rendered to PNG and SVG.
//
//   plot::Figure fig;                       // one or more panels stacked vertically
//   auto& p = fig.panels.emplace_back();
//   p.title = "readings"; p.xlabel = "t [s]"; p.ylabel = "a [m/s^2]";
//   p.series.push_back({"x", t, ax});       // lines by default
//   p.shades.push_back({5.0, 10.0});        // shaded x-range (e.g. a dwell window)
//   plot::Result r = plot::render(fig, "out/readings");   // out/readings.{png,svg,gp,dat}
//   if (!r.rendered) std::cerr << r.message;              // gnuplot missing: data + script kept
//
// Rendering never throws for a missing or failing gnuplot: the computation that wanted the
// figure goes on, and Result says what happened. Files are written atomically.
//
// Text: every title, label and key entry is gnuplot enhanced-text markup (m/s^2 is a
// superscript), written into the script through gnuplot_quote (sys/quote.hpp), so whatever it
// holds it is only ever a string, never a command. Text from outside the bench (a scenario, a
// method or parameter name, a file name, a command-line key) goes into it through
// gnuplot_enhanced_escape, so it is shown as it is:
//   p.title = gnuplot_enhanced_escape(method) + ": errors, N(0, CRLB^2)";
// Styles, dash types, key positions and colours are the bench's own words (style and key are
// checked to be plain words: a name never goes there).
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "accelbench/model/readings.hpp"

namespace accelbench::study::plot {

struct Series {
  std::string title;  ///< markup (see above)
  std::vector<double> x;
  std::vector<double> y;
  std::string style = "lines";  ///< gnuplot style: lines, points, linespoints, steps, impulses
  std::string color;            ///< e.g. "#1f77b4"; empty = gnuplot's cycle
  double width = 1.0;           ///< line width
  std::string dash;             ///< gnuplot dashtype, e.g. "2" or "'-'"; empty = solid
};

/// A shaded x-range drawn behind the data (dwell windows, detected intervals).
struct Shade {
  double x0 = 0.0;
  double x1 = 0.0;
  std::string color = "#dde6ff";
};

/// A histogram of values, drawn as boxes; density = true scales it to a probability density so
/// a pdf can be overlaid (as a Series in the same panel).
struct Histogram {
  std::string title;
  std::vector<double> values;
  int bins = 0;  ///< 0: Freedman–Diaconis rule (at least 5, at most 200)
  bool density = true;
  std::string color = "#7f9fcf";
};

struct Panel {
  std::string title;
  std::string xlabel;
  std::string ylabel;
  bool logx = false;
  bool logy = false;
  std::optional<std::pair<double, double>> xrange;
  std::optional<std::pair<double, double>> yrange;
  std::vector<Shade> shades;
  std::vector<Histogram> histograms;  ///< drawn first
  std::vector<Series> series;
  std::string key = "top right";  ///< gnuplot key position, "off" to hide
};

struct Figure {
  std::string title;  ///< overall title (multi-panel)
  std::vector<Panel> panels;
  int width_px = 1200;
  int height_px = 0;  ///< 0: 420 per panel
};

struct Result {
  bool rendered = false;           ///< PNG and SVG were produced
  std::vector<std::string> files;  ///< every file written (data, script, images)
  std::string message;             ///< why not rendered, or gnuplot's complaint
};

/// Writes base.dat and base.gp, then runs gnuplot to base.png (pngcairo, else png) and base.svg.
Result render(const Figure& figure, const std::string& base);

/// The data and the script render() writes for a figure whose files are stem.dat, stem.png and
/// stem.svg (pure: nothing written, nothing run). Throws Error for a style, dash type or key
/// position that is not a plain word.
struct Script {
  std::string dat, gp;
};
Script gnuplot_script(const Figure& figure, const std::string& stem);

/// Readings figures show every sample up to this many; a longer record is shown by the lowest and
/// highest sample of each of kMaxPlottedSamples / 2 equal buckets.
inline constexpr std::size_t kMaxPlottedSamples = 200'000;

/// The readings over time, one panel per axis (m/s² against seconds from the first sample),
/// titled with title (markup: escape the names in it),
/// with the given time windows (ns, the readings' clock) shaded: the picture `simulate` draws
/// with the nominal dwells and `calibrate` with the detected intervals.
Figure readings_figure(const model::Readings& readings, const std::string& title,
                       const std::vector<std::pair<std::int64_t, std::int64_t>>& windows_ns,
                       const std::string& shade_color = Shade{}.color);

/// Whether a gnuplot executable is on PATH (checked once).
bool gnuplot_available();

/// Bin edges and counts as render() would draw them (exposed for tests and summaries).
struct Bins {
  std::vector<double> edges;    ///< bins + 1 edges
  std::vector<double> heights;  ///< counts, or densities when density
};
Bins bin(const Histogram& h);

}  // namespace accelbench::study::plot
