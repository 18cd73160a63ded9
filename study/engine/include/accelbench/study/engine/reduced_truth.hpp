#pragma once
// Truth and Cramér–Rao bound of the reduced estimators (two_point, planar_four,
// ieee1293_tumble), each in the estimator's own parameterisation.
//
// Every pose is a nominal direction up_B (f_B = g up_B) with the white-noise weight of its
// interval mean per axis, w_i = samples / σ_i², and its mean temperature θ. The noise-free
// response y(f_B, θ) is the sensor model's (model::DeterministicModel, turn-on bias added to K0).
//
// two_point on axis a (poses +e_a, −e_a):  k = (y_a(+) − y_a(−)) / 2g,  b = (y_a(+) + y_a(−)) / 2.
//   Linear sensor: k = M_aa, b = K0_a. Its model m± = b ± k g gives I = Σ± w± [±g 1]ᵀ[±g 1].
// planar_four, axis i with plane partner j (poses ±e_i, ±e_j):  A = (y_i(+i) − y_i(−i)) / 2,
//   B = (y_i(+j) − y_i(−j)) / 2, b = mean of the four, k = √(A² + B²)/g, α = atan2(B, A).
//   Linear sensor: k = ‖(M_ii, M_ij)‖, α = atan2(M_ij, M_ii), b = K0_i. Its model
//   m(±i) = b ± g k cos α, m(±j) = b ± g k sin α, per axis (3 parameters, 4 means).
// ieee1293_tumble (sensor-model.md §7, calib/src/tumble.cpp): for in-plane axis j with partner
//   p, f_B = g (cos θ e_j + sin θ e_p). With t_i the unit sensitive direction of sensor axis i
//   in body axes (rows of T C_SB), A = t_j·e_j, B = t_j·e_p, a_q = t_q·e_j, b_q = t_q·e_p,
//   r² = A² + B², and K0' = K0 + turn-on + TB Δθ, K1' = K1 (1 + TSF Δθ), the noise-free
//   y_j(θ) = K0' + K1' x_j(θ) is exactly the trigonometric polynomial
//     1      : K0' + K1' g² [K2 r²/2 + Σ_q K_q (A a_q + B b_q)/2]
//     cos θ  : K1' g A (1 + ¾ K3 g² r²)           sin θ  : K1' g B (1 + ¾ K3 g² r²)
//     cos 2θ : K1' g² [K2 (A² − B²)/2 + Σ_q K_q (A a_q − B b_q)/2]
//     sin 2θ : K1' g² [K2 A B + Σ_q K_q (A b_q + B a_q)/2]
//     cos 3θ : K1' K3 g³ (A³ − 3 A B²)/4          sin 3θ : K1' K3 g³ (3 A² B − B³)/4
//   (q = the pendulous (j+1)%3 and output (j+2)%3 axes with K_q = Kip_j, Kio_j). Without
//   misalignment (A = 1, B = 0) this is the table of §7 with Kpp = 0. The estimator's
//   coefficients are the weighted projection of this polynomial onto the columns it fits at
//   the nominal angles (exact: aliasing and the unfitted sin 3θ included), and its parameters
//   are its own inversion of them: K1 = (c1 − 3 c3)/g, K3 = 4 c3/(K1 g³), K1eff = c1/g,
//   δ = s1/(K1 g), K_cross = 2 s2/(K1 g²), K2 = 2 c2/(K1 g²), K0 = c0 − c2. So with
//   misalignment K1 is the input-axis projection K1' A (1 + 3 K3 g² B²), δ ≈ B/A, and the
//   cross-coupling picks up 2 K2 A B. The tumble axis k reports the constant of its fit of
//   1, cos θ, sin θ (its own misalignment toward the plane as nuisance).
//   Asymmetry δK1 (a square wave in θ) is outside the polynomial. Without the estimator's
//   asymmetry column it is outside its model too and is left out of the truth, so it shows as
//   error. With it (names dK1_j) the noise-free means gain K1 δK1 sgn(u_j) x_j(θ) (u_j the
//   sensitive-axis input t_j·f_B, so through mounting and misalignment: ≈ K1 δK1 g r |cos(θ − φ)|,
//   tan φ = B/A), the column |cos θ| is fitted after the harmonics, and dK1 = a/(K1 g) with a its
//   coefficient: δK1 on an aligned axis, K1 the mean of the two one-sided scales.
//   Bound: the fitted means are linear in the coefficients, I_c = X_sᵀ W X_s (X_s the seen
//   columns at the nominal angles), CRLB = G I_c⁻¹ Gᵀ with G = ∂(parameters)/∂(coefficients)
//   at the truth (analytic), axes independent.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "accelbench/model/params.hpp"
#include "accelbench/model/types.hpp"

namespace accelbench::study {

/// One nominal pose as a reduced estimator's truth and bound see it.
struct ReducedPose {
  Vec3 up_B = Vec3::UnitZ();   ///< nominal up direction, body axes: f_B = g up_B
  Vec3 weight = Vec3::Zero();  ///< samples / σ_i² of the interval mean per axis (1/(m/s²)²)
  double temperature_c = 25.0;
};

/// Truth per parameter (the estimate's names order; NaN where undefined) and the bound
/// covariance of that set (nullopt when the poses do not determine it).
struct ReducedTruthBound {
  Eigen::VectorXd truth;
  std::optional<Eigen::MatrixXd> bound;
};

/// two_point's (k, b) on axis `axis`. Throws Error when no pose lies along +e_axis or −e_axis.
ReducedTruthBound two_point_truth_bound(const model::Deterministic& det, const Vec3& turn_on_bias_mps2,
                                        const std::vector<ReducedPose>& poses, int axis, double g);

/// planar_four's k_<a>, b_<a>, alpha_<a> for the names given (a in x, y, z; the plane partner
/// is the other axis named). Throws Error for a missing flip pose or a name it does not know.
ReducedTruthBound planar_four_truth_bound(const model::Deterministic& det, const Vec3& turn_on_bias_mps2,
                                          const std::vector<ReducedPose>& poses,
                                          const std::vector<std::string>& names, double g);

/// The exact harmonic coefficients (1, cos θ, sin θ, cos 2θ, sin 2θ, cos 3θ, sin 3θ) of the
/// noise-free output of sensor axis i over the tumble f_B = g (cos θ e_j + sin θ e_p), at
/// temperature θ_c (the table of this header's comment, for any sensor axis i).
Eigen::Matrix<double, 7, 1> tumble_harmonics(const model::Deterministic& det, const Vec3& turn_on_bias_mps2,
                                             int i, int j, int p, double g, double temperature_c);

/// ieee1293_tumble's parameters for the names given (K0_<k> of the tumble axis first, then per
/// in-plane axis K0, K1, K3 or K1eff, K2, Kip/Kio, delta_<j>_<p>, dK1_<j>). Throws Error when the poses
/// are not one tumble plane or a name is unknown.
ReducedTruthBound tumble_truth_bound(const model::Deterministic& det, const Vec3& turn_on_bias_mps2,
                                     const std::vector<ReducedPose>& poses,
                                     const std::vector<std::string>& names, double g);

}  // namespace accelbench::study
