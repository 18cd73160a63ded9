// accelbench allan --data FILE [--format euroc|imutk] [--units mps2|g|counts] [--rate HZ] [--keep-stamps]
//                  [--longest-static] --out DIR
// Overlapping Allan deviation per axis (DIR/allan.csv), log-log plot with the fitted N, B, K
// lines (DIR/allan.png/svg), and the fitted values in DIR/allan.json (SI, or counts for readings
// in counts; null where the record does not show that term); the clock of the file's stamps.
#include <fmt/core.h>

#include <filesystem>
#include <memory>

#include "accelbench/study/io/allan_report.hpp"  // also model/allan.hpp's fitted lines
#include "accelbench/study/plot/plot.hpp"
#include "accelbench/study/sys/atomic_write.hpp"
#include "accelbench/study/sys/quote.hpp"
#include "commands.hpp"
#include "data_input.hpp"

namespace accelbench::app {
namespace fs = std::filesystem;
namespace {

struct AllanOptions {
  DataInput in;
  std::string out;
  int points_per_octave = 4;
  bool longest_static = false;
};

constexpr const char* kAxis[3] = {"x", "y", "z"};

// Per axis: the measured curve and the fitted terms' lines (model/allan.hpp) over its τ grid.
study::plot::Figure allan_figure(const study::AllanAnalysis& a, const std::string& file_name,
                                 const std::string& u) {
  study::plot::Figure fig;
  fig.title = study::gnuplot_enhanced_escape(file_name) + ": Allan deviation and fitted N, B, K";
  const char* color[3] = {"#c0392b", "#27ae60", "#2e86c1"};
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& c = a.curves[i];
    const auto& f = a.fits[i];
    auto& p = fig.panels.emplace_back();
    p.title = std::string("axis ") + kAxis[i];
    p.logx = p.logy = true;
    p.xlabel = i == 2 ? "tau [s]" : "";
    p.ylabel = "Allan deviation [" + u + "]";
    p.key = "top right";
    study::plot::Series s;
    s.title = "measured";
    s.x = c.tau_s;
    s.y = c.adev;
    s.style = "linespoints";
    s.color = color[i];
    p.series.push_back(s);
    const auto line = [&](const std::string& title, const char* col, auto adev_at) {
      study::plot::Series l;
      l.title = title;
      l.x = c.tau_s;
      for (double t : c.tau_s) l.y.push_back(adev_at(t));
      l.color = col;
      l.dash = "2";
      p.series.push_back(l);
    };
    if (const auto N = f.white_noise_density)
      line(fmt::format("N = {:.3g} {}/sqrt(Hz)", *N, u), "#555555",
           [&](double t) { return model::white_noise_adev(*N, t); });
    if (const auto B = f.bias_instability)
      line(fmt::format("B = {:.3g} {} (0.664 B)", *B, u), "#8e44ad",
           [&](double) { return model::flicker_floor_adev(*B); });
    if (const auto K = f.random_walk)
      line(fmt::format("K = {:.3g} {}/sqrt(Hz)", *K, u == "m/s^2" ? std::string("m/s^3") : u + "/s"),
           "#d35400", [&](double t) { return model::random_walk_adev(*K, t); });
  }
  fig.height_px = 1100;
  return fig;
}

int run_allan(const AllanOptions& o) {
  study::Recording rec = o.in.read_recording(true);
  print_read_notes("allan", o.in.data, rec);
  const study::ReadingsUnit unit = rec.unit;
  const std::string u = study::unit_label(unit);
  model::Readings r = std::move(rec.readings);
  if (o.longest_static) {
    study::StaticPart part = study::longest_static_part(r);
    const auto& iv = part.interval;
    fmt::print("using the longest static interval: {:.3f} s to {:.3f} s ({} samples)\n",
               units::ns_to_s(iv.start_ns), units::ns_to_s(iv.end_ns), iv.samples);
    r = std::move(part.readings);
  }
  if (!(r.sample_rate_hz > 0))
    throw Error(o.in.data + ": cannot tell the sample rate (fewer than 2 samples?)");
  const study::AllanAnalysis a = study::analyse_allan(r, o.points_per_octave);

  study::ensure_directory(o.out);
  study::write_file_atomic((fs::path(o.out) / "allan.csv").string(), study::allan_csv(a, unit));
  study::write_file_atomic((fs::path(o.out) / "allan.json").string(),
                           study::allan_json(a, r, o.in.data, unit, &rec.clock, rec.timing).dump(2) + "\n");

  const auto pr = study::plot::render(allan_figure(a, fs::path(o.in.data).filename().string(), u),
                                      (fs::path(o.out) / "allan").string());

  fmt::print("{}: {} samples at {:.6g} Hz ({:.1f} s)\n", o.in.data, r.size(), r.sample_rate_hz,
             study::record_duration_s(r));
  const bool counts = unit == study::ReadingsUnit::counts;
  fmt::print("  {:<4} {:>22} {:>18} {:>22}\n", "axis", "N [" + u + "/sqrt(Hz)]", "B [" + u + "]",
             counts ? "K [counts/s/sqrt(Hz)]" : "K [m/s^3/sqrt(Hz)]");
  const auto show = [](const std::optional<double>& v) {
    return v ? fmt::format("{:.4g}", *v) : std::string("not seen");
  };
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& f = a.fits[i];
    fmt::print("  {:<4} {:>22} {:>18} {:>22}\n", kAxis[i], show(f.white_noise_density),
               show(f.bias_instability), show(f.random_walk));
  }
  fmt::print("wrote {}/allan.csv allan.json{}\n", o.out, pr.rendered ? " allan.png allan.svg" : "");
  if (!pr.rendered) fmt::print(stderr, "accelbench allan: no plot: {}\n", pr.message);
  return kExitOk;
}

}  // namespace

void register_allan(CLI::App& app, Runner& run) {
  auto o = std::make_shared<AllanOptions>();
  auto* sub = app.add_subcommand(
      "allan", "Allan deviation per axis with fitted white noise, bias instability and random walk");
  sub->add_option("--data,-d", o->in.data, "readings (EuRoC or imu_tk), ideally one long static record")
      ->required();
  o->in.add_options(sub, true, true);
  sub->add_option("--out,-o", o->out, "output directory")->required();
  sub->add_option("--points-per-octave", o->points_per_octave, "tau grid density (default 4)")
      ->check(CLI::Range(1, 32));
  sub->add_flag("--longest-static", o->longest_static, "use only the longest static interval of the record");
  sub->callback([&run, o] { run = [o] { return run_allan(*o); }; });
}

}  // namespace accelbench::app
