// accelbench allan --data FILE [--format euroc|imutk] [--units g|mps2] [--longest-static] --out DIR
// Overlapping Allan deviation per axis (DIR/allan.csv), log-log plot with the fitted N, B, K
// lines (DIR/allan.png/svg), and the fitted values in DIR/allan.json (SI, null where the record
// does not show that term).
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include <nlohmann/json.hpp>

#include "accelbench/calib/intervals.hpp"
#include "accelbench/model/allan.hpp"
#include "accelbench/study/sys/atomic_write.hpp"
#include "accelbench/study/io/readings.hpp"
#include "accelbench/study/plot/plot.hpp"
#include "accelbench/study/sys/version.hpp"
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

nlohmann::json opt_json(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

int run_allan(const AllanOptions& o) {
  model::Readings r = o.in.read_readings();
  if (o.longest_static) {
    const auto iv = calib::detect_static(r, calib::DetectorConfig{});
    const auto it = std::max_element(iv.begin(), iv.end(), [](const auto& a, const auto& b) { return a.samples < b.samples; });
    model::Readings s;
    s.sample_rate_hz = r.sample_rate_hz;
    s.t_ns.assign(r.t_ns.begin() + static_cast<std::ptrdiff_t>(it->begin), r.t_ns.begin() + static_cast<std::ptrdiff_t>(it->end));
    s.y_mps2.assign(r.y_mps2.begin() + static_cast<std::ptrdiff_t>(it->begin), r.y_mps2.begin() + static_cast<std::ptrdiff_t>(it->end));
    fmt::print("using the longest static interval: {:.3f} s to {:.3f} s ({} samples)\n", units::ns_to_s(it->start_ns),
               units::ns_to_s(it->end_ns), it->samples);
    r = std::move(s);
  }
  if (!(r.sample_rate_hz > 0)) throw Error(o.in.data + ": cannot tell the sample rate (fewer than 2 samples?)");
  const auto curves = model::allan_deviation(r, o.points_per_octave);
  std::array<model::NoiseFit, 3> fits;
  for (int i = 0; i < 3; ++i) fits[static_cast<std::size_t>(i)] = model::fit_noise(curves[static_cast<std::size_t>(i)]);

  study::ensure_directory(o.out);
  std::string csv = "tau_s,adev_x_mps2,adev_y_mps2,adev_z_mps2,rel_error\n";
  for (std::size_t k = 0; k < curves[0].tau_s.size(); ++k)
    csv += fmt::format("{},{},{},{},{}\n", curves[0].tau_s[k], curves[0].adev[k], curves[1].adev[k], curves[2].adev[k], curves[0].rel_error[k]);
  study::write_file_atomic((fs::path(o.out) / "allan.csv").string(), csv);

  nlohmann::json j;
  j["noise_density"] = nlohmann::json::array();
  j["bias_instability"] = nlohmann::json::array();
  j["random_walk"] = nlohmann::json::array();
  j["bias_floor_tau_s"] = nlohmann::json::array();
  j["gauss_markov_sd"] = nlohmann::json::array();
  j["gauss_markov_tau_s"] = nlohmann::json::array();
  for (const auto& f : fits) {
    j["noise_density"].push_back(opt_json(f.white_noise_density));
    j["bias_instability"].push_back(opt_json(f.bias_instability));
    j["random_walk"].push_back(opt_json(f.random_walk));
    j["bias_floor_tau_s"].push_back(opt_json(f.floor_tau_s));
    j["gauss_markov_sd"].push_back(opt_json(f.gauss_markov_sd));
    j["gauss_markov_tau_s"].push_back(opt_json(f.gauss_markov_tau_s));
  }
  j["units"] = {{"noise_density", "m/s^2/sqrt(Hz)"}, {"bias_instability", "m/s^2"}, {"random_walk", "m/s^3/sqrt(Hz)"},
                {"bias_floor_tau_s", "s"}, {"gauss_markov_sd", "m/s^2"}, {"gauss_markov_tau_s", "s"}};
  j["convention"] = "N = sigma(tau) sqrt(tau) on the -1/2 slope; B = floor / 0.664; K = sigma(tau) sqrt(3/tau) on the +1/2 slope; null: not seen";
  j["samples"] = r.size();
  j["sample_rate_hz"] = r.sample_rate_hz;
  j["duration_s"] = r.size() > 1 ? units::ns_to_s(r.t_ns.back() - r.t_ns.front()) : 0.0;
  j["data"] = o.in.data;
  j["accelbench_version"] = study::version();
  study::write_file_atomic((fs::path(o.out) / "allan.json").string(), j.dump(2) + "\n");

  study::plot::Figure fig;
  fig.title = fs::path(o.in.data).filename().string() + ": Allan deviation and fitted N, B, K";
  const char* axis[3] = {"x", "y", "z"};
  const char* color[3] = {"#c0392b", "#27ae60", "#2e86c1"};
  for (int i = 0; i < 3; ++i) {
    const auto& c = curves[static_cast<std::size_t>(i)];
    const auto& f = fits[static_cast<std::size_t>(i)];
    auto& p = fig.panels.emplace_back();
    p.title = std::string("axis ") + axis[i];
    p.logx = p.logy = true;
    p.xlabel = i == 2 ? "tau [s]" : "";
    p.ylabel = "Allan deviation [m/s^2]";
    p.key = "top right";
    study::plot::Series s;
    s.title = "measured";
    s.x = c.tau_s;
    s.y = c.adev;
    s.style = "linespoints";
    s.color = color[i];
    p.series.push_back(s);
    const auto line = [&](const std::string& title, auto fn, const char* col) {
      study::plot::Series l;
      l.title = title;
      l.x = c.tau_s;
      for (double t : c.tau_s) l.y.push_back(fn(t));
      l.color = col;
      l.dash = "2";
      p.series.push_back(l);
    };
    if (f.white_noise_density)
      line(fmt::format("N = {:.3g} m/s^2/sqrt(Hz)", *f.white_noise_density), [&](double t) { return *f.white_noise_density / std::sqrt(t); },
           "#555555");
    if (f.bias_instability)
      line(fmt::format("B = {:.3g} m/s^2 (0.664 B)", *f.bias_instability), [&](double) { return 0.664 * *f.bias_instability; }, "#8e44ad");
    if (f.random_walk)
      line(fmt::format("K = {:.3g} m/s^3/sqrt(Hz)", *f.random_walk), [&](double t) { return *f.random_walk * std::sqrt(t / 3.0); }, "#d35400");
  }
  fig.height_px = 1100;
  const auto pr = study::plot::render(fig, (fs::path(o.out) / "allan").string());

  fmt::print("{}: {} samples at {:.6g} Hz ({:.1f} s)\n", o.in.data, r.size(), r.sample_rate_hz, j["duration_s"].get<double>());
  fmt::print("  {:<4} {:>22} {:>18} {:>22}\n", "axis", "N [m/s^2/sqrt(Hz)]", "B [m/s^2]", "K [m/s^3/sqrt(Hz)]");
  const auto show = [](const std::optional<double>& v) { return v ? fmt::format("{:.4g}", *v) : std::string("not seen"); };
  for (int i = 0; i < 3; ++i) {
    const auto& f = fits[static_cast<std::size_t>(i)];
    fmt::print("  {:<4} {:>22} {:>18} {:>22}\n", axis[i], show(f.white_noise_density), show(f.bias_instability), show(f.random_walk));
  }
  fmt::print("wrote {}/allan.csv allan.json{}\n", o.out, pr.rendered ? " allan.png allan.svg" : "");
  if (!pr.rendered) fmt::print(stderr, "accelbench allan: no plot: {}\n", pr.message);
  return kExitOk;
}

}  // namespace

void register_allan(CLI::App& app, Runner& run) {
  auto o = std::make_shared<AllanOptions>();
  auto* sub = app.add_subcommand("allan", "Allan deviation per axis with fitted white noise, bias instability and random walk");
  sub->add_option("--data,-d", o->in.data, "readings (EuRoC or imu_tk), ideally one long static record")->required();
  sub->add_option("--format,-f", o->in.format, "euroc | imutk (default: detected)");
  sub->add_option("--units", o->in.units, "unit of the readings in the file: g | mps2 (default mps2)");
  sub->add_option("--out,-o", o->out, "output directory")->required();
  sub->add_option("--points-per-octave", o->points_per_octave, "tau grid density (default 4)")->check(CLI::Range(1, 32));
  sub->add_flag("--longest-static", o->longest_static, "use only the longest static interval of the record");
  sub->add_flag("--skip-bad-lines", o->in.skip_bad_lines, "skip malformed data lines instead of failing");
  sub->callback([&run, o] { run = [o] { return run_allan(*o); }; });
}

}  // namespace accelbench::app
