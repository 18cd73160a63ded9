// The schedule section: which poses, how long each, how the rig moves between them.
#include <cmath>
#include <regex>

#include "accelbench/model/rotation.hpp"
#include "accelbench/study/sys/text.hpp"
#include "sections.hpp"

namespace accelbench::study::sections {

using namespace schema;
namespace {

// Poses a preset expands to, or -1 for an unknown name.
int preset_pose_count(const std::string& preset) {
  if (preset == "flip_1d") return 2;
  if (preset == "planar_4") return 4;
  if (preset == "six_position") return 6;
  if (preset == "dodecahedron_20") return 20;
  if (preset == "icosahedron_12") return 12;
  static const std::regex re("^(tumble|fibonacci|random)_([0-9]{1,6})$");
  std::smatch m;
  if (std::regex_match(preset, m, re)) return std::stoi(m[2].str());
  return -1;
}

sim::PoseSpec read_pose(const LoadContext& ctx, const YAML::Node& node, const std::string& path, json& out) {
  MapReader r(ctx, node, path, out);
  if (!node.IsMap()) r.fail_here("expected a pose: a map with one of up, euler_zyx_deg, quaternion");
  const int forms = int(r.has("up")) + int(r.has("euler_zyx_deg")) + int(r.has("quaternion"));
  r.declare({"up", "euler_zyx_deg", "quaternion", "yaw_deg", "dwell_s"});
  if (forms != 1)
    r.fail_here(forms == 0
                    ? "a pose needs one of up (gravity direction in body axes), euler_zyx_deg or quaternion"
                    : "a pose takes exactly one of up, euler_zyx_deg, quaternion");
  sim::PoseSpec p;
  if (r.has("up")) {
    const Vec3 up = r.vec3("up", Vec3::UnitZ());
    if (std::abs(up.norm() - 1.0) > 0.01)
      r.fail("up", "expected a unit vector (gravity direction in body axes), got norm " + fmt_num(up.norm()));
    p.up_B = up.normalized();
    if (r.has("yaw_deg")) p.yaw_rad = r.number("yaw_deg", 0.0) * units::kDegToRad;
  } else {
    if (r.has("yaw_deg"))
      r.fail("yaw_deg", "yaw_deg only goes with up (euler_zyx_deg and quaternion carry their own yaw)");
    Mat3 R_WB;
    if (r.has("euler_zyx_deg")) {
      const Vec3 e = r.vec3("euler_zyx_deg", Vec3::Zero()) * units::kDegToRad;  // yaw, pitch, roll
      R_WB = model::rotation_from_euler_zyx(e(0), e(1), e(2));
    } else {
      const auto q = r.list("quaternion", 4, Range::any(), "a quaternion [w, x, y, z] (q_WB)");
      Quat qq(q[0], q[1], q[2], q[3]);
      if (std::abs(qq.norm() - 1.0) > 0.01)
        r.fail("quaternion", "expected a unit quaternion, got norm " + fmt_num(qq.norm()));
      out["quaternion"] = q;
      R_WB = qq.normalized().toRotationMatrix();
    }
    p.up_B = R_WB.transpose() * Vec3::UnitZ();
    p.yaw_rad = std::atan2(R_WB(1, 0), R_WB(0, 0));
  }
  if (r.has("dwell_s")) p.dwell_s = r.number("dwell_s", 0.0, Range::positive());
  r.finish();
  return p;
}

}  // namespace

void read_schedule(const LoadContext& ctx, const YAML::Node& node, json& out, sim::ScheduleSpec& s) {
  if (!node.IsDefined() || node.IsNull())
    throw Error(ctx.file + ": missing required key 'schedule' (a map with preset: NAME or poses: [...])");
  MapReader r(ctx, node, "schedule", out);
  const bool has_preset = r.has("preset"), has_poses = r.has("poses");
  if (has_preset && has_poses) r.fail("poses", "give either preset or poses, not both");
  if (!has_preset && !has_poses)
    r.fail_here("missing required key: preset (e.g. dodecahedron_20) or poses (an explicit list)");
  int n_poses = 0;
  if (has_preset) {
    s.preset = r.string("preset", "");
    n_poses = preset_pose_count(s.preset);
    if (n_poses < 0) {
      const std::vector<std::string> names = {"flip_1d",        "planar_4", "six_position", "dodecahedron_20",
                                              "icosahedron_12", "tumble_N", "fibonacci_N",  "random_N"};
      const std::string near = nearest_key(s.preset, names);
      r.fail("preset", "unknown preset '" + s.preset +
                           "': expected one of flip_1d, planar_4, six_position, dodecahedron_20, "
                           "icosahedron_12, tumble_N, fibonacci_N, random_N (N a count)" +
                           (near.empty() ? "" : "; did you mean '" + near + "'?"));
    }
    if (n_poses < 1) r.fail("preset", "a preset needs at least 1 pose");
  } else {
    const YAML::Node poses = r.node("poses");
    if (!poses.IsSequence() || poses.size() == 0)
      r.fail("poses", "expected a non-empty list of poses, got " + scalar_text(poses));
    json& jp = r.out()["poses"] = json::array();
    for (std::size_t i = 0; i < poses.size(); ++i) {
      jp.push_back(json::object());
      s.poses.push_back(read_pose(ctx, poses[i], "schedule.poses[" + std::to_string(i) + "]", jp.back()));
    }
    n_poses = static_cast<int>(poses.size());
  }
  s.dwell_s = r.number("dwell_s", 5.0, Range::positive());
  s.transition_s = r.number("transition_s", 2.0, Range::positive());
  s.profile = r.string("profile", "minimum_jerk", {"minimum_jerk", "linear"});
  s.initial_rest_s = r.number("initial_rest_s", 2.0, Range::nonneg());
  s.positioning_error_deg_rms =
      r.number("positioning_error_deg", 0.0, Range::closed(0.0, 10.0));  // as sim::plan
  {
    const Vec3 ax = r.vec3("tumble_axis", Vec3::UnitY());
    if (ax.norm() < 1e-9) r.fail("tumble_axis", "expected a non-zero axis");
    s.tumble_axis_B = ax.normalized();
  }
  if (r.has("spins")) {
    const YAML::Node spins = r.node("spins");
    if (!spins.IsSequence()) r.fail("spins", "expected a list of spin segments, got " + scalar_text(spins));
    json& js = r.out()["spins"] = json::array();
    for (std::size_t i = 0; i < spins.size(); ++i) {
      js.push_back(json::object());
      MapReader sp(ctx, spins[i], "schedule.spins[" + std::to_string(i) + "]", js.back());
      sim::SpinSegment seg;
      if (!sp.has("after_pose"))
        sp.fail_here("missing required key 'after_pose' (index of the pose the spin follows)");
      seg.after_pose = static_cast<std::size_t>(sp.integer("after_pose", 0, 0, n_poses - 1));
      const Vec3 ax = sp.vec3("axis", Vec3::UnitZ());
      if (ax.norm() < 1e-9) sp.fail("axis", "expected a non-zero axis");
      seg.axis_B = ax.normalized();
      if (!sp.has("rate_dps")) sp.fail_here("missing required key 'rate_dps'");
      seg.rate_radps = sp.number("rate_dps", 0.0, Range::any()) * units::kDegToRad;
      if (!sp.has("duration_s")) sp.fail_here("missing required key 'duration_s'");
      seg.duration_s = sp.number("duration_s", 0.0, Range::positive());
      seg.ramp_s = sp.number("ramp_s", 0.5, Range::positive());  // as sim::plan
      sp.finish();
      s.spins.push_back(seg);
    }
  } else {
    r.out()["spins"] = json::array();
  }
  r.finish();
  // the poses must expand (preset parameters, unit directions): fail here, at load time
  try {
    (void)sim::expand_poses(s, 1);
  } catch (const Error& e) {
    ctx.fail(has_preset ? "schedule.preset" : "schedule.poses", has_preset ? node["preset"] : node["poses"],
             e.what());
  }
}

}  // namespace accelbench::study::sections
