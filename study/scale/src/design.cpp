// accelbench design: the model of the scenario's schedule bound, the search over pose counts,
// the presets at the same budget, the target search, the sample-level predictions and the
// outputs (design.hpp; the arithmetic is design_search.cpp, the outputs design_output.cpp).
#include "accelbench/study/scale/design.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/calib/intervals.hpp"
#include "accelbench/calib/parameters.hpp"
#include "accelbench/model/linear.hpp"
#include "accelbench/study/engine/crlb.hpp"
#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/engine/reduced_truth.hpp"
#include "accelbench/study/engine/trial.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "accelbench/study/sys/quote.hpp"
#include "accelbench/study/sys/text.hpp"
#include "design_internal.hpp"

namespace accelbench::study {

using namespace design_detail;

namespace {

bool known_method(const std::string& m) {
  return m == "known_pose" || m == "orientation_free" || m == "known_pose_gls" ||
         m == "orientation_free_gls" || tumble_method(m);
}
bool known_pose_family(const std::string& m) { return m.rfind("known_pose", 0) == 0; }

/// The reading error a parameter's error makes at 1 g, per unit of the parameter: a bias as it
/// is, a scale factor or angle times g, a second-order term times g², a third-order one times g³.
double reading_weight(const std::string& name, double g) {
  const std::string unit = calib::parameter_unit(name);
  if (unit == "m/s^2") return 1.0;
  if (unit == "1" || unit == "rad") return g;
  if (unit == "1/(m/s^2)") return g * g;
  if (unit == "1/(m/s^2)^2") return g * g * g;
  throw Error("design: parameter '" + name + "' has no reading scale (unit " + unit + ")");
}

/// The tumble's bound of an interval set: its own (reduced_truth.hpp) for the parameters named,
/// the poses' directions those of the intervals' specific force.
std::optional<Eigen::MatrixXd> tumble_bound(const model::Deterministic& det,
                                            const std::vector<std::string>& names, double g,
                                            double temperature_c, const std::vector<CrlbInterval>& ivs) {
  std::vector<ReducedPose> poses;
  for (const auto& iv : ivs) {
    ReducedPose p;
    p.up_B = iv.f_B_mps2.normalized();
    p.weight = iv.samples * iv.sigma_mps2.cwiseProduct(iv.sigma_mps2).cwiseInverse();
    p.temperature_c = temperature_c;
    poses.push_back(p);
  }
  try {
    return tumble_truth_bound(det, Vec3::Zero(), poses, names, g).bound;
  } catch (const Error&) {
    return std::nullopt;
  }
}

Model make_model(const Scenario& sc, const std::string& method, const std::vector<std::string>& names) {
  Model m;
  m.method = method;
  m.sensor = sc.sensor;
  m.truth = model::linear_part(sc.sensor.det);
  m.gravity_mps2 = sc.rig.gravity_mps2;
  m.sample_rate_hz = sc.sensor.acq.sample_rate_hz;
  m.rest_s = sc.schedule.initial_rest_s;
  m.move_s = sc.schedule.transition_s;
  m.temperature_c = sc.sensor.temperature.start_c;
  // The whole noise model where the sensor has more than white noise: the interval means are
  // then correlated, and the bound depends on when each interval is (drift makes order and
  // revisits count).
  m.coloured = noise_is_coloured(sc.sensor);
  const double physics_hz = sc.rig.physics_rate_hz;
  const model::SensorParams sensor = sc.sensor;
  const model::LinearCalibration truth = m.truth;
  const bool coloured = m.coloured;
  if (tumble_method(method)) {
    // The tumble's bound is the white-noise one (its caveats in crlb.methods say what it leaves out).
    m.coloured = false;
    m.min_poses = 3;
    const double g = m.gravity_mps2, temperature_c = m.temperature_c;
    m.bound = [det = sc.sensor.det, names, g, temperature_c](const std::vector<CrlbInterval>& ivs) {
      return tumble_bound(det, names, g, temperature_c, ivs);
    };
    return m;
  }
  const bool known = known_pose_family(method);
  m.min_poses = known ? 4 : 9;
  m.bound = [=](const std::vector<CrlbInterval>& ivs) -> std::optional<Eigen::MatrixXd> {
    try {
      if (known) return coloured ? crlb_known_pose_noise(sensor, ivs, physics_hz) : crlb_known_pose(ivs);
      return coloured ? crlb_orientation_free_noise(truth, sensor, ivs, physics_hz)
                      : crlb_orientation_free(truth, ivs);
    } catch (const Error&) {
      return std::nullopt;  // intervals that do not determine the parameters
    }
  };
  return m;
}

/// The tumble's parameters: those its estimator reports on a 12-position tumble about the
/// scenario's axis (its options, the asymmetry column among them, decide which), from one
/// sample-level trial.
std::vector<std::string> tumble_names(const std::string& text, const DesignRequest& rq, const Scenario& sc) {
  std::vector<sim::PoseSpec> poses;
  for (const auto& u : tumble_dirs(sc, 12)) {
    sim::PoseSpec p = sim::pose_from_up(u);
    p.dwell_s = 10.0;
    poses.push_back(p);
  }
  const Scenario ref = load_scenario_text(
      scenario_text_with_poses(text, rq.scenario_path, rq.sets, poses, ""), rq.scenario_path);
  const auto methods = predict_study(ref, {rq.method}, 1, 1);
  std::vector<std::string> names;
  if (methods.contains(rq.method))
    for (const auto& [name, v] : methods[rq.method]["parameters"].items())
      if (v["crlb_sd"].is_number()) names.push_back(name);
  if (names.empty())
    throw Error(
        "design: ieee1293_tumble estimated nothing with a bound on a 12-position tumble of this scenario");
  return names;
}

std::vector<std::string> method_names(const std::string& method) {
  const auto& n =
      known_pose_family(method)
          ? std::vector<std::string>(model::linear_names().begin(), model::linear_names().end())
          : std::vector<std::string>(model::Intrinsic::names().begin(), model::Intrinsic::names().end());
  return {n.begin(), n.end()};
}

std::vector<Pose> equal_start(const std::vector<Vec3>& dirs) {
  std::vector<Pose> p;
  for (const auto& u : dirs) p.push_back({u, 0.0});
  return p;
}

/// Where the search of n poses starts: the regular solids where n has one, the Fibonacci
/// lattice, two seeded random sets.
std::vector<std::vector<Pose>> starts_for(int n, std::uint64_t seed) {
  std::vector<std::vector<Pose>> s;
  if (n == 4) s.push_back(equal_start(tetrahedron()));
  if (n == 6) s.push_back(equal_start(preset_dirs("six_position", seed)));
  if (n == 12) s.push_back(equal_start(preset_dirs("icosahedron_12", seed)));
  if (n == 20) s.push_back(equal_start(preset_dirs("dodecahedron_20", seed)));
  s.push_back(equal_start(preset_dirs("fibonacci_" + std::to_string(n), seed)));
  for (std::uint64_t r = 0; r < 2; ++r)
    s.push_back(equal_start(preset_dirs("random_" + std::to_string(n), seed + 7919 * (r + 1))));
  return s;
}

}  // namespace

std::pair<double, std::string> design_display(const std::string& name, double sd_si, double gravity_mps2) {
  const std::string unit = calib::parameter_unit(name);
  if (unit == "m/s^2") return {sd_si / gravity_mps2 * 1e6, "ug"};
  if (unit == "rad") return {sd_si * 1e6, "urad"};
  if (unit == "1/(m/s^2)") return {sd_si * gravity_mps2 * 1e6, "ug/g2"};
  if (unit == "1/(m/s^2)^2") return {sd_si * gravity_mps2 * gravity_mps2 * 1e6, "ug/g3"};
  return {sd_si * 1e6, "ppm"};
}

std::pair<std::string, double> parse_design_target(const std::string& text,
                                                   const std::vector<std::string>& names,
                                                   double gravity_mps2) {
  const auto eq = text.find('=');
  const std::string shown = "--target '" + printable(text) + "'";
  if (eq == std::string::npos || eq == 0)
    throw Error(shown + ": expected NAME=SD with a unit, e.g. b0=0.5mg or M00=50ppm");
  const std::string name = text.substr(0, eq), value = text.substr(eq + 1);
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    const std::string near = nearest_key(name, names);
    throw Error(shown + ": no parameter '" + printable(name) + "' in this method (" + list + ")" +
                (near.empty() ? "" : "; did you mean '" + near + "'?"));
  }
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || !(std::isfinite(v) && v > 0))
    throw Error(shown + ": the standard deviation must be a positive number followed by its unit");
  std::string unit = value.substr(used);
  unit.erase(0, unit.find_first_not_of(' '));
  const std::string si_unit = calib::parameter_unit(name);
  const bool bias = si_unit == "m/s^2";
  static const std::map<std::string, double> kBias = {{"g", 1.0}, {"mg", 1e-3}, {"ug", 1e-6}, {"µg", 1e-6}};
  static const std::map<std::string, double> kRatio = {{"ppm", 1e-6},
                                                       {"%", 1e-2},
                                                       {"rad", 1.0},
                                                       {"mrad", 1e-3},
                                                       {"urad", 1e-6},
                                                       {"µrad", 1e-6},
                                                       {"deg", units::kDegToRad}};
  if (bias) {
    if (unit == "mps2" || unit == "m/s^2") return {name, v};
    if (auto it = kBias.find(unit); it != kBias.end()) return {name, v * it->second * gravity_mps2};
    throw Error(shown + ": " + name + " is a bias: give its unit as g, mg, ug or mps2");
  }
  // Second- and third-order terms as the scenario keys spell them (k2_ug_per_g2, k3_ug_per_g3).
  if (si_unit == "1/(m/s^2)") {
    if (unit == "ug/g2" || unit == "µg/g2") return {name, v * 1e-6 / gravity_mps2};
    throw Error(shown + ": " + name + " is a second-order coefficient: give its unit as ug/g2");
  }
  if (si_unit == "1/(m/s^2)^2") {
    if (unit == "ug/g3" || unit == "µg/g3") return {name, v * 1e-6 / (gravity_mps2 * gravity_mps2)};
    throw Error(shown + ": " + name + " is a third-order coefficient: give its unit as ug/g3");
  }
  if (auto it = kRatio.find(unit); it != kRatio.end()) return {name, v * it->second};
  throw Error(shown + ": " + name +
              " is dimensionless or an angle: give its unit as ppm, %, rad, mrad, urad or deg");
}

