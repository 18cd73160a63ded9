#pragma once
// `accelbench design`: the schedule that minimises an estimator's Cramér–Rao bound within a time
// budget on the scenario's rig, or the shortest one that meets per-parameter targets, compared
// with the preset schedules at the same budget (docs/design.md).
//
// A candidate is N poses (direction up_B, dwell) in time order; its duration is
// initial_rest_s + (N − 1) transition_s + Σ dwell (the body starts at the first pose). The search
// works on the bound of the interval means the candidate gives (design_search.hpp), with what a
// dwell loses to settling and to the detector's edges measured once in the simulator; every
// reported prediction is the bound a study of the schedule reports (engine predict_study, sample
// level: readings, detection, the estimator's own bound), and --verify measures the Monte Carlo
// RMSE beside it.
//
// Objectives, over the method's parameters (each parameter's sd scaled to the reading error it
// makes at 1 g: a bias as it is, a scale factor, misalignment, gain or angle times g, a second-
// order or cross-coupling term times g², a third-order one times g³):
//   worst        the largest scaled sd            A   the rms scaled sd
//   D            det(W C W)^(1/2p), the geometric mean of the scaled error ellipsoid's axes
//   param:NAME   that parameter's sd
//   targets      the largest sd_j / target_j over the targeted parameters (≤ 1: met)
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "accelbench/sim/schedule.hpp"

namespace accelbench::study {

struct DesignRequest {
  std::string scenario_path;
  std::vector<std::string> sets;      ///< --set key=value overrides, as run takes them
  std::string method = "known_pose";  ///< known_pose, orientation_free, their _gls forms, ieee1293_tumble
  double budget_s = 0.0;              ///< total schedule time; 0 with targets: the shortest that meets them
  std::string objective = "worst";    ///< worst, D, A or param:NAME
  int max_poses = 20;
  std::optional<int> min_poses;        ///< default: the fewest that leave the fit residual freedom
  std::vector<std::string> targets;    ///< NAME=SD with a unit (b0=0.5mg, M00=50ppm, angle_xy=20urad)
  double max_budget_s = 4.0 * 3600.0;  ///< the longest schedule a target search considers
  int verify_trials = 0;               ///< > 0: Monte Carlo of the design and of the best preset
  int predict_trials = 8;              ///< sample-level trials behind each prediction
  int threads = 1;
  bool hand_held = false;  ///< also write instructions a person can follow
  bool plots = true;
  std::string out_dir;
  bool force = false;
  std::string max_memory;           ///< --max-memory of the --verify studies
  std::string fidelity = "sample";  ///< --fidelity of the --verify studies (RunOptions::fidelity)
};

/// One schedule of the comparison: the design or a preset at the same budget.
struct DesignCandidate {
  std::string name;                  ///< "design", "six_position", "fibonacci_14", ...
  std::vector<sim::PoseSpec> poses;  ///< time order, every dwell_s set
  double duration_s = 0.0;
  double travel_deg = 0.0;                 ///< great-circle angle between successive directions
  Eigen::VectorXd predicted_sd;            ///< the study's bound, method parameter order (SI)
  double objective = 0.0;                  ///< of predicted_sd (D: of the search's covariance)
  std::optional<Eigen::VectorXd> rmse;     ///< --verify: Monte Carlo RMSE
  std::optional<Eigen::VectorXd> rmse_se;  ///< its standard error (√(2n)-normal approximation)
};

struct DesignResult {
  std::vector<std::string> names;  ///< the method's parameters
  DesignCandidate design;
  std::vector<DesignCandidate> presets;
  std::vector<std::string> infeasible_presets;  ///< presets whose dwell would not fit the budget
  int best_preset = -1;                         ///< index into presets
  double budget_s = 0.0;                        ///< the budget designed for (the target search's answer)
  bool targets_met = true;
  std::string target_note;   ///< which target could not be met and the best reachable value
  std::string instructions;  ///< hand-held: one line per pose
  std::vector<std::string> notes;
  std::vector<std::string> files;  ///< written, in DIR
  nlohmann::ordered_json json;     ///< design.json
  double search_s = 0.0;           ///< wall time of the search and predictions (not of --verify)
};

/// Designs, writes DIR/schedule.csv, DIR/scenario.yaml, DIR/design.json (and instructions.txt,
/// verify/…, the verify figure) and returns what it wrote. Every option and the scenario are
/// checked before DIR is touched (Error naming the option); DIR is an OutputDir.
DesignResult run_design(const DesignRequest& request);

/// The readable form of a parameter's sd: µg for biases, ppm for scale factors, misalignments
/// and gains, µrad for angles (value and unit).
std::pair<double, std::string> design_display(const std::string& name, double sd_si, double gravity_mps2);

/// "NAME=SD UNIT" of a target, in SI (Error naming the target, the unit expected for the
/// parameter and the method's parameter names for an unknown one).
std::pair<std::string, double> parse_design_target(const std::string& text,
                                                   const std::vector<std::string>& names,
                                                   double gravity_mps2);

}  // namespace accelbench::study
