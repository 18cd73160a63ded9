// The uniform entry point: method registry, association of intervals to nominal poses.
#include "accelbench/calib/calibrate.hpp"

#include <algorithm>
#include <cmath>

#include "accelbench/calib/noise.hpp"
#include "common.hpp"

namespace accelbench::calib {

const std::vector<std::string>& method_names() {
  static const std::vector<std::string> names = {"two_point",        "planar_four",     "known_pose",
                                                 "orientation_free", "ieee1293_tumble", "pose_refine"};
  return names;
}

const std::vector<std::string>& extended_method_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = method_names();
    n.push_back("orientation_free_gain");
    n.push_back("orientation_free_ladder");
    n.push_back("noise");
    n.push_back("spin_lever_arm");
    n.push_back("spin_size_effect");
    n.push_back("known_pose_thermal");
    n.push_back("known_pose_gls");
    n.push_back("orientation_free_gls");
    return n;
  }();
  return names;
}

bool needs_known_poses(const std::string& method) {
  return method.rfind("orientation_free", 0) != 0 && method != "noise";
}

namespace {

bool all_up(const CalibInput& in) {
  return !in.poses.empty() && std::all_of(in.poses.begin(), in.poses.end(),
                                          [](const PoseObservation& p) { return p.up_B.has_value(); });
}

bool has_pose(const CalibInput& in, const Vec3& e) {
  for (const auto& p : in.poses)
    if (p.up_B && p.up_B->dot(e) >= std::cos(in.direction_tolerance_rad)) return true;
  return false;
}

}  // namespace

bool supports(const std::string& method, const CalibInput& in) {
  if (method == "two_point") {
    if (!all_up(in)) return in.poses.size() == 2;
    for (int a = 0; a < 3; ++a)
      if ((in.axis < 0 || in.axis == a) && has_pose(in, Vec3::Unit(a)) && has_pose(in, -Vec3::Unit(a)))
        return true;
    return false;
  }
  if (method == "planar_four") {
    if (!all_up(in)) return false;
    int full = 0;
    for (int a = 0; a < 3; ++a) full += has_pose(in, Vec3::Unit(a)) && has_pose(in, -Vec3::Unit(a));
    return full >= 2;
  }
  if (method == "known_pose") return all_up(in) && in.poses.size() >= 4;
  if (method == "known_pose_gls") return all_up(in) && in.poses.size() >= 4 && in.mean_covariance.has_value();
  if (method == "orientation_free_gls") return in.poses.size() >= 10 && in.mean_covariance.has_value();
  if (method == "known_pose_thermal")
    return all_up(in) && in.poses.size() >= 6 &&
           std::all_of(in.poses.begin(), in.poses.end(),
                       [](const PoseObservation& p) { return p.temperature_c.has_value(); });
  if (method == "pose_refine") return all_up(in) && in.poses.size() >= 4 && in.pose_sd_rad > 0.0;
  if (method == "orientation_free") return in.poses.size() >= 9;
  if (method == "orientation_free_gain" || method == "orientation_free_ladder") return in.poses.size() >= 6;
  if (method == "noise") return in.noise_statistics != nullptr;
  if (method == "spin_lever_arm" || method == "spin_size_effect")
    return all_up(in) && in.poses.size() >= 4 && !in.spins.empty();
  if (method == "ieee1293_tumble") {
    if (!all_up(in) || in.poses.size() < 3) return false;
    for (int a = 0; a < 3; ++a) {
      bool all = true;
      for (const auto& p : in.poses)
        all = all && std::abs(p.up_B->dot(Vec3::Unit(a))) <= std::sin(in.direction_tolerance_rad);
      if (all) return true;
    }
    return false;
  }
  return false;
}

