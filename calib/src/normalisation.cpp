#include "accelbench/calib/normalisation.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "accelbench/calib/parameters.hpp"

namespace accelbench::calib {

namespace {

Vec3 midrange(const std::vector<Vec3>& m) {
  Vec3 lo = m.front(), hi = m.front();
  for (const Vec3& x : m) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  return 0.5 * (lo + hi);
}

double rms_distance(const std::vector<Vec3>& m, const Vec3& c) {
  double s = 0.0;
  for (const Vec3& x : m) s += (x - c).squaredNorm();
  return std::sqrt(s / static_cast<double>(m.size()));
}

}  // namespace

DataCentre data_centre(const std::vector<Vec3>& means) {
  DataCentre d;
  if (means.empty()) return d;
  const Vec3 c0 = midrange(means);
  const double s0 = rms_distance(means, c0);
  d.centre = c0;
  d.radius = s0;
  if (!(s0 > 0.0) || !std::isfinite(s0) || means.size() < 4) return d;
  // ‖x‖² + pᵀx + e = 0 on x = (m − c0)/s0: rows a_k = [x, 1] · [p; e] = −‖x‖², solved by its 4×4
  // normal equations. The columns are O(1) after the centring and scaling, so squaring the
  // condition (at most 10³, so 10⁶, below) costs no accuracy a centre needs, at a fraction of the
  // cost of an SVD of the K×4 matrix.
  Eigen::Matrix4d AtA = Eigen::Matrix4d::Zero();
  Eigen::Vector4d Aty = Eigen::Vector4d::Zero();
  for (const Vec3& m : means) {
    const Vec3 x = (m - c0) / s0;
    const Eigen::Vector4d a(x(0), x(1), x(2), 1.0);
    AtA.noalias() += a * a.transpose();
    Aty += -x.squaredNorm() * a;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(AtA);
  const Eigen::Vector4d lam = es.eigenvalues();  // ascending: σ_i² of the K×4 matrix
  // Means in (or near) one plane leave the sphere's centre free along the normal.
  if (!(lam(0) > 1e-6 * lam(3))) return d;
  const Eigen::Vector4d pe = es.eigenvectors() * (es.eigenvectors().transpose() * Aty).cwiseQuotient(lam);
  const Vec3 cx = -0.5 * pe.head<3>();
  const double r2 = cx.squaredNorm() - pe(3);
  if (!(r2 > 0.0) || !cx.allFinite()) return d;
  d.centre = c0 + s0 * cx;
  d.radius = s0 * std::sqrt(r2);
  d.sphere_fit = true;
  return d;
}

std::vector<Vec3> centred_directions(const std::vector<Vec3>& means, const DataCentre& centre) {
  std::vector<Vec3> out;
  out.reserve(means.size());
  for (const Vec3& m : means) {
    const Vec3 d = m - centre.centre;
    const double n = d.norm();
    out.push_back(n > 0.0 ? Vec3(d / n) : Vec3::Zero());
  }
  return out;
}

std::size_t distinct_directions(const std::vector<Vec3>& directions, double min_angle_rad) {
  std::vector<Vec3> reps;
  const double c = std::cos(min_angle_rad);
  for (const Vec3& d : directions) {
    bool seen = false;
    for (const Vec3& r : reps) seen = seen || r.dot(d) > c;
    if (!seen) reps.push_back(d);
  }
  return reps.size();
}

std::size_t distinct_directions(const std::vector<PoseObservation>& poses) {
  std::vector<Vec3> m;
  m.reserve(poses.size());
  for (const auto& p : poses) m.push_back(p.mean_mps2);
  if (m.empty()) return 0;
  return distinct_directions(centred_directions(m, data_centre(m)), units::kDegToRad);
}

Normalisation solver_normalisation(const std::vector<PoseObservation>& poses, double gravity_mps2) {
  Normalisation n;
  std::vector<Vec3> m;
  m.reserve(poses.size());
  for (const auto& p : poses) m.push_back(p.mean_mps2);
  if (m.empty() || !(gravity_mps2 > 0.0)) return n;
  const DataCentre dc = data_centre(m);
  if (!(dc.radius > 0.0) || !std::isfinite(dc.radius) || !dc.centre.allFinite()) return n;
  n.scale = std::exp2(std::round(std::log2(dc.radius / gravity_mps2)));
  const double Q = std::exp2(std::ceil(std::log2(dc.radius)));
  for (int i = 0; i < 3; ++i) n.centre(i) = Q * std::round(dc.centre(i) / Q);
  n.centre = n.centre.array() + 0.0;  // −0 → +0: a zero centre is exactly zero
  return n;
}

CalibInput Normalisation::apply(const CalibInput& in) const {
  if (identity()) return in;
  CalibInput out = in;
  for (auto& p : out.poses) {
    p.mean_mps2 = (p.mean_mps2 - centre) / scale;
    p.sd_mps2 /= scale;
  }
  return out;
}

void Normalisation::restore(Estimate& e) const {
  if (identity()) return;
  const double q = scale;
  // Per parameter: x → a + q x (bias of axis i: a = c_i), x → q x (gains, M entries), x (angles).
  const auto map_block = [&](const std::vector<std::string>& names, Eigen::VectorXd& v, Eigen::MatrixXd* C) {
    Eigen::VectorXd f = Eigen::VectorXd::Ones(v.size());
    for (Eigen::Index j = 0; j < v.size(); ++j) {
      const std::string& nm = names[static_cast<std::size_t>(j)];
      const std::string unit = parameter_unit(nm);
      if (unit == "m/s^2") {
        f(j) = q;
        // Biases b0..b2 and K0_i carry the offset of their axis (the last character).
        const int axis = nm.back() - '0';
        v(j) = (axis >= 0 && axis < 3 ? centre(axis) : 0.0) + q * v(j);
      } else if (unit == "1") {
        f(j) = q;
        v(j) *= q;
      }
    }
    if (C && C->rows() == v.size()) *C = f.asDiagonal() * (*C) * f.asDiagonal();
  };
  map_block(e.names, e.values, &e.covariance);
  if (e.covariance_scaled.rows() == e.values.size()) {
    Eigen::VectorXd f = Eigen::VectorXd::Ones(e.values.size());
    for (Eigen::Index j = 0; j < f.size(); ++j) {
      const std::string unit = parameter_unit(e.names[static_cast<std::size_t>(j)]);
      if (unit == "m/s^2" || unit == "1") f(j) = q;
    }
    e.covariance_scaled = f.asDiagonal() * e.covariance_scaled * f.asDiagonal();
  }
  if (e.intrinsic) map_block(e.intrinsic->names, e.intrinsic->values, &e.intrinsic->covariance);
  if (e.linear) {
    e.linear->M *= q;
    e.linear->b_mps2 = centre + q * e.linear->b_mps2;
  }
  if (e.linear_covariance) *e.linear_covariance *= q * q;
  // The diagnostics are in noise-σ units and the χ² is unitless: unchanged by the map.
  e.residual_rms_mps2 *= q;
}

}  // namespace accelbench::calib
