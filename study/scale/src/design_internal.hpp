#pragma once
// The parts of `accelbench design` shared by its search (design.cpp) and its run and outputs
// (design_run.cpp).
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "accelbench/study/scale/design.hpp"
#include "accelbench/study/scale/design_search.hpp"
#include "accelbench/study/scenario/scenario.hpp"

namespace accelbench::study::design_detail {

/// The request checked and turned into the search's terms.
struct Setup {
  std::string text;                ///< the scenario file's bytes (rewritten with each candidate's poses)
  Scenario scenario;               ///< loaded with the overrides
  std::vector<std::string> names;  ///< the method's parameters
  Model model;
  Criterion criterion;
  Eigen::VectorXd reading_weight;  ///< per parameter: the reading error at 1 g per unit (design.hpp)
  int min_poses = 0;
  std::vector<std::pair<std::string, double>> targets;  ///< name, sd (SI)
  std::string objective_text;
};

/// Checks every option and loads the scenario (Error naming the option); touches no file.
Setup make_setup(const DesignRequest& request);
/// Measures Model::loss_s in the simulator (six long dwells, one trial) and sets min_dwell_s.
void measure_loss(Setup& setup, const DesignRequest& request);
/// With coloured noise, takes out of the objective (worst, A, D) the parameters whose bound the
/// slow noise alone sets by half or more at this budget; returns the note that says so.
std::vector<std::string> leave_out_floors(Setup& setup, double budget_s);
/// The best design within budget_s of min_poses..max_poses poses, in the order it is run.
std::optional<Found> search(const Setup& setup, double budget_s, int max_poses, int refine_iterations);
/// The directions of a preset schedule (tumble_N about tumble_axis_B).
std::vector<Vec3> preset_dirs(const std::string& preset, std::uint64_t seed,
                              const Vec3& tumble_axis_B = Vec3::UnitY());
/// ieee1293_tumble: its schedules are n equally spaced positions about the scenario's tumble axis.
inline bool tumble_method(const std::string& method) { return method == "ieee1293_tumble"; }
/// The n directions of the tumble about the scenario's axis, which must be a body axis (the
/// estimator finds its plane as the one perpendicular to a body axis); Error otherwise.
std::vector<Vec3> tumble_dirs(const Scenario& scenario, int n);
/// The tumble presets compared with a tumble design (tumble_N, IEEE 1293's usual counts).
const std::vector<int>& tumble_preset_counts();

}  // namespace accelbench::study::design_detail
