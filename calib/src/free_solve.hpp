#pragma once
// The orientation-free least squares (internal): min over U, b and the directions u_k ∈ S² of
//   ½ Σ_k ρ(‖r_k‖²),  r_k = √w_k ∘ (m_k − (g U u_k + b))   (TriangularMeanResidual),
// U upper triangular (or diagonal for bias_gain), by Levenberg–Marquardt with the directions
// eliminated by their 2×2 Schur complements. It is the problem Ceres solved here before, written
// out on fixed-size types: with 2 + 9 parameters per few poses Ceres's set-up was two thirds of
// the estimator's time. The step on S² is u ← normalise(u + B(u) δ), B a tangent basis
// (tangent_basis); a robust loss enters as the weight ρ'(s) of an iteratively reweighted step,
// whose fixed points are the loss's stationary points.
#include <ceres/loss_function.h>

#include <string>
#include <vector>

#include "accelbench/model/types.hpp"

namespace accelbench::calib::detail {

struct FreeProblem {
  std::vector<Vec3> m;       ///< interval means
  std::vector<Vec3> sqrt_w;  ///< √ of each mean's per-axis weight
  double g = 0.0;
  bool diagonal = false;                      ///< bias_gain: U01, U02, U12 held at 0
  const ceres::LossFunction* loss = nullptr;  ///< none: plain least squares
  int max_iterations = 100;
};

struct FreeSolution {
  bool converged = false;
  int iterations = 0;  ///< as Ceres counts them: the start and every step tried
  double cost = 0.0;   ///< ½ Σ ρ(‖r_k‖²) at the solution
  std::string message;
};

/// Solves from the start in U6 (U00 U01 U02 U11 U12 U22), b and u (unit), which it overwrites.
/// Converged when the relative change of the cost falls to 1e-12, or the step to 1e-12 of the
/// parameters (the tolerances of solver_options).
FreeSolution solve_free(const FreeProblem& p, double U6[6], Vec3& b, std::vector<Vec3>& u);

}  // namespace accelbench::calib::detail
