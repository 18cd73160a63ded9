// gnuplot runner: one .dat with a block per data set (addressed by `index`), one .gp that
// renders to the png_out / svg_out variables (defaulting to the final names, so the script can
// be rerun by hand), and a run that writes to temporaries renamed into place.
#include "accelbench/study/plot/plot.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <sstream>

#include "accelbench/model/types.hpp"
#include "accelbench/study/sys/atomic_write.hpp"
#include "accelbench/study/sys/quote.hpp"
#include "accelbench/study/sys/subprocess.hpp"

namespace accelbench::study::plot {
namespace fs = std::filesystem;

namespace {

std::string quote(const std::string& s) { return gnuplot_quote(s); }

// Styles, dash types and key positions are gnuplot syntax written as they are: the bench's own
// words only (a title or name never goes here), checked so that no text can become a command.
void check_syntax(const char* what, const std::string& s, bool quotes_allowed) {
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == ' ' ||
                    c == '.' || c == '-' || c == '_' || (quotes_allowed && c == '\'');
    if (!ok) throw Error(std::string("plot: ") + what + " '" + printable(s) + "' is not a gnuplot " + what);
  }
}

// A title as plain text for the script's first comment: the markup escapes taken out again.
std::string plain_text(const std::string& markup) {
  std::string t;
  for (std::size_t i = 0; i < markup.size(); ++i) {
    if (markup[i] == '\\' && i + 1 < markup.size() &&
        std::string_view("^_@&~{}\\").find(markup[i + 1]) != std::string_view::npos)
      ++i;
    t += markup[i];
  }
  return t;
}

std::string num(double v) {
  if (std::isnan(v)) return "NaN";
  return fmt::format("{:.10g}", v);
}

bool find_on_path(const std::string& exe) {
  const char* path = std::getenv("PATH");
  if (!path) return false;
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) continue;
    const fs::path p = fs::path(dir) / exe;
    if (::access(p.c_str(), X_OK) == 0) return true;
  }
  return false;
}

/// A figure that takes gnuplot longer than this is not coming (a wedged display library, say).
const SubprocessOptions kGnuplotLimits{300.0, 0.0, "", ""};

const std::string& png_terminal() {
  static std::string term;
  static std::once_flag once;
  std::call_once(once, [] {
    const SubprocessResult r = run_subprocess({"gnuplot", "-e", "set terminal pngcairo"}, kGnuplotLimits);
    term = r.exit_code == 0 ? "pngcairo" : "png";
  });
  return term;
}

}  // namespace

bool gnuplot_available() {
  static const bool available = find_on_path("gnuplot");
  return available;
}

Bins bin(const Histogram& h) {
  Bins b;
  std::vector<double> v;
  for (double x : h.values)
    if (std::isfinite(x)) v.push_back(x);
  if (v.empty()) return b;
  std::sort(v.begin(), v.end());
  double lo = v.front(), hi = v.back();
  int n = h.bins;
  if (n <= 0) {
    // Freedman–Diaconis: width = 2 IQR / n^(1/3)
    const double q1 = v[v.size() / 4], q3 = v[(3 * v.size()) / 4];
    const double w = 2.0 * (q3 - q1) / std::cbrt(static_cast<double>(v.size()));
    n = w > 0 ? static_cast<int>(std::ceil((hi - lo) / w)) : 10;
    n = std::clamp(n, 5, 200);
  }
  if (!(hi > lo)) {
    const double pad = lo == 0 ? 0.5 : std::abs(lo) * 0.05;
    lo -= pad;
    hi += pad;
  }
  const double w = (hi - lo) / n;
  b.edges.resize(static_cast<std::size_t>(n) + 1);
  for (int i = 0; i <= n; ++i) b.edges[static_cast<std::size_t>(i)] = lo + w * i;
  b.heights.assign(static_cast<std::size_t>(n), 0.0);
  for (double x : v) {
    int k = static_cast<int>((x - lo) / w);
    k = std::clamp(k, 0, n - 1);
    b.heights[static_cast<std::size_t>(k)] += 1.0;
  }
  if (h.density)
    for (auto& c : b.heights) c /= (static_cast<double>(v.size()) * w);
  return b;
}

