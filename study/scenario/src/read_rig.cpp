// The rig and mounting sections: the test rig, and how the sensor sits on it.
#include "accelbench/model/rotation.hpp"
#include "sections.hpp"

namespace accelbench::study::sections {

using namespace schema;

void read_rig(const LoadContext& ctx, const YAML::Node& node, json& out, sim::RigConfig& rig) {
  MapReader r(ctx, node, "rig", out);
  rig.type = r.string("type", "gimbal", {"gimbal", "free"});
  rig.physics_rate_hz = r.number("physics_rate_hz", 1000.0, Range::closed(10.0, 1e6));
  {
    MapReader c(ctx, r.node("controller"), "rig.controller", out["controller"]);
    rig.controller.bandwidth_hz = c.number("bandwidth_hz", 5.0, Range::positive());
    rig.controller.damping_ratio = c.number("damping_ratio", 1.0, Range::positive());
    rig.controller.torque_limit_Nm = c.number("torque_limit_nm", 50.0, Range::positive());
    rig.controller.friction_Nm = c.number("friction_nm", 0.0, Range::nonneg());
    rig.controller.integral = c.boolean("integral", true);
    rig.controller.gravity_feedforward = c.boolean("gravity_feedforward", true);
    if (rig.controller.bandwidth_hz >= rig.physics_rate_hz / 10.0)
      c.fail("bandwidth_hz", "controller bandwidth " + fmt_num(rig.controller.bandwidth_hz) +
                                 " Hz must be below a tenth of rig.physics_rate_hz (" +
                                 fmt_num(rig.physics_rate_hz) + " Hz) for a stable discrete controller");
    c.finish();
  }
  {
    MapReader p(ctx, r.node("payload"), "rig.payload", out["payload"]);
    rig.payload.mass_kg = p.number("mass_kg", 1.0, Range::positive());
    rig.payload.inertia_kgm2 = p.per_axis("inertia_kgm2", 0.01, Range::positive());
    rig.payload.com_offset_B_m = p.vec3("com_offset_m", Vec3::Zero());
    p.finish();
  }
  r.finish();
}

void read_mounting(const LoadContext& ctx, const YAML::Node& node, json& out, sim::RigConfig& rig,
                   model::Deterministic& det) {
  MapReader r(ctx, node, "mounting", out);
  rig.lever_arm_B_m = r.vec3("lever_arm_m", Vec3::Zero());
  const bool rv = r.has("rotvec_deg"), rpy = r.has("rpy_deg");
  if (rv && rpy) r.fail("rpy_deg", "give the mounting rotation once: rotvec_deg or rpy_deg, not both");
  if (rpy) {
    const Vec3 a = r.vec3("rpy_deg", Vec3::Zero()) * units::kDegToRad;
    // C_SB = Rz(yaw) Ry(pitch) Rx(roll), rpy_deg = [roll, pitch, yaw]
    det.C_SB_rotvec_rad = model::rotvec_from_rotation(model::rotation_from_euler_zyx(a(2), a(1), a(0)));
  } else {
    det.C_SB_rotvec_rad = r.vec3("rotvec_deg", Vec3::Zero()) * units::kDegToRad;
  }
  r.finish();
}

}  // namespace accelbench::study::sections