Estimate estimate(const std::string& method, const CalibInput& in) {
  if (method == "two_point") return two_point(in);
  if (method == "planar_four") return planar_four(in);
  if (method == "known_pose") return known_pose(in);
  if (method == "orientation_free") return orientation_free(in);
  if (method == "ieee1293_tumble") return ieee1293_tumble(in);
  if (method == "pose_refine") return pose_refine(in);
  if (method == "orientation_free_gain") return orientation_free_gain(in);
  if (method == "orientation_free_ladder") return orientation_free_ladder(in).selected;
  if (method == "noise") {
    if (!in.noise_statistics)
      throw Error("noise: needs the readings of the static intervals (a time series), not a table of means");
    Estimate e = noise_estimate(*in.noise_statistics);
    if (in.noise_terms.any()) add_noise_scaling(e, *in.noise_statistics, in, in.noise_terms);
    e.intervals = in.intervals;
    return e;
  }
  if (method == "spin_lever_arm") return spin_lever_arm(in);
  if (method == "spin_size_effect") return spin_size_effect(in);
  if (method == "known_pose_thermal") return known_pose_thermal(in);
  if (method == "known_pose_gls") return known_pose_gls(in);
  if (method == "orientation_free_gls") return orientation_free_gls(in);
  throw Error("unknown calibration method '" + method + "'; known: " + detail::join(extended_method_names()));
}

Association associate(const std::vector<StaticInterval>& intervals,
                      const std::vector<NominalWindow>& windows) {
  Association a;
  a.pose_of_interval.assign(intervals.size(), -1);
  a.interval_of_pose.assign(windows.size(), -1);
  const bool timed =
      !windows.empty() && std::all_of(windows.begin(), windows.end(),
                                      [](const NominalWindow& w) { return w.end_ns > w.start_ns; });
  if (timed) {
    std::vector<std::int64_t> best(windows.size(), 0);
    for (std::size_t i = 0; i < intervals.size(); ++i) {
      std::int64_t best_overlap = 0;
      int best_pose = -1;
      for (std::size_t p = 0; p < windows.size(); ++p) {
        const std::int64_t ov = std::min(intervals[i].end_ns, windows[p].end_ns) -
                                std::max(intervals[i].start_ns, windows[p].start_ns);
        if (ov > best_overlap) {
          best_overlap = ov;
          best_pose = static_cast<int>(p);
        }
      }
      if (best_pose < 0) continue;
      const auto p = static_cast<std::size_t>(best_pose);
      if (a.interval_of_pose[p] < 0 || best_overlap > best[p]) {
        if (a.interval_of_pose[p] >= 0)
          a.pose_of_interval[static_cast<std::size_t>(a.interval_of_pose[p])] = -1;
        a.interval_of_pose[p] = static_cast<int>(i);
        a.pose_of_interval[i] = best_pose;
        best[p] = best_overlap;
      }
    }
  } else {
    for (std::size_t i = 0; i < std::min(intervals.size(), windows.size()); ++i) {
      a.pose_of_interval[i] = static_cast<int>(i);
      a.interval_of_pose[i] = static_cast<int>(i);
    }
  }
  for (std::size_t p = 0; p < windows.size(); ++p)
    if (a.interval_of_pose[p] < 0) a.unmatched_poses.push_back(p);
  for (std::size_t i = 0; i < intervals.size(); ++i)
    if (a.pose_of_interval[i] < 0) a.unmatched_intervals.push_back(i);
  return a;
}

namespace {
PoseObservation from_interval(const StaticInterval& s) {
  PoseObservation p;
  p.mean_mps2 = s.mean_mps2;
  p.sd_mps2 = s.sd_mps2;
  p.samples = static_cast<double>(s.samples);
  p.t_ns = s.start_ns + (s.end_ns - s.start_ns) / 2;
  if (std::isfinite(s.temperature_c)) p.temperature_c = s.temperature_c;
  return p;
}
}  // namespace

std::vector<PoseObservation> observations(const std::vector<StaticInterval>& intervals,
                                          const Association& association,
                                          const std::vector<NominalWindow>& windows) {
  std::vector<PoseObservation> out;
  for (std::size_t p = 0; p < windows.size() && p < association.interval_of_pose.size(); ++p) {
    const int i = association.interval_of_pose[p];
    if (i < 0) continue;
    PoseObservation o = from_interval(intervals[static_cast<std::size_t>(i)]);
    o.up_B = windows[p].up_B.normalized();
    out.push_back(o);
  }
  return out;
}

std::vector<PoseObservation> observations(const std::vector<StaticInterval>& intervals) {
  std::vector<PoseObservation> out;
  out.reserve(intervals.size());
  for (const auto& s : intervals) out.push_back(from_interval(s));
  return out;
}

}  // namespace accelbench::calib
