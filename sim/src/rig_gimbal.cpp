// gimbal: a two-axis rotation table as a btMultiBody on a fixed base.
//   link 0 (outer ring) turns about world y (joint 0, "pitch"),
//   link 1 (payload, the body B) turns about the ring's x axis (joint 1, "roll"),
// both axes through the rotation point (the world origin), so R_WB = Ry(q0) · Rx(q1).
// Each joint is driven by computed-torque PID: τ = M(q)(q̈_ref + kd ė + kp e + ki ∫e) + τ_gravity,
// with M(q) the 2×2 joint-space inertia (Coriolis terms left to the feedback), clamped at the
// torque limit (the integrator stops while clamped). Coulomb joint friction is a Bullet joint
// motor with target velocity 0 and impulse bound friction·dt.
//
// Stepping: with no joint constraint in the world (friction 0) a world step reduces, for this
// body, to Bullet's own multibody sequence (link gravity forces → articulated-body accelerations
// and velocities → positions → clear forces); the rig calls that sequence directly, which gives
// bit-identical states (tested) at half the cost of the empty collision and solver passes.
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletDynamicsCommon.h>

#include <cmath>

#include "bullet_convert.hpp"
#include "rigs.hpp"

namespace accelbench::sim::detail {
namespace {

class GimbalRig final : public RigDriver {
 public:
  GimbalRig(const RigConfig& rig, const Plan& plan, bool use_world)
      : collision_config_(pool_info()),
        dispatcher_(&collision_config_),
        world_(&dispatcher_, &broadphase_, &solver_, &collision_config_),
        cfg_(rig),
        dt_(plan.dt_s),
        gains_(gains_of(rig.controller)),
        I_P_B_(inertia_about_pivot_B(rig.payload)) {
    world_.setGravity(btVector3(0, 0, -rig.gravity_mps2));
    mb_ = std::make_unique<btMultiBody>(2, 0.0, btVector3(0, 0, 0), /*fixedBase=*/true, /*canSleep=*/false);
    mb_->setBaseWorldTransform(btTransform::getIdentity());
    const btQuaternion none = btQuaternion::getIdentity();
    mb_->setupRevolute(0, rig.gimbal_frame.mass_kg, bt(rig.gimbal_frame.inertia_kgm2), -1, none,
                       btVector3(0, 1, 0), btVector3(0, 0, 0), btVector3(0, 0, 0), true);
    mb_->setupRevolute(1, rig.payload.mass_kg, bt(rig.payload.inertia_kgm2), 0, none, btVector3(1, 0, 0),
                       btVector3(0, 0, 0), bt(rig.payload.com_offset_B_m), true);
    mb_->finalizeMultiDof();
    // Bullet's defaults damp and clamp motion for games; the bench wants the plain dynamics.
    mb_->setLinearDamping(0.0);
    mb_->setAngularDamping(0.0);
    mb_->setMaxCoordinateVelocity(1e3);
    mb_->setCanSleep(false);
    mb_->setHasSelfCollision(false);
    mb_->setJointPos(0, plan.home_joints[0]);
    mb_->setJointPos(1, plan.home_joints[1]);
    mb_->setJointVel(0, 0.0);
    mb_->setJointVel(1, 0.0);
    world_.addMultiBody(mb_.get());
    direct_ = !use_world && rig.controller.friction_Nm == 0.0;
    if (rig.controller.friction_Nm > 0.0) {
      // The world solves a multibody constraint only inside a simulation island, and islands
      // are made of collision objects: each link gets a small collider that collides with nothing.
      for (int j = 0; j < 2; ++j) {
        colliders_[j] = std::make_unique<btMultiBodyLinkCollider>(mb_.get(), j);
        colliders_[j]->setCollisionShape(&link_shape_);
        world_.addCollisionObject(colliders_[j].get(), btBroadphaseProxy::DefaultFilter, 0);
        mb_->getLink(j).m_collider = colliders_[j].get();
      }
      btAlignedObjectArray<btQuaternion> w2l;
      btAlignedObjectArray<btVector3> origin;
      mb_->updateCollisionObjectWorldTransforms(w2l, origin);
      for (int j = 0; j < 2; ++j) {
        friction_[j] =
            std::make_unique<btMultiBodyJointMotor>(mb_.get(), j, 0.0, rig.controller.friction_Nm * dt_);
        world_.addMultiBodyConstraint(friction_[j].get());
      }
    }
  }

  ~GimbalRig() override {
    for (auto& f : friction_)
      if (f) world_.removeMultiBodyConstraint(f.get());
    for (auto& c : colliders_)
      if (c) world_.removeCollisionObject(c.get());
    world_.removeMultiBody(mb_.get());
  }

