#include "accelbench/calib/faces.hpp"

#include <algorithm>
#include <cmath>

#include "accelbench/calib/normalisation.hpp"
#include "common.hpp"

namespace accelbench::calib {

using detail::fmt;

std::vector<Vec3> six_faces() {
  return {Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitY(), Vec3::UnitZ(), -Vec3::UnitZ()};
}

std::string face_name(const Vec3& u) {
  for (int a = 0; a < 3; ++a)
    for (int s : {1, -1})
      if ((u - s * Vec3::Unit(a)).norm() < 1e-9) return std::string(s > 0 ? "+" : "-") + "xyz"[a];
  return fmt(u);
}

FaceAssignment assign_faces(const std::vector<PoseObservation>& poses, const FaceOptions& opt) {
  const std::string fn = "assign_faces";
  if (poses.empty()) throw Error(fn + ": no intervals");
  if (opt.faces.empty()) throw Error(fn + ": no nominal faces given");
  for (const Vec3& f : opt.faces)
    if (!f.allFinite() || std::abs(f.norm() - 1.0) > 1e-6)
      throw Error(fn + ": face " + fmt(f) + " is not a unit vector");
  if (!(opt.max_angle_rad > 0.0))
    throw Error(fn + ": max_angle_rad = " + fmt(opt.max_angle_rad) + ", expected > 0");
  const std::size_t K = poses.size(), F = opt.faces.size();
  std::vector<Vec3> m;
  for (std::size_t k = 0; k < K; ++k) {
    if (!poses[k].mean_mps2.allFinite())
      throw Error(fn + ": interval " + std::to_string(k) + " has a non-finite mean");
    m.push_back(poses[k].mean_mps2);
  }
  const DataCentre dc = data_centre(m);
  if (!(dc.radius > 0.0)) throw Error(fn + ": every interval has the same mean: no faces to tell apart");
  Vec3 c = dc.centre, s = Vec3::Constant(dc.radius);
  std::vector<int> face(K, -1), prev;
  std::vector<double> angle(K, 0.0);
  for (int it = 0; it < 20 && face != prev; ++it) {
    prev = face;
    for (std::size_t k = 0; k < K; ++k) {
      const Vec3 x = (m[k] - c).cwiseQuotient(s);
      const Vec3 d = x.norm() > 0.0 ? Vec3(x.normalized()) : Vec3::Zero();
      double best = -2.0;
      for (std::size_t j = 0; j < F; ++j)
        if (d.dot(opt.faces[j]) > best) {
          best = d.dot(opt.faces[j]);
          face[k] = static_cast<int>(j);
        }
      angle[k] = std::acos(std::clamp(best, -1.0, 1.0));
    }
    // Refit c_i, s_i per axis from the intervals near a face: m_i = c_i + s_i f_i.
    for (int i = 0; i < 3; ++i) {
      double n = 0, sf = 0, sff = 0, sm = 0, sfm = 0;
      for (std::size_t k = 0; k < K; ++k) {
        if (angle[k] > opt.max_angle_rad) continue;
        const double f = opt.faces[static_cast<std::size_t>(face[k])](i);
        n += 1;
        sf += f;
        sff += f * f;
        sm += m[k](i);
        sfm += f * m[k](i);
      }
      if (n < 1) continue;
      const double det = n * sff - sf * sf;
      if (det > 1e-9 * n * n) {
        const double si = (n * sfm - sf * sm) / det;
        if (si > 0.0) {
          s(i) = si;
          c(i) = (sm - si * sf) / n;
        }
      } else if (sff < 1e-12 * n) {
        c(i) = sm / n;  // no face varies this axis: its reading is the zero-g one
      }
    }
  }
  FaceAssignment a;
  a.centre = c;
  a.scale = s;
  a.angle_rad = angle;
  a.count.assign(F, 0);
  for (std::size_t k = 0; k < K; ++k) {
    if (angle[k] > opt.max_angle_rad) {
      const std::string where = "interval " + std::to_string(k) + " (mean " + fmt(m[k]) + ") is " +
                                fmt(angle[k] * units::kRadToDeg) + " deg from the nearest face (" +
                                face_name(opt.faces[static_cast<std::size_t>(face[k])]) + "), beyond " +
                                fmt(opt.max_angle_rad * units::kRadToDeg) + " deg";
      if (!opt.drop_far)
        throw Error(
            fn + ": " + where +
            ": not a face pose (an edge or corner, or a disturbed pose?); set drop_far to leave it out");
      a.face_of_interval.push_back(-1);
      a.unassigned.push_back(k);
      continue;
    }
    a.face_of_interval.push_back(face[k]);
    ++a.count[static_cast<std::size_t>(face[k])];
    PoseObservation p = poses[k];
    p.up_B = opt.faces[static_cast<std::size_t>(face[k])];
    a.poses.push_back(p);
    a.interval_of_pose.push_back(k);
  }
  std::size_t used = 0;
  std::string counts;
  for (std::size_t j = 0; j < F; ++j) {
    if (a.count[j] == 0)
      a.missing.push_back(face_name(opt.faces[j]));
    else
      ++used;
    counts += (j ? ", " : "") + face_name(opt.faces[j]) + " " + std::to_string(a.count[j]);
  }
  a.summary = std::to_string(a.poses.size()) + " intervals on " + std::to_string(used) + " faces: " + counts;
  if (!a.unassigned.empty())
    a.summary += "; " + std::to_string(a.unassigned.size()) + " left out (far from every face)";
  return a;
}

FaceAssignment assign_faces(const std::vector<StaticInterval>& intervals, const FaceOptions& options) {
  return assign_faces(observations(intervals), options);
}

std::vector<PoseObservation> merge_repeats(const FaceAssignment& a) {
  std::vector<PoseObservation> out;
  const std::size_t F = a.count.size();
  for (std::size_t j = 0; j < F; ++j) {
    double n = 0.0;
    Vec3 sum = Vec3::Zero();
    PoseObservation merged;
    for (std::size_t q = 0; q < a.poses.size(); ++q) {
      if (a.face_of_interval[a.interval_of_pose[q]] != static_cast<int>(j)) continue;
      const PoseObservation& p = a.poses[q];
      const double w = p.samples > 0.0 ? p.samples : 1.0;
      n += w;
      sum += w * p.mean_mps2;
      merged.up_B = p.up_B;
    }
    if (n == 0.0) continue;
    merged.mean_mps2 = sum / n;
    Vec3 ss = Vec3::Zero();
    bool sd_known = true;
    double total = 0.0;
    for (std::size_t q = 0; q < a.poses.size(); ++q) {
      if (a.face_of_interval[a.interval_of_pose[q]] != static_cast<int>(j)) continue;
      const PoseObservation& p = a.poses[q];
      sd_known = sd_known && p.samples > 0.0;
      const double w = p.samples > 0.0 ? p.samples : 1.0;
      ss += w * (p.sd_mps2.cwiseAbs2() + (p.mean_mps2 - merged.mean_mps2).cwiseAbs2());
      total += p.samples;
    }
    merged.samples = sd_known ? total : 0.0;
    merged.sd_mps2 = sd_known ? Vec3((ss / n).cwiseSqrt()) : Vec3::Zero();
    out.push_back(merged);
  }
  return out;
}

}  // namespace accelbench::calib
