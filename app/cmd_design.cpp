// accelbench design: the schedule that minimises the bound within a budget, or the shortest
// that meets targets, against the presets at the same budget (study/scale/design.hpp).
#include <fmt/core.h>

#include <memory>
#include <string>
#include <vector>

#include "accelbench/study/scale/design.hpp"
#include "accelbench/study/sys/quote.hpp"
#include "commands.hpp"
#include "output_flags.hpp"

namespace accelbench::app {

namespace {

std::string sd_text(const std::string& name, double sd, double g) {
  if (!std::isfinite(sd)) return "-";
  const auto [v, unit] = study::design_display(name, sd, g);
  return fmt::format("{:.4g} {}", v, unit);
}

void print_result(const study::DesignRequest& rq, const study::DesignResult& r, double g) {
  const study::DesignCandidate& d = r.design;
  fmt::print("design for {} ({}), budget {:.1f} s: {} poses, {:.1f} s, {:.0f}° of travel\n", rq.method,
             study::printable(r.json.value("objective", std::string())), r.budget_s, d.poses.size(),
             d.duration_s, d.travel_deg);
  for (std::size_t k = 0; k < d.poses.size(); ++k)
    fmt::print("  pose {:2d}: up [{:+.4f}, {:+.4f}, {:+.4f}]  dwell {:.3f} s\n", k + 1, d.poses[k].up_B.x(),
               d.poses[k].up_B.y(), d.poses[k].up_B.z(), d.poses[k].dwell_s.value_or(0.0));
  if (!r.target_note.empty()) fmt::print("{}\n", r.target_note);
  const study::DesignCandidate* bp =
      r.best_preset >= 0 ? &r.presets[static_cast<std::size_t>(r.best_preset)] : nullptr;
  fmt::print("\npredicted sd (the bound a study reports){}\n",
             bp ? fmt::format("; best preset at this budget: {}", study::printable(bp->name)) : "");
  fmt::print("  {:<10} {:>14} {:>14} {:>8}{}\n", "parameter", "design", bp ? "best preset" : "",
             bp ? "ratio" : "",
             d.rmse ? fmt::format(" {:>14} {:>14}", "design rmse", bp && bp->rmse ? "preset rmse" : "") : "");
  for (std::size_t j = 0; j < r.names.size(); ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    std::string line =
        fmt::format("  {:<10} {:>14} {:>14} {:>8}", r.names[j], sd_text(r.names[j], d.predicted_sd(i), g),
                    bp ? sd_text(r.names[j], bp->predicted_sd(i), g) : "",
                    bp ? fmt::format("{:.3f}", d.predicted_sd(i) / bp->predicted_sd(i)) : "");
    if (d.rmse)
      line += fmt::format(" {:>14} {:>14}", sd_text(r.names[j], (*d.rmse)(i), g),
                          bp && bp->rmse ? sd_text(r.names[j], (*bp->rmse)(i), g) : "");
    fmt::print("{}\n", line);
  }
  fmt::print("\npresets at {:.1f} s (objective, lower is better):\n", r.budget_s);
  fmt::print("  {:<18} {:>12}  design\n", "design", fmt::format("{:.4g}", d.objective));
  for (const auto& p : r.presets)
    fmt::print("  {:<18} {:>12}  {} poses\n", study::printable(p.name), fmt::format("{:.4g}", p.objective),
               p.poses.size());
  for (const auto& n : r.infeasible_presets)
    fmt::print("  {:<18} {:>12}  does not fit or determine the parameters\n", study::printable(n), "-");
  for (const auto& n : r.notes) fmt::print("note: {}\n", n);
  if (!r.instructions.empty()) fmt::print("\nby hand:\n{}", r.instructions);
  fmt::print("designed in {:.2f} s\nwrote", r.search_s);
  for (const auto& f : r.files) fmt::print(" {}", study::printable(f));
  fmt::print("\n");
}

}  // namespace

void register_design(CLI::App& app, Runner& run) {
  auto* sub = app.add_subcommand(
      "design", "Design the pose schedule that minimises the Cramér–Rao bound within a time budget");
  auto rq = std::make_shared<study::DesignRequest>();
  auto flags = std::make_shared<OutputFlags>();
  sub->add_option("scenario", rq->scenario_path, "scenario YAML file (its rig, sensor and detector)")
      ->required();
  sub->add_option("--budget-s", rq->budget_s,
                  "total schedule time, s: initial rest, moves and dwells (with --target: not needed)");
  sub->add_option("--objective", rq->objective,
                  "worst (largest sd as reading error at 1 g), D, A or param:NAME")
      ->default_val("worst");
  sub->add_option("--method", rq->method,
                  "known_pose, orientation_free, known_pose_gls, orientation_free_gls or ieee1293_tumble")
      ->default_val("known_pose");
  sub->add_option("--max-poses", rq->max_poses, "most poses considered")->default_val(20);
  sub->add_option("--min-poses", rq->min_poses,
                  "fewest poses considered (default: one more than the method needs, so the fit has "
                  "residual freedom)");
  sub->add_option("--set", rq->sets, "override a scenario key: key.path=value (repeatable)");
  sub->add_option("--target", rq->targets,
                  "NAME=SD with its unit (b0=0.5mg, M00=50ppm, angle_xy=20urad; repeatable): the "
                  "shortest schedule that meets them all");
  sub->add_option("--max-budget-s", rq->max_budget_s, "longest schedule a --target search considers, s")
      ->default_val(4.0 * 3600.0);
  sub->add_option("--verify", rq->verify_trials,
                  "Monte Carlo of the design and of the best preset with this many trials (in DIR/verify/)");
  sub->add_option("--fidelity", rq->fidelity,
                  "fidelity of the --verify studies: sample or means (as run's; the predictions are always "
                  "sample level)")
      ->default_val("sample");
  sub->add_option("--threads", rq->threads, "worker threads of the predictions and --verify")->default_val(1);
  sub->add_flag("--hand-held", rq->hand_held,
                "also write instructions a person can follow (instructions.txt)");
  sub->add_flag(
      "--no-plots", [rq](std::int64_t) { rq->plots = false; }, "skip the --verify figure");
  sub->add_option("--out", rq->out_dir, "output directory")->required();
  add_output_flags(sub, *flags,
                   "replace the design in --out if it is another one (its outputs are removed first; other "
                   "files are left alone)");
  sub->callback([&run, rq, flags] {
    run = [rq, flags]() -> int {
      rq->force = flags->force;
      rq->max_memory = flags->max_memory;
      const study::DesignResult r = study::run_design(*rq);
      print_result(*rq, r, r.json.contains("gravity_mps2") ? r.json["gravity_mps2"].get<double>() : 9.80665);
      return kExitOk;
    };
  });
}

}  // namespace accelbench::app
