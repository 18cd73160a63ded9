// accelbench design: the budget (or the target search), the candidates and their sample-level
// predictions, the outputs and --verify (design.hpp).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>

#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/engine/trial.hpp"
#include "accelbench/study/io/outputs.hpp"
#include "accelbench/study/io/writers.hpp"
#include "accelbench/study/plot/plot.hpp"
#include "accelbench/study/scale/design.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "accelbench/study/sys/atomic_write.hpp"
#include "accelbench/study/sys/output_dir.hpp"
#include "accelbench/study/sys/quote.hpp"
#include "design_internal.hpp"

namespace accelbench::study {

using namespace design_detail;
namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<sim::PoseSpec> pose_specs(const std::vector<Pose>& poses) {
  std::vector<sim::PoseSpec> out;
  for (const auto& p : poses) {
    sim::PoseSpec s = sim::pose_from_up(p.up_B);
    s.dwell_s = p.dwell_s;
    out.push_back(s);
  }
  return out;
}

std::string candidate_text(const Setup& s, const DesignRequest& rq, const std::vector<Pose>& poses,
                           const std::string& what) {
  return scenario_text_with_poses(
      s.text, rq.scenario_path, rq.sets, pose_specs(poses),
      s.scenario.description.empty() ? what : s.scenario.description + " — " + what);
}

Scenario candidate_scenario(const Setup& s, const DesignRequest& rq, const std::vector<Pose>& poses) {
  return load_scenario_text(candidate_text(s, rq, poses, ""), rq.scenario_path);
}

/// One field of every parameter of the method in a summary's "methods" block (NaN where absent).
Eigen::VectorXd per_parameter(const nlohmann::ordered_json& methods, const std::string& method,
                              const std::vector<std::string>& names, const char* key) {
  Eigen::VectorXd v = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(names.size()), kNaN);
  if (!methods.contains(method)) return v;
  const auto& params = methods[method]["parameters"];
  for (std::size_t j = 0; j < names.size(); ++j)
    if (params.contains(names[j]) && params[names[j]][key].is_number())
      v(static_cast<Eigen::Index>(j)) = params[names[j]][key].get<double>();
  return v;
}

/// The bound a study of the candidate reports, per parameter (predict_study, sample level).
Eigen::VectorXd predicted_sd(const Setup& s, const DesignRequest& rq, const std::vector<Pose>& poses) {
  const auto methods =
      predict_study(candidate_scenario(s, rq, poses), {rq.method}, rq.predict_trials, rq.threads);
  return per_parameter(methods, rq.method, s.names, "crlb_sd");
}

/// The objective of a predicted sd vector (worst and A on the diagonal; D from the search's
/// covariance, which the prediction has only the diagonal of).
double objective_of(const Setup& s, const Eigen::VectorXd& sd, const std::vector<Pose>& poses) {
  if (s.criterion.kind == Kind::d_optimal) return evaluate(s.model, s.criterion, poses);
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(sd.size(), sd.size());
  for (Eigen::Index j = 0; j < sd.size(); ++j) C(j, j) = std::isfinite(sd(j)) ? sd(j) * sd(j) : kNaN;
  return objective(s.criterion, C);
}

DesignCandidate make_candidate(const Setup& s, const DesignRequest& rq, const std::string& name,
                               const std::vector<Pose>& poses) {
  DesignCandidate c;
  c.name = name;
  c.poses = pose_specs(poses);
  c.duration_s = duration_s(s.model, poses);
  c.travel_deg = travel_rad(poses) * units::kRadToDeg;
  c.predicted_sd = predicted_sd(s, rq, poses);
  c.objective = objective_of(s, c.predicted_sd, poses);
  return c;
}

std::vector<Pose> as_poses(const DesignCandidate& c) {
  std::vector<Pose> p;
  for (const auto& ps : c.poses) p.push_back({ps.up_B, ps.dwell_s.value_or(0.0)});
  return p;
}

