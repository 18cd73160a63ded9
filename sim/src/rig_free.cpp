// free: a btRigidBody on a ball joint (btPoint2PointConstraint) at its rotation point, under PID
// attitude control in world axes:
//   e = log(q_ref q⁻¹) (rotation vector), ė = ω_ref − ω,
//   τ = I_P,W (α_ref + kd ė + kp e + ki ∫e) + ω × (I_P,W ω) + τ_gravity − friction,
// I_P,W the inertia about the rotation point in world axes. |τ| is clamped at the torque limit
// (the integrator stops while clamped). Joint friction is Coulomb, regularised below 1 mrad/s
// (Bullet's ball joint has none of its own).
#include <btBulletDynamicsCommon.h>

#include <cmath>

#include "bullet_convert.hpp"
#include "rigs.hpp"

namespace accelbench::sim::detail {
namespace {

constexpr double kFrictionRegularisation_radps = 1e-3;

// Rotation vector of a unit quaternion, angle in [0, π].
Vec3 log_map(Quat q) {
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const double vn = q.vec().norm();
  if (vn < 1e-12) return 2.0 * q.vec();
  return (2.0 * std::atan2(vn, q.w()) / vn) * q.vec();
}

class FreeRig final : public RigDriver {
 public:
  FreeRig(const RigConfig& rig, const Plan& plan)
      : collision_config_(pool_info()),
        dispatcher_(&collision_config_),
        world_(&dispatcher_, &broadphase_, &solver_, &collision_config_),
        shape_(0.01),
        cfg_(rig),
        dt_(plan.dt_s),
        gains_(gains_of(rig.controller)),
        I_P_B_(inertia_about_pivot_B(rig.payload)) {
    world_.setGravity(btVector3(0, 0, -rig.gravity_mps2));
    const Quat& q0 = plan.home_q;
    const Vec3 com_W = q0 * rig.payload.com_offset_B_m;  // rotation point at the world origin
    btTransform start(btQuaternion(q0.x(), q0.y(), q0.z(), q0.w()), bt(com_W));
    btRigidBody::btRigidBodyConstructionInfo info(rig.payload.mass_kg, nullptr, &shape_,
                                                  bt(rig.payload.inertia_kgm2));
    info.m_startWorldTransform = start;
    info.m_linearDamping = 0.0;
    info.m_angularDamping = 0.0;
    info.m_friction = 0.0;
    body_ = std::make_unique<btRigidBody>(info);
    body_->setSleepingThresholds(0.0, 0.0);
    body_->setActivationState(DISABLE_DEACTIVATION);
    world_.addRigidBody(body_.get());
    joint_ = std::make_unique<btPoint2PointConstraint>(*body_, bt(-rig.payload.com_offset_B_m));
    world_.addConstraint(joint_.get(), true);
  }

  ~FreeRig() override {
    world_.removeConstraint(joint_.get());
    world_.removeRigidBody(body_.get());
  }

  RigState state() const override {
    const btTransform& T = body_->getWorldTransform();
    RigState s;
    const btMatrix3x3& Rb = T.getBasis();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) s.R_WB(r, c) = Rb[r][c];
    s.omega_W = eig(body_->getAngularVelocity());
    const Vec3 r_from_com_W = s.R_WB * (cfg_.lever_arm_B_m - cfg_.payload.com_offset_B_m);
    s.v_S_W = eig(body_->getVelocityInLocalPoint(bt(r_from_com_W)));
    return s;
  }

  double control_and_step(const Reference& ref) override {
    const btQuaternion qb = body_->getWorldTransform().getRotation();
    const Quat q(qb.w(), qb.x(), qb.y(), qb.z());
    const Mat3 R = q.toRotationMatrix();
    const Vec3 omega = eig(body_->getAngularVelocity());
    const Vec3 e = log_map(ref.q_WB * q.conjugate());
    const Mat3 I_W = R * I_P_B_ * R.transpose();
    const Vec3 v = ref.alpha_W + gains_.kd * (ref.omega_W - omega) + gains_.kp * e + gains_.ki * integral_;
    Vec3 tau = I_W * v + omega.cross(I_W * omega);
    if (cfg_.controller.gravity_feedforward) {
      const Vec3 c_W = R * cfg_.payload.com_offset_B_m;
      tau += c_W.cross(Vec3(0, 0, cfg_.payload.mass_kg * cfg_.gravity_mps2));
    }
    if (cfg_.controller.friction_Nm > 0.0)
      tau -= cfg_.controller.friction_Nm * omega / std::max(omega.norm(), kFrictionRegularisation_radps);
    const double limit = cfg_.controller.torque_limit_Nm;
    const bool saturated = tau.norm() > limit;
    if (saturated) tau *= limit / tau.norm();
    if (cfg_.controller.integral && !saturated) integral_ += e * dt_;
    body_->applyTorque(bt(tau));
    world_.stepSimulation(dt_, 0, dt_);
    return e.norm();
  }

  void hold() override {
    body_->setLinearVelocity(btVector3(0, 0, 0));
    body_->setAngularVelocity(btVector3(0, 0, 0));
  }

 private:
  btDefaultCollisionConfiguration collision_config_;
  btCollisionDispatcher dispatcher_;
  btDbvtBroadphase broadphase_;
  btSequentialImpulseConstraintSolver solver_;
  btDiscreteDynamicsWorld world_;
  btSphereShape shape_;
  std::unique_ptr<btRigidBody> body_;
  std::unique_ptr<btPoint2PointConstraint> joint_;
  const RigConfig& cfg_;
  double dt_;
  Gains gains_;
  Mat3 I_P_B_;
  Vec3 integral_ = Vec3::Zero();
};

}  // namespace

std::unique_ptr<RigDriver> make_free(const RigConfig& rig, const Plan& plan) {
  return std::make_unique<FreeRig>(rig, plan);
}

}  // namespace accelbench::sim::detail
