#pragma once
// The frame every estimator works in, derived from the interval means alone, so that results do
// not depend on the unit or offset of the readings (raw counts fit like SI readings).
//
//   m̃ = (m − c) / q        solver frame (exact): c on a power-of-two grid, q a power of two
//   d = (m − ĉ) / ‖m − ĉ‖  direction of a mean about the data centre ĉ (decisions only)
//
// Centre ĉ and radius R: an algebraic sphere fit of the means, ‖m‖² + pᵀm + e = 0 by linear
// least squares on means already centred on their midrange and scaled by their rms spread (so
// the fit itself is unit- and offset-free); ĉ = −p/2, R = √(‖ĉ‖² − e). The sphere is a start,
// not a model: per-axis gain differences of a few per cent move ĉ by a few per cent of R. With
// fewer than four means off one plane (the sphere is not determined) ĉ is the midrange per
// axis and R the rms distance from it.
//
// Solver frame: q = 2^round(log2(R/g)) (≈ the gain in input units per m/s², 1 for SI readings
// and for tables in g with g = 1) and c = Q·round(ĉ/Q) per axis with Q = 2^⌈log2 R⌉. Both are
// powers of two, so the map adds no rounding of its own where it matters: an axis whose centre
// is within Q/2 of zero (SI readings: the bias is far below g) is not shifted, SI inputs are
// solved bit for bit as before, and for raw counts (offset ≫ R) m − c is exact. After it the
// means lie within about one radius of the origin with a radius of about g.
#include <cstddef>
#include <vector>

#include "accelbench/calib/calibrate.hpp"

namespace accelbench::calib {

/// Where the means are: the data centre, radius and the midrange.
struct DataCentre {
  Vec3 centre = Vec3::Zero();  ///< ĉ above (input units)
  double radius = 0.0;         ///< R above
  bool sphere_fit = false;     ///< false: midrange (the sphere was not determined)
};
DataCentre data_centre(const std::vector<Vec3>& means);

/// Unit directions (m_k − ĉ)/‖m_k − ĉ‖ (a mean at the centre gives the zero vector).
std::vector<Vec3> centred_directions(const std::vector<Vec3>& means, const DataCentre& centre);
/// Directions more than min_angle_rad apart (greedy: each joins the first earlier one within it).
std::size_t distinct_directions(const std::vector<Vec3>& directions, double min_angle_rad);
/// The count the orientation-free methods use: centred directions, 1° apart.
std::size_t distinct_directions(const std::vector<PoseObservation>& poses);

/// m̃ = (m − centre)/scale; identity() when centre = 0 and scale = 1.
struct Normalisation {
  Vec3 centre = Vec3::Zero();
  double scale = 1.0;
  bool identity() const { return scale == 1.0 && (centre.array() == 0.0).all(); }
  /// The input with means (m − c)/q and sd/q; everything else unchanged.
  CalibInput apply(const CalibInput& in) const;
  /// An estimate of the normalised input mapped back to input units: parameters by their unit
  /// (parameters.hpp: m/s² → c + q x for biases, dimensionless → q x, rad unchanged), the
  /// covariances, linear, intrinsic and residual_rms likewise. Unchanged when identity().
  void restore(Estimate& e) const;
};
Normalisation solver_normalisation(const std::vector<PoseObservation>& poses, double gravity_mps2);

}  // namespace accelbench::calib