namespace design_detail {

std::vector<Vec3> tumble_dirs(const Scenario& sc, int n) {
  const Vec3& k = sc.schedule.tumble_axis_B;
  if (k.cwiseAbs().maxCoeff() < 1.0 - 1e-9)
    throw Error(fmt::format(
        "design --method ieee1293_tumble: schedule.tumble_axis [{:g}, {:g}, {:g}] is not a body axis (the "
        "estimator tumbles about one: give [1,0,0], [0,1,0] or [0,0,1])",
        k.x(), k.y(), k.z()));
  return preset_dirs("tumble_" + std::to_string(n), sc.seed, k);
}

const std::vector<int>& tumble_preset_counts() {
  static const std::vector<int> counts = {8, 12, 16, 24, 36};
  return counts;
}

std::vector<Vec3> preset_dirs(const std::string& preset, std::uint64_t seed, const Vec3& tumble_axis_B) {
  sim::ScheduleSpec spec;
  spec.preset = preset;
  spec.tumble_axis_B = tumble_axis_B;
  std::vector<Vec3> dirs;
  for (const auto& p : sim::expand_poses(spec, seed)) dirs.push_back(p.up_B);
  return dirs;
}

Setup make_setup(const DesignRequest& rq) {
  if (!known_method(rq.method))
    throw Error(
        "design: --method '" + printable(rq.method) +
        "': expected known_pose, orientation_free, known_pose_gls, orientation_free_gls or ieee1293_tumble "
        "(the methods whose bound the design searches)");
  if (rq.max_poses < 1 || rq.max_poses > 200)
    throw Error(fmt::format("design: --max-poses {} out of range 1..200", rq.max_poses));
  if (rq.threads < 1 || rq.threads > 1024)
    throw Error(fmt::format("design: --threads {} out of range 1..1024", rq.threads));
  if (rq.verify_trials < 0)
    throw Error(fmt::format("design: --verify {} must be a trial count >= 1", rq.verify_trials));
  if (rq.verify_trials > 0) check_trial_count(rq.verify_trials, "design: --verify");
  check_fidelity(rq.fidelity, "design");
  if (rq.predict_trials < 1 || rq.predict_trials > 1000)
    throw Error(fmt::format("design: {} prediction trials out of range 1..1000", rq.predict_trials));
  if (rq.targets.empty() && !(std::isfinite(rq.budget_s) && rq.budget_s > 0))
    throw Error("design: --budget-s must be a positive number of seconds (or give --target NAME=SD)");
  if (!(std::isfinite(rq.budget_s) && rq.budget_s >= 0))
    throw Error("design: --budget-s must be a number of seconds >= 0");
  if (rq.out_dir.empty()) throw Error("design: --out DIR is required");

  Setup s;
  s.text = read_scenario_text(rq.scenario_path);
  s.scenario = load_scenario_text(s.text, rq.scenario_path, rq.sets);
  s.names = tumble_method(rq.method) ? tumble_names(s.text, rq, s.scenario) : method_names(rq.method);
  s.model = make_model(s.scenario, rq.method, s.names);
  if (tumble_method(rq.method)) {
    // The fewest equally spaced positions whose bound determines every parameter (dwells of 10 s).
    const int limit = std::max(rq.max_poses, 12);
    int n = s.model.min_poses;
    for (; n <= limit; ++n) {
      std::vector<Pose> poses;
      for (const auto& u : tumble_dirs(s.scenario, n)) poses.push_back({u, 10.0});
      if (s.model.bound(intervals(s.model, poses))) break;
    }
    s.model.min_poses = n;
  }
  const int fewest = s.model.min_poses;
  // Default: one pose more than the fewest, so the fit keeps residual freedom for its check.
  s.min_poses = rq.min_poses.value_or(fewest + 1);
  if (s.min_poses < fewest)
    throw Error(fmt::format("design: --min-poses {}: {} needs at least {} poses to determine its parameters",
                            s.min_poses, rq.method, fewest));
  if (s.min_poses > rq.max_poses)
    throw Error(fmt::format("design: --min-poses {} is more than --max-poses {}", s.min_poses, rq.max_poses));

  const double g = s.model.gravity_mps2;
  s.criterion.mask.assign(s.names.size(), true);
  s.criterion.weight = Eigen::VectorXd(static_cast<Eigen::Index>(s.names.size()));
  for (std::size_t j = 0; j < s.names.size(); ++j)
    s.criterion.weight(static_cast<Eigen::Index>(j)) = reading_weight(s.names[j], g);
  s.reading_weight = s.criterion.weight;
  if (!rq.targets.empty()) {
    s.criterion.kind = Kind::worst;
    s.criterion.mask.assign(s.names.size(), false);
    for (const auto& t : rq.targets) {
      const auto [name, sd] = parse_design_target(t, s.names, g);
      const auto j =
          static_cast<std::size_t>(std::find(s.names.begin(), s.names.end(), name) - s.names.begin());
      if (s.criterion.mask[j]) throw Error("design: --target " + name + " given twice");
      s.criterion.mask[j] = true;
      s.criterion.weight(static_cast<Eigen::Index>(j)) = 1.0 / sd;
      s.targets.emplace_back(name, sd);
    }
    s.objective_text = "targets";
  } else if (rq.objective == "worst") {
    s.criterion.kind = Kind::worst;
  } else if (rq.objective == "A") {
    s.criterion.kind = Kind::a_optimal;
  } else if (rq.objective == "D") {
    s.criterion.kind = Kind::d_optimal;
  } else if (rq.objective.rfind("param:", 0) == 0) {
    const std::string name = rq.objective.substr(6);
    const auto it = std::find(s.names.begin(), s.names.end(), name);
    if (it == s.names.end()) {
      const std::string near = nearest_key(name, s.names);
      throw Error("design: --objective param:" + printable(name) + ": no such parameter of " + rq.method +
                  (near.empty() ? "" : "; did you mean '" + near + "'?"));
    }
    s.criterion.kind = Kind::worst;
    s.criterion.mask.assign(s.names.size(), false);
    s.criterion.mask[static_cast<std::size_t>(it - s.names.begin())] = true;
  } else {
    throw Error("design: --objective '" + printable(rq.objective) + "': expected worst, D, A or param:NAME");
  }
  if (s.objective_text.empty()) s.objective_text = rq.objective;
  return s;
}

void measure_loss(Setup& s, const DesignRequest& rq) {
  // The six faces held long enough for any detector setting: what the detector keeps of each
  // dwell but the first (which also holds the initial rest) is the dwell less loss_s.
  const calib::DetectorConfig& det = s.scenario.calibration.detector;
  const double need_s = std::max(det.window_s, det.min_interval_s) + 2.0 * det.trim_s;
  const double probe_dwell_s = std::max(10.0, 4.0 * need_s);
  std::vector<sim::PoseSpec> poses;
  for (const auto& u : preset_dirs("six_position", s.scenario.seed)) {
    sim::PoseSpec p = sim::pose_from_up(u);
    p.dwell_s = probe_dwell_s;
    poses.push_back(p);
  }
  const Scenario probe = load_scenario_text(
      scenario_text_with_poses(s.text, rq.scenario_path, rq.sets, poses, ""), rq.scenario_path);
  const StudyTruth truth = simulate_truth(probe);
  const TrialData data = simulate_trial(probe, truth, 0);
  const auto ivs = calib::detect_static(data.readings, probe.calibration.detector);
  std::vector<calib::NominalWindow> windows;
  for (const auto& p : truth.sim.nominal.poses) windows.push_back({p.up_B, p.dwell_start_ns, p.dwell_end_ns});
  const calib::Association a = calib::associate(ivs, windows);
  const double fs = s.model.sample_rate_hz;
  std::vector<double> losses;
  for (std::size_t k = 1; k < a.interval_of_pose.size(); ++k) {
    const int i = a.interval_of_pose[k];
    if (i < 0) continue;
    losses.push_back(probe_dwell_s - static_cast<double>(ivs[static_cast<std::size_t>(i)].samples) / fs);
  }
  if (losses.size() < 3)
    throw Error("design: the detector found " + std::to_string(losses.size()) + " of 5 probe dwells of " +
                fmt::format("{:g}", probe_dwell_s) +
                " s on this scenario's rig and sensor; check calibration.detector");
  std::sort(losses.begin(), losses.end());
  // Negative when the detector keeps some of the moves' smooth ends (it can: docs/calibration.md).
  s.model.loss_s = losses[losses.size() / 2];
  // The shortest dwell designed: what the detector needs kept, plus the loss, plus a margin of
  // half a second so that it is found in every trial.
  s.model.min_dwell_s = std::max(0.0, s.model.loss_s) + std::max(det.window_s, det.min_interval_s) + 0.5;
}

std::vector<std::string> leave_out_floors(Setup& s, double budget_s) {
  std::vector<std::string> notes;
  if (!s.model.coloured || !s.targets.empty() || s.objective_text.rfind("param:", 0) == 0) return notes;
  // The floor: the bound with the white noise and the rounding taken away, what the slow noise
  // (bias instability, random walk) alone leaves; judged on a reference schedule at the budget.
  Model floor_model = s.model;
  floor_model.sensor.noise.noise_density_mps2_rthz.setZero();
  floor_model.sensor.acq.resolution_mps2 = 0.0;
  std::optional<std::vector<Pose>> ref;
  for (const char* name : {"dodecahedron_20", "icosahedron_12", "six_position"}) {
    ref = equal_dwell(s.model, preset_dirs(name, s.scenario.seed), budget_s);
    if (ref && s.model.bound(intervals(s.model, *ref))) break;
    ref.reset();
  }
  if (!ref) return notes;
  const auto full = s.model.bound(intervals(s.model, *ref));
  const auto floor = floor_model.bound(intervals(floor_model, *ref));
  if (!full || !floor) return notes;
  std::vector<bool> mask = s.criterion.mask;
  std::string names;
  for (std::size_t j = 0; j < s.names.size(); ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    // Half the sd or more from the floor: no schedule of this length does much for it.
    if (mask[j] && std::sqrt((*floor)(i, i)) >= 0.5 * std::sqrt((*full)(i, i))) {
      mask[j] = false;
      names += (names.empty() ? "" : ", ") + s.names[j];
    }
  }
  if (names.empty() || std::none_of(mask.begin(), mask.end(), [](bool b) { return b; })) return notes;
  s.criterion.mask = mask;
  notes.push_back(
      "left out of the objective: " + names +
      ": the sensor's bias instability or random walk alone sets half or more of their bound at this "
      "budget (the bound with the white noise taken away), which no schedule of this length lowers "
      "much; --objective param:NAME or --target still takes them");
  return notes;
}

std::optional<Found> search(const Setup& s, double budget_s, int max_poses, int refine_iterations) {
  const Model& m = s.model;
  if (tumble_method(m.method)) {
    // The tumble's design is its count and dwell: equally spaced positions at equal dwells make
    // the harmonic columns orthogonal with equal weight, which no other spacing or split of a
    // white-noise budget improves on (docs/design.md); the order is the tumble's own, the
    // shortest path.
    std::optional<Found> best;
    for (int n = s.min_poses; n <= max_poses; ++n) {
      const auto poses = equal_dwell(m, tumble_dirs(s.scenario, n), budget_s);
      if (!poses) continue;
      const double v = evaluate(m, s.criterion, *poses);
      if (std::isfinite(v) && (!best || v < best->value)) best = Found{*poses, v};
    }
    return best;
  }
  std::vector<std::pair<double, Found>> by_n;
  for (int n = s.min_poses; n <= max_poses; ++n) {
    const auto f = best_of_n(m, s.criterion, n, budget_s, starts_for(n, s.scenario.seed), 20);
    if (f) by_n.emplace_back(f->value, *f);
  }
  if (by_n.empty()) return std::nullopt;
  std::sort(by_n.begin(), by_n.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::optional<Found> best;
  for (std::size_t i = 0; i < std::min<std::size_t>(3, by_n.size()); ++i) {
    const Found& f = by_n[i].second;
    auto r =
        best_of_n(m, s.criterion, static_cast<int>(f.poses.size()), budget_s, {f.poses}, refine_iterations);
    if (r && r->value > f.value) r = f;
    if (r && (!best || r->value < best->value)) best = r;
  }
  // The order: the shortest path from the first pose, unless that costs bound (it can when the
  // bound depends on the times: drift).
  if (best) {
    std::vector<Pose> ordered = shortest_path_order(best->poses);
    const double v = evaluate(m, s.criterion, ordered);
    if (v <= best->value * (1.0 + 1e-9)) best = Found{ordered, std::min(v, best->value)};
  }
  return best;
}

}  // namespace design_detail

}  // namespace accelbench::study