Script gnuplot_script(const Figure& figure, const std::string& stem) {
  const std::string dat_name = stem + ".dat";
  std::string dat;
  std::string body = "reset\n";
  int block = 0;
  const std::size_t n_panels = figure.panels.size();
  if (n_panels > 1)
    body += fmt::format("set multiplot layout {},1{}\n", n_panels,
                        figure.title.empty() ? "" : " title " + quote(figure.title));
  for (const Panel& p : figure.panels) {
    check_syntax("key position", p.key, false);
    body += "unset object\nunset logscale\nset grid\nset style fill solid 0.5 noborder\n";
    body += "set title " + quote(n_panels == 1 && p.title.empty() ? figure.title : p.title) + "\n";
    body += "set xlabel " + quote(p.xlabel) + "\nset ylabel " + quote(p.ylabel) + "\n";
    body += p.key == "off" ? std::string("set key off\n") : "set key " + p.key + "\n";
    if (p.logx) body += "set logscale x\n";
    if (p.logy) body += "set logscale y\n";
    body += p.xrange ? fmt::format("set xrange [{}:{}]\n", num(p.xrange->first), num(p.xrange->second))
                     : std::string("set xrange [*:*]\n");
    body += p.yrange ? fmt::format("set yrange [{}:{}]\n", num(p.yrange->first), num(p.yrange->second))
                     : std::string("set yrange [*:*]\n");
    int obj = 1;
    for (const Shade& s : p.shades)
      body += fmt::format(
          "set object {} rect from {}, graph 0 to {}, graph 1 behind fc rgb {} fs solid 0.6 noborder\n",
          obj++, num(s.x0), num(s.x1), quote(s.color));
    std::vector<std::string> items;
    for (const Histogram& h : p.histograms) {
      const Bins b = bin(h);
      for (std::size_t i = 0; i < b.heights.size(); ++i)
        dat += num(0.5 * (b.edges[i] + b.edges[i + 1])) + " " + num(b.heights[i]) + " " +
               num(b.edges[i + 1] - b.edges[i]) + "\n";
      if (b.heights.empty()) dat += "NaN NaN NaN\n";
      dat += "\n\n";
      items.push_back(fmt::format("{} index {} using 1:2:3 with boxes lc rgb {} title {}", quote(dat_name),
                                  block++, quote(h.color), quote(h.title)));
    }
    for (const Series& s : p.series) {
      check_syntax("plot style", s.style, false);
      check_syntax("dash type", s.dash, true);
      const std::size_t n = std::min(s.x.size(), s.y.size());
      for (std::size_t i = 0; i < n; ++i) dat += num(s.x[i]) + " " + num(s.y[i]) + "\n";
      if (n == 0) dat += "NaN NaN\n";
      dat += "\n\n";
      std::string item = fmt::format("{} index {} using 1:2 with {}", quote(dat_name), block++, s.style);
      if (!s.color.empty()) item += " lc rgb " + quote(s.color);
      if (s.style.find("line") != std::string::npos || s.style == "steps") item += " lw " + num(s.width);
      if (!s.dash.empty()) item += " dt " + s.dash;
      item += " title " + quote(s.title);
      items.push_back(item);
    }
    if (items.empty()) {
      body += "set key off\nplot NaN notitle\n";
    } else {
      body += "plot ";
      for (std::size_t i = 0; i < items.size(); ++i) body += (i ? ", \\\n     " : "") + items[i];
      body += "\n";
    }
  }
  if (n_panels > 1) body += "unset multiplot\n";

  const int height =
      figure.height_px > 0 ? figure.height_px : 420 * static_cast<int>(std::max<std::size_t>(1, n_panels));
  std::string script = "# " + comment_text(figure.title.empty() ? stem : plain_text(figure.title)) + "\n";
  script += "# data: " + comment_text(dat_name) + " (one block per data set, addressed by index)\n";
  script += fmt::format("if (!exists('png_out')) png_out = {}\n", quote(stem + ".png"));
  script += fmt::format("if (!exists('svg_out')) svg_out = {}\n", quote(stem + ".svg"));
  script += fmt::format("if (!exists('png_term')) png_term = '{}'\n", "pngcairo");
  script += fmt::format("set terminal @png_term size {},{}\nset output png_out\n", figure.width_px, height);
  script += body;
  script += fmt::format("set terminal svg size {},{} dynamic\nset output svg_out\n", figure.width_px, height);
  script += body;
  script += "unset output\n";
  return {dat, script};
}