/// The presets at the budget, each at the equal dwell that fills it; fibonacci_N and random_N
/// at their best N in [fewest, max_poses] by the search's bound.
std::vector<std::pair<std::string, std::vector<Pose>>> preset_candidates(
    const Setup& s, double budget_s, int max_poses, std::vector<std::string>& infeasible) {
  std::vector<std::pair<std::string, std::vector<Pose>>> out;
  const auto add = [&](const std::string& name, const std::vector<Vec3>& dirs) {
    const auto poses = equal_dwell(s.model, dirs, budget_s);
    if (poses && std::isfinite(evaluate(s.model, s.criterion, *poses)))
      out.emplace_back(name, *poses);
    else
      infeasible.push_back(name);
  };
  if (tumble_method(s.model.method)) {
    for (const int n : tumble_preset_counts()) add("tumble_" + std::to_string(n), tumble_dirs(s.scenario, n));
    return out;
  }
  for (const char* p : {"six_position", "icosahedron_12", "dodecahedron_20"})
    add(p, preset_dirs(p, s.scenario.seed));
  for (const char* family : {"fibonacci_", "random_"}) {
    std::string best_name;
    std::vector<Pose> best;
    double best_v = std::numeric_limits<double>::infinity();
    for (int n = s.model.min_poses; n <= std::max(max_poses, s.model.min_poses); ++n) {
      const std::string name = family + std::to_string(n);
      const auto poses = equal_dwell(s.model, preset_dirs(name, s.scenario.seed), budget_s);
      if (!poses) continue;
      const double v = evaluate(s.model, s.criterion, *poses);
      if (v < best_v) best_v = v, best = *poses, best_name = name;
    }
    if (!best.empty())
      out.emplace_back(best_name, best);
    else
      infeasible.push_back(std::string(family) + "N");
  }
  return out;
}

double shortest_budget(const Setup& s) {
  return s.model.rest_s + (s.min_poses - 1) * s.model.move_s + s.min_poses * s.model.min_dwell_s + 0.01;
}

/// The shortest budget whose design meets every target (bisection on the search's objective,
/// which is ≤ 1 where the targets are met), or the longest allowed when none does.
double target_budget(const Setup& s, const DesignRequest& rq, DesignResult& res) {
  const double lo0 = shortest_budget(s), hi0 = rq.max_budget_s;
  if (!(hi0 > lo0))
    throw Error(fmt::format("design: --max-budget-s {:g} is shorter than the shortest schedule ({:.1f} s)",
                            hi0, lo0));
  const auto value = [&](double T) {
    const auto f = search(s, T, rq.max_poses, 40);
    return f ? f->value : std::numeric_limits<double>::infinity();
  };
  const double at_hi = value(hi0);
  if (!(at_hi <= 1.0)) {
    res.targets_met = false;
    return hi0;
  }
  if (value(lo0) <= 1.0) return lo0;
  double lo = lo0, hi = hi0;
  while (hi - lo > std::max(0.5, 0.005 * hi)) {
    const double mid = std::sqrt(lo * hi);
    (value(mid) <= 1.0 ? hi : lo) = mid;
  }
  return hi;
}

nlohmann::ordered_json sd_json(const Setup& s, const Eigen::VectorXd& v) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (std::size_t k = 0; k < s.names.size(); ++k) {
    const double x = v(static_cast<Eigen::Index>(k));
    j[s.names[k]] = std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr);
  }
  return j;
}

nlohmann::ordered_json candidate_json(const Setup& s, const DesignCandidate& c) {
  nlohmann::ordered_json j;
  j["name"] = c.name;
  j["duration_s"] = c.duration_s;
  j["travel_deg"] = c.travel_deg;
  j["objective"] =
      std::isfinite(c.objective) ? nlohmann::ordered_json(c.objective) : nlohmann::ordered_json(nullptr);
  auto poses = nlohmann::ordered_json::array();
  for (const auto& p : c.poses)
    poses.push_back({{"up", {p.up_B.x(), p.up_B.y(), p.up_B.z()}}, {"dwell_s", p.dwell_s.value_or(0.0)}});
  j["poses"] = poses;
  j["predicted_sd"] = sd_json(s, c.predicted_sd);
  if (c.rmse) {
    j["rmse"] = sd_json(s, *c.rmse);
    j["rmse_se"] = sd_json(s, *c.rmse_se);
  }
  return j;
}