  RigState state() const override {
    const btMatrix3x3 Rb = mb_->localFrameToWorld(1, btMatrix3x3::getIdentity());
    RigState s;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) s.R_WB(r, c) = Rb[r][c];
    btVector3 omega[3], vel[3];  // base, link 0, link 1; each in its own link frame
    mb_->compTreeLinkVelocities(omega, vel);
    const Vec3 omega_B = eig(omega[2]);
    const Vec3 v_com_B = eig(vel[2]);
    const Vec3 r_from_com_B = cfg_.lever_arm_B_m - cfg_.payload.com_offset_B_m;
    s.omega_W = s.R_WB * omega_B;
    s.v_S_W = s.R_WB * (v_com_B + omega_B.cross(r_from_com_B));
    return s;
  }

  double control_and_step(const Reference& ref) override {
    const double q[2] = {mb_->getJointPos(0), mb_->getJointPos(1)};
    const double qd[2] = {mb_->getJointVel(0), mb_->getJointVel(1)};
    const double c0 = std::cos(q[0]), s0 = std::sin(q[0]), c1 = std::cos(q[1]), s1 = std::sin(q[1]);
    Mat3 R;  // Ry(q0) Rx(q1): the controller's model of the table
    R << c0, s0 * s1, s0 * c1, 0, c1, -s1, -s0, c0 * s1, c0 * c1;
    const Vec3 a0 = Vec3::UnitY(), a1 = R.col(0);
    const Mat3 I_W = R * I_P_B_ * R.transpose();
    const double M00 = cfg_.gimbal_frame.inertia_kgm2.y() + a0.dot(I_W * a0);
    const double M01 = a0.dot(I_W * a1);
    const double M11 = a1.dot(I_W * a1);
    double v[2], e[2];
    for (int j = 0; j < 2; ++j) {
      e[j] = ref.q[j] - q[j];
      v[j] = ref.qdd[j] + gains_.kd * (ref.qd[j] - qd[j]) + gains_.kp * e[j] + gains_.ki * integral_[j];
    }
    double tau[2] = {M00 * v[0] + M01 * v[1], M01 * v[0] + M11 * v[1]};
    if (cfg_.controller.gravity_feedforward) {
      const Vec3 c_W = R * cfg_.payload.com_offset_B_m;
      const Vec3 hold_W = c_W.cross(Vec3(0, 0, cfg_.payload.mass_kg * cfg_.gravity_mps2));
      tau[0] += a0.dot(hold_W);
      tau[1] += a1.dot(hold_W);
    }
    const double limit = cfg_.controller.torque_limit_Nm;
    for (int j = 0; j < 2; ++j) {
      const bool saturated = std::abs(tau[j]) > limit;
      if (saturated) tau[j] = std::copysign(limit, tau[j]);
      if (cfg_.controller.integral && !saturated) integral_[j] += e[j] * dt_;
      mb_->addJointTorque(j, tau[j]);
    }
    if (direct_) {
      const btVector3 g = world_.getGravity();
      mb_->addLinkForce(0, g * mb_->getLinkMass(0));
      mb_->addLinkForce(1, g * mb_->getLinkMass(1));
      mb_->computeAccelerationsArticulatedBodyAlgorithmMultiDof(dt_, scratch_r_, scratch_v_, scratch_m_,
                                                                false, false, false);
      mb_->stepPositionsMultiDof(dt_);
      mb_->clearForcesAndTorques();
    } else {
      world_.stepSimulation(dt_, 0, dt_);
    }
    return std::max(std::abs(e[0]), std::abs(e[1]));
  }

  void hold() override {
    mb_->setJointVel(0, 0.0);
    mb_->setJointVel(1, 0.0);
  }

 private:
  btDefaultCollisionConfiguration collision_config_;
  btCollisionDispatcher dispatcher_;
  btDbvtBroadphase broadphase_;
  btMultiBodyConstraintSolver solver_;
  btMultiBodyDynamicsWorld world_;
  std::unique_ptr<btMultiBody> mb_;
  btSphereShape link_shape_{0.01};
  std::unique_ptr<btMultiBodyLinkCollider> colliders_[2];
  std::unique_ptr<btMultiBodyJointMotor> friction_[2];
  const RigConfig& cfg_;
  double dt_;
  Gains gains_;
  Mat3 I_P_B_;
  double integral_[2] = {0.0, 0.0};
  bool direct_ = false;
  btAlignedObjectArray<btScalar> scratch_r_;
  btAlignedObjectArray<btVector3> scratch_v_;
  btAlignedObjectArray<btMatrix3x3> scratch_m_;
};

}  // namespace

std::unique_ptr<RigDriver> make_gimbal(const RigConfig& rig, const Plan& plan, bool use_world) {
  return std::make_unique<GimbalRig>(rig, plan, use_world);
}

}  // namespace accelbench::sim::detail