Result render(const Figure& figure, const std::string& base) {
  Result res;
  const fs::path base_path(base);
  const fs::path dir = base_path.parent_path().empty() ? fs::path(".") : base_path.parent_path();
  const std::string stem = base_path.filename().string();
  const std::string dat_name = stem + ".dat", gp_name = stem + ".gp";
  const auto [dat, script] = gnuplot_script(figure, stem);

  const std::string dat_path = (dir / dat_name).string(), gp_path = (dir / gp_name).string();
  write_file_atomic(dat_path, dat);
  write_file_atomic(gp_path, script);
  res.files = {dat_path, gp_path};

  if (!gnuplot_available()) {
    res.message = "gnuplot not found on PATH: wrote " + gp_path + " and " + dat_path +
                  " but no PNG/SVG (install gnuplot and run `gnuplot " + gp_name + "` in " + dir.string() +
                  ")";
    return res;
  }
  const std::string png_final = (dir / (stem + ".png")).string(),
                    svg_final = (dir / (stem + ".svg")).string();
  const std::string png_tmp = temp_path_for(png_final), svg_tmp = temp_path_for(svg_final);
  // gnuplot runs in dir (the script names its files relative to it), by argv: no shell sees
  // the file names.
  SubprocessOptions run_in_dir = kGnuplotLimits;
  run_in_dir.working_dir = dir.string();
  const SubprocessResult run = run_subprocess(
      {"gnuplot", "-e",
       "png_out=" + quote(fs::path(png_tmp).filename().string()) + "; svg_out=" +
           quote(fs::path(svg_tmp).filename().string()) + "; png_term='" + png_terminal() + "'",
       "./" + gp_name},  // never taken for an option
      run_in_dir);
  const bool ok = run.started() && run.exit_code == 0;
  const std::string log = run.started() ? run.err : run.start_error;
  std::error_code ec;
  if (!ok || !fs::exists(png_tmp, ec) || !fs::exists(svg_tmp, ec)) {
    std::remove(png_tmp.c_str());
    std::remove(svg_tmp.c_str());
    res.message = "gnuplot failed on " + gp_path + (log.empty() ? std::string() : ": " + log);
    return res;
  }
  commit_temp_file(png_tmp, png_final);
  commit_temp_file(svg_tmp, svg_final);
  res.files.push_back(png_final);
  res.files.push_back(svg_final);
  res.rendered = true;
  res.message = log;  // warnings, if any
  return res;
}

Figure readings_figure(const model::Readings& readings, const std::string& title,
                       const std::vector<std::pair<std::int64_t, std::int64_t>>& windows_ns,
                       const std::string& shade_color) {
  Figure fig;
  fig.title = title;
  fig.height_px = 900;
  const std::int64_t t0 = readings.size() ? readings.t_ns.front() : 0;
  // Samples shown per axis: every one up to kMaxPlottedSamples; beyond, per bucket of samples its
  // lowest and highest (in time order), so a figure of hours at 1 kHz stays a few MB and still
  // shows every spike and every step.
  const std::size_t n = readings.size();
  const std::size_t buckets = n > kMaxPlottedSamples ? kMaxPlottedSamples / 2 : 0;
  const char* axis[3] = {"x", "y", "z"};
  const char* color[3] = {"#c0392b", "#27ae60", "#2e86c1"};
  for (int i = 0; i < 3; ++i) {
    auto& p = fig.panels.emplace_back();
    p.ylabel = std::string("a\\_") + axis[i] + " [m/s^2]";
    p.xlabel = i == 2 ? "t [s]" : "";
    p.key = "off";
    for (const auto& [start_ns, end_ns] : windows_ns)
      p.shades.push_back({units::ns_to_s(start_ns - t0), units::ns_to_s(end_ns - t0), shade_color});
    Series s;
    s.title = axis[i];
    const auto add = [&](std::size_t k) {
      s.x.push_back(units::ns_to_s(readings.t_ns[k] - t0));
      s.y.push_back(readings.y_mps2[k](i));
    };
    if (buckets == 0) {
      s.x.reserve(n);
      s.y.reserve(n);
      for (std::size_t k = 0; k < n; ++k) add(k);
    } else {
      s.x.reserve(2 * buckets);
      s.y.reserve(2 * buckets);
      for (std::size_t b = 0; b < buckets; ++b) {
        const std::size_t begin = b * n / buckets, end = (b + 1) * n / buckets;
        std::size_t lo = begin, hi = begin;
        for (std::size_t k = begin; k < end; ++k) {
          if (readings.y_mps2[k](i) < readings.y_mps2[lo](i)) lo = k;
          if (readings.y_mps2[k](i) > readings.y_mps2[hi](i)) hi = k;
        }
        add(std::min(lo, hi));
        if (hi != lo) add(std::max(lo, hi));
      }
    }
    s.color = color[i];
    p.series.push_back(std::move(s));
  }
  return fig;
}

}  // namespace accelbench::study::plot