/// "+z face up, tilted 35° toward +x": the body axis nearest to up, and the tilt from it.
std::string hand_held_line(std::size_t k, const sim::PoseSpec& p, double move_s) {
  const Vec3& u = p.up_B;
  Eigen::Index a = 0;
  u.cwiseAbs().maxCoeff(&a);
  const char* axis[] = {"x", "y", "z"};
  const auto sgn = [](double v) { return v >= 0 ? "+" : "-"; };
  std::string face = fmt::format("{}{} face up", sgn(u(a)), axis[a]);
  const Vec3 e = Vec3::Unit(a) * (u(a) >= 0 ? 1.0 : -1.0);
  const Vec3 perp = u - u.dot(e) * e;
  const double tilt_deg = std::atan2(perp.norm(), u.dot(e)) * units::kRadToDeg;
  std::string tilt;
  if (tilt_deg >= 2.0) {
    const Eigen::Index b = (a + 1) % 3, c = (a + 2) % 3;
    const double pb = perp(b), pc = perp(c);
    std::string toward;
    if (std::abs(pc) < 0.2 * std::abs(pb))
      toward = fmt::format("{}{}", sgn(pb), axis[b]);
    else if (std::abs(pb) < 0.2 * std::abs(pc))
      toward = fmt::format("{}{}", sgn(pc), axis[c]);
    else
      toward = fmt::format("{}{} and {}{} ({:.0f}° from {}{})", sgn(pb), axis[b], sgn(pc), axis[c],
                           std::atan2(std::abs(pc), std::abs(pb)) * units::kRadToDeg, sgn(pb), axis[b]);
    tilt = fmt::format(", tilted {:.0f}° toward {}", tilt_deg, toward);
  }
  return fmt::format(
      "pose {:2d}: {}{}; hold still {:.1f} s{}", k + 1, face, tilt, p.dwell_s.value_or(0.0),
      k == 0 ? " (after the first rest)" : fmt::format(" (move there within {:.1f} s)", move_s));
}

void verify(const Setup& s, const DesignRequest& rq, DesignCandidate& c, const std::string& dir) {
  RunOptions o;
  o.trials = rq.verify_trials;
  o.threads = rq.threads;
  o.out_dir = dir;
  o.methods = {rq.method};
  o.plots = false;
  o.max_memory = rq.max_memory;
  o.fidelity = rq.fidelity;
  const RunResult r = run_study(candidate_scenario(s, rq, as_poses(c)), o);
  c.rmse = per_parameter(r.summary["methods"], rq.method, s.names, "rmse");
  const Eigen::VectorXd n = per_parameter(r.summary["methods"], rq.method, s.names, "n");
  // The RMSE of n normal errors has a relative standard error of about 1/√(2n).
  c.rmse_se = c.rmse->cwiseQuotient((2.0 * n.array()).sqrt().matrix());
}

std::vector<std::string> verify_figure(const Setup& s, const DesignResult& res, const std::string& base) {
  plot::Figure fig;
  fig.panels.reserve(2);  // p and r are references into it
  auto& p = fig.panels.emplace_back();
  p.title = "predicted sd (bound) and Monte Carlo RMSE per parameter";
  p.xlabel = "parameter (order of design.json)";
  p.ylabel = "reading error at 1 g [{/Symbol m}g]";
  p.logy = true;
  const auto series = [&](const DesignCandidate& c, bool measured, const std::string& color) {
    plot::Series sr;
    sr.title = gnuplot_enhanced_escape(c.name) + (measured ? ": Monte Carlo RMSE" : ": predicted sd");
    sr.style = measured ? "points" : "linespoints";
    sr.color = color;
    const Eigen::VectorXd& v = measured ? *c.rmse : c.predicted_sd;
    for (Eigen::Index j = 0; j < v.size(); ++j) {
      sr.x.push_back(static_cast<double>(j));
      sr.y.push_back(v(j) * s.reading_weight(j) / s.model.gravity_mps2 * 1e6);
    }
    p.series.push_back(sr);
  };
  auto& r = fig.panels.emplace_back();
  r.title = "Monte Carlo RMSE / predicted sd (the band: ±7 %)";
  r.xlabel = p.xlabel;
  r.ylabel = "ratio";
  for (const double level : {0.93, 1.0, 1.07})
    r.series.push_back({"",
                        {-0.5, static_cast<double>(s.names.size()) - 0.5},
                        {level, level},
                        "lines",
                        "#999999",
                        1.0,
                        level == 1.0 ? "" : "2"});
  const auto ratio = [&](const DesignCandidate& c, const std::string& color) {
    plot::Series sr;
    sr.title = gnuplot_enhanced_escape(c.name);
    sr.style = "points";
    sr.color = color;
    for (Eigen::Index j = 0; j < c.predicted_sd.size(); ++j) {
      sr.x.push_back(static_cast<double>(j));
      sr.y.push_back((*c.rmse)(j) / c.predicted_sd(j));
    }
    r.series.push_back(sr);
  };
  ratio(res.design, "#1f77b4");
  if (res.best_preset >= 0 && res.presets[static_cast<std::size_t>(res.best_preset)].rmse)
    ratio(res.presets[static_cast<std::size_t>(res.best_preset)], "#d62728");
  series(res.design, false, "#1f77b4");
  series(res.design, true, "#1f77b4");
  if (res.best_preset >= 0 && res.presets[static_cast<std::size_t>(res.best_preset)].rmse) {
    series(res.presets[static_cast<std::size_t>(res.best_preset)], false, "#d62728");
    series(res.presets[static_cast<std::size_t>(res.best_preset)], true, "#d62728");
  }
  return plot::render(fig, base).files;
}

}  // namespace

