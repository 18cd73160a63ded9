#pragma once
// The search of `accelbench design` (docs/design.md), pure arithmetic on the bound (public for
// its tests; the command is design.hpp).
//
// A schedule is N poses in time order, pose k a direction up_B,k and a dwell d_k. The body starts
// at pose 0 resting (schedule.initial_rest_s), so
//
//   duration = rest_s + (N − 1) move_s + Σ_k d_k
//   interval k: n_k = (d_k − loss_s) f_s samples (+ rest_s f_s for k = 0), f_B,k = g up_B,k,
//               σ_k = white_noise_sigma(sensor, f_B,k, θ), starting at
//               t_k = rest_s + Σ_{j<k} (d_j + move_s) (0 for k = 0) + loss_s / 2
//
// loss_s is what the detector leaves out of a dwell (settling after the move, its window and
// trim), measured in the simulator (design.cpp). The bound of that interval set is the
// estimator's Cramér–Rao bound (engine/crlb.hpp) and the objective a function of it:
//
//   worst    max_j w_j sd_j          A   (mean_j (w_j sd_j)²)^½        D   det(W C W)^(1/2p)
//
// over the parameters of the mask, sd_j = √C_jj. w_j = 1 / scale_j (design.hpp: the reading
// error a parameter's error makes at 1 g; for targets 1 / target_j), so every value is in the
// same unit and 1 means "at the scale".
#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "accelbench/model/linear.hpp"
#include "accelbench/model/params.hpp"
#include "accelbench/study/engine/crlb.hpp"

namespace accelbench::study::design_detail {

struct Pose {
  Vec3 up_B = Vec3::UnitZ();
  double dwell_s = 0.0;
};

enum class Kind { worst, a_optimal, d_optimal };

struct Criterion {
  Kind kind = Kind::worst;
  Eigen::VectorXd weight;  ///< w_j per parameter (method order)
  std::vector<bool> mask;  ///< the parameters it counts
};

/// Everything the bound of a candidate depends on.
struct Model {
  std::string method;  ///< known_pose or orientation_free
  model::SensorParams sensor;
  model::LinearCalibration truth;  ///< nominal linear model (the orientation-free bound depends on it)
  double gravity_mps2 = 9.80665;
  double sample_rate_hz = 100.0;
  double rest_s = 2.0, move_s = 2.0;
  double loss_s = 0.0;       ///< samples a dwell loses to settling and the detector's edges
  double min_dwell_s = 1.0;  ///< shortest dwell the detector accepts (design.cpp)
  double temperature_c = 25.0;
  int min_poses = 4;      ///< the method's least count that determines its parameters
  bool coloured = false;  ///< the bound is the whole noise model's (it depends on the times)
  /// The bound of an interval set (method order), nullopt when it does not determine them.
  std::function<std::optional<Eigen::MatrixXd>(const std::vector<CrlbInterval>&)> bound;
};

double duration_s(const Model& m, const std::vector<Pose>& poses);
std::vector<CrlbInterval> intervals(const Model& m, const std::vector<Pose>& poses);
/// The objective of a covariance (+inf for none).
double objective(const Criterion& c, const std::optional<Eigen::MatrixXd>& cov);
/// The objective of a candidate.
double evaluate(const Model& m, const Criterion& c, const std::vector<Pose>& poses);

/// The directions with the dwell that fills the budget, equal for all (nullopt: they do not fit,
/// every dwell would be shorter than min_dwell_s).
std::optional<std::vector<Pose>> equal_dwell(const Model& m, const std::vector<Vec3>& up_B, double budget_s);

/// The best schedule of exactly n poses within budget_s from the starts (each optimised:
/// directions on the sphere and the dwell split, by quasi-Newton on the smooth form of the
/// objective; a start's dwells give the initial split, all 0: equal). nullopt when n poses do not
/// fit. Deterministic.
struct Found {
  std::vector<Pose> poses;
  double value = 0.0;
};
std::optional<Found> best_of_n(const Model& m, const Criterion& c, int n, double budget_s,
                               const std::vector<std::vector<Pose>>& starts, int iterations);

/// The order of the poses that keeps pose 0 first and shortens the path between successive
/// directions (nearest neighbour, then 2-opt on the great-circle angle).
std::vector<Pose> shortest_path_order(const std::vector<Pose>& poses);

/// Total great-circle angle travelled between successive directions, rad.
double travel_rad(const std::vector<Pose>& poses);

/// The regular tetrahedron's directions (the fewest poses whose moment matrix is isotropic).
std::vector<Vec3> tetrahedron();

}  // namespace accelbench::study::design_detail