DesignResult run_design(const DesignRequest& rq) {
  const auto t0 = std::chrono::steady_clock::now();
  Setup s = make_setup(rq);
  DesignResult res;
  res.names = s.names;
  measure_loss(s, rq);
  if (tumble_method(rq.method)) {
    const Vec3& k = s.scenario.schedule.tumble_axis_B;
    res.notes.push_back(
        fmt::format("ieee1293_tumble: the schedule is equally spaced positions about the tumble axis [{:g}, "
                    "{:g}, {:g}] at "
                    "equal dwells; the design chooses their count and dwell",
                    k.x(), k.y(), k.z()));
    if (noise_is_coloured(s.scenario.sensor))
      res.notes.push_back(
          "the sensor's noise is coloured; the tumble's bound, and so this design, assume white noise");
  }
  if (!s.scenario.schedule.spins.empty())
    res.notes.push_back(
        "the scenario's spin segments are not part of the designed schedule (scenario.yaml has none)");

  res.budget_s = s.targets.empty() ? rq.budget_s : target_budget(s, rq, res);
  for (const auto& n : leave_out_floors(s, res.budget_s)) res.notes.push_back(n);
  std::optional<Found> found = search(s, res.budget_s, rq.max_poses, 150);
  if (!found)
    throw Error(
        fmt::format("design: no schedule of {} to {} poses fits {:.1f} s on this rig (initial rest {:g} s, "
                    "{:g} s per move, "
                    "dwells of at least {:.2f} s): the shortest takes {:.1f} s",
                    s.min_poses, rq.max_poses, res.budget_s, s.model.rest_s, s.model.move_s,
                    s.model.min_dwell_s, shortest_budget(s)));
  // The targets on the sample-level prediction: the search's loss model is an average, so a
  // design may miss by a little; lengthen it by what the bound's √time scaling asks, at most thrice.
  res.design = make_candidate(s, rq, "design", found->poses);
  for (int round = 0; !s.targets.empty() && res.targets_met && round < 3; ++round) {
    const double miss = res.design.objective;
    if (!(miss > 1.0) || res.budget_s >= rq.max_budget_s) break;
    const double fixed = shortest_budget(s);
    res.budget_s = std::min(rq.max_budget_s, fixed + (res.budget_s - fixed) * miss * miss * 1.01);
    found = search(s, res.budget_s, rq.max_poses, 150);
    if (!found) break;
    res.design = make_candidate(s, rq, "design", found->poses);
  }
  if (!s.targets.empty()) {
    // Which target limits, and what the design reaches for it.
    double worst = 0.0;
    std::string limiting;
    for (const auto& [name, sd] : s.targets) {
      const auto j =
          static_cast<Eigen::Index>(std::find(s.names.begin(), s.names.end(), name) - s.names.begin());
      const double r = res.design.predicted_sd(j) / sd;
      if (!(r <= worst)) worst = r, limiting = name;
    }
    res.targets_met = res.targets_met && worst <= 1.0;
    const auto j =
        static_cast<Eigen::Index>(std::find(s.names.begin(), s.names.end(), limiting) - s.names.begin());
    const auto [v, unit] = design_display(limiting, res.design.predicted_sd(j), s.model.gravity_mps2);
    const auto [tv, tunit] = design_display(limiting, 1.0 / s.criterion.weight(j), s.model.gravity_mps2);
    res.target_note =
        res.targets_met
            ? fmt::format("every target met in {:.1f} s; the closest is {} at {:.4g} {} (target {:.4g} {})",
                          res.design.duration_s, limiting, v, unit, tv, tunit)
            : fmt::format(
                  "target {} = {:.4g} {} cannot be met within --max-budget-s {:g}: the best reachable is "
                  "{:.4g} {}",
                  limiting, tv, tunit, rq.max_budget_s, v, unit);
  }

  for (const auto& [name, poses] : preset_candidates(s, res.budget_s, rq.max_poses, res.infeasible_presets))
    res.presets.push_back(make_candidate(s, rq, name, poses));
  for (std::size_t i = 0; i < res.presets.size(); ++i)
    if (std::isfinite(res.presets[i].objective) &&
        (res.best_preset < 0 ||
         res.presets[i].objective < res.presets[static_cast<std::size_t>(res.best_preset)].objective))
      res.best_preset = static_cast<int>(i);
  if (rq.hand_held)
    for (std::size_t k = 0; k < res.design.poses.size(); ++k)
      res.instructions += hand_held_line(k, res.design.poses[k], s.model.move_s) + "\n";
  res.search_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // Every input checked and the design made: only now is DIR touched.
  const std::string design_text = candidate_text(
      s, rq, as_poses(res.design),
      fmt::format("schedule designed by accelbench design ({}, {:.0f} s)", s.objective_text, res.budget_s));
  const Scenario designed = load_scenario_text(design_text, rq.scenario_path);
  const StudyTruth truth = simulate_truth(designed);
  OutputDirOptions od;
  od.identity = nlohmann::json{{"scenario", designed.resolved}, {"method", rq.method},
                               {"objective", s.objective_text}, {"targets", rq.targets},
                               {"budget_s", res.budget_s},      {"verify", rq.verify_trials},
                               {"verify_fidelity", rq.fidelity}}
                    .dump();
  od.force = rq.force;
  od.inputs = {rq.scenario_path};
  const OutputDir out(rq.out_dir, design_outputs(), od);
  const fs::path dir(rq.out_dir);
  const auto put = [&](const std::string& name, const std::string& content) {
    write_file_atomic((dir / name).string(), content);
    res.files.push_back((dir / name).string());
  };
  put("schedule.csv", schedule_csv(truth.sim.nominal));
  put("scenario.yaml", design_text);
  if (rq.hand_held) put("instructions.txt", res.instructions);

  if (rq.verify_trials > 0) {
    fs::create_directories(dir / "verify");
    verify(s, rq, res.design, (dir / "verify" / "design").string());
    if (res.best_preset >= 0) {
      DesignCandidate& bp = res.presets[static_cast<std::size_t>(res.best_preset)];
      verify(s, rq, bp, (dir / "verify" / file_name_component(bp.name)).string());
    }
    if (rq.plots)
      for (const auto& f : verify_figure(s, res, (dir / "design_verify").string())) res.files.push_back(f);
  }

  nlohmann::ordered_json j;
  j["scenario"] = s.scenario.name;
  j["method"] = rq.method;
  j["objective"] = s.objective_text;
  j["objective_unit"] = s.targets.empty() && s.objective_text.rfind("param:", 0) != 0
                            ? "m/s^2 (reading error at 1 g)"
                            : (s.targets.empty() ? "SI unit of the parameter" : "sd / target");
  if (!s.targets.empty()) {
    nlohmann::ordered_json t = nlohmann::ordered_json::object();
    for (const auto& [name, sd] : s.targets) t[name] = sd;
    j["targets"] = t;
    j["targets_met"] = res.targets_met;
    j["target_note"] = res.target_note;
  }
  j["budget_s"] = res.budget_s;
  j["gravity_mps2"] = s.model.gravity_mps2;
  j["rig"] = {{"initial_rest_s", s.model.rest_s},
              {"transition_s", s.model.move_s},
              {"dwell_loss_s", s.model.loss_s},
              {"min_dwell_s", s.model.min_dwell_s}};
  j["predicted_from"] =
      fmt::format("the bound of {} sample-level trials of each schedule (predict_study)", rq.predict_trials);
  j["design"] = candidate_json(s, res.design);
  auto presets = nlohmann::ordered_json::array();
  for (const auto& c : res.presets) presets.push_back(candidate_json(s, c));
  j["presets"] = presets;
  j["infeasible_presets"] = res.infeasible_presets;
  if (res.best_preset >= 0) {
    const DesignCandidate& bp = res.presets[static_cast<std::size_t>(res.best_preset)];
    j["best_preset"] = bp.name;
    j["design_over_best_preset"] = sd_json(s, res.design.predicted_sd.cwiseQuotient(bp.predicted_sd));
  }
  if (rq.verify_trials > 0) {
    j["verify_trials"] = rq.verify_trials;
    j["verify_fidelity"] = rq.fidelity;
  }
  j["notes"] = res.notes;
  j["search_s"] = res.search_s;
  res.json = j;
  put("design.json", j.dump(2) + "\n");
  return res;
}

}  // namespace accelbench::study
