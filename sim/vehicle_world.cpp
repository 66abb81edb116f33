#include "sim/vehicle_world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <btBulletDynamicsCommon.h>

namespace pampc {
namespace sim {
namespace {

constexpr double kGravity = 9.81;
// A contact point closer than this (m) counts as touching; Bullet also reports points that are
// merely within its contact-breaking margin, which are not contacts yet.
constexpr double kContactDistance_m = 1e-3;

btVector3 bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d eig(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

// Closest hit that ignores one object (the vehicle).
struct RayIgnoring : btCollisionWorld::ClosestRayResultCallback {
  RayIgnoring(const btVector3& from, const btVector3& to, const btCollisionObject* ignore)
      : ClosestRayResultCallback(from, to), ignore_(ignore) {}
  bool needsCollision(btBroadphaseProxy* proxy) const override {
    if (static_cast<const btCollisionObject*>(proxy->m_clientObject) == ignore_) return false;
    return ClosestRayResultCallback::needsCollision(proxy);
  }
  const btCollisionObject* ignore_;
};

}  // namespace

struct VehicleWorld::Impl {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btRigidBody>> statics;
  std::unique_ptr<btBoxShape> vehicle_shape;
  std::unique_ptr<btRigidBody> vehicle;

  void addStaticBox(const Eigen::Vector3d& center, const Eigen::Vector3d& size) {
    auto shape = std::make_unique<btBoxShape>(bt(0.5 * size));
    btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, shape.get());
    info.m_startWorldTransform.setIdentity();
    info.m_startWorldTransform.setOrigin(bt(center));
    auto body = std::make_unique<btRigidBody>(info);
    world.addRigidBody(body.get());
    shapes.push_back(std::move(shape));
    statics.push_back(std::move(body));
  }

  ~Impl() {
    if (vehicle) world.removeRigidBody(vehicle.get());
    for (auto& b : statics) world.removeRigidBody(b.get());
  }
};

VehicleWorld::VehicleWorld(const Scenario& s)
    : impl_(std::make_unique<Impl>()),
      layout_(defaultRotorLayout(s.vehicle.arm_length_m)),
      dt_s_(1.0 / s.physics.rate_hz),
      mass_kg_(s.trueMassKg()),
      tau_s_(s.vehicle.motor_time_constant_s),
      kappa_m_(s.vehicle.rotor_torque_constant_m),
      drag_n_s_m_(s.vehicle.drag_n_s_m),
      wind_base_m_s_(s.disturbances.wind_m_s),
      gust_std_m_s_(s.disturbances.gust_m_s),
      gust_tau_s_(s.disturbances.gust_time_constant_s),
      rng_(s.seed * 7919ULL + 17ULL) {
  // The motors are sized for the NOMINAL mass: a heavier vehicle has less thrust margin.
  max_motor_n_ = s.vehicle.thrust_to_weight * s.vehicle.mass_kg * kGravity / 4.0;
  min_motor_n_ = s.vehicle.min_motor_thrust_fraction * max_motor_n_;

  Impl& w = *impl_;
  w.world.setGravity(btVector3(0, 0, -kGravity));
  auto ground = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0.0);
  btRigidBody::btRigidBodyConstructionInfo ginfo(0.0, nullptr, ground.get());
  auto gbody = std::make_unique<btRigidBody>(ginfo);
  w.world.addRigidBody(gbody.get());
  w.shapes.push_back(std::move(ground));
  w.statics.push_back(std::move(gbody));
  for (const auto& lm : s.landmarks)
    if (lm.type == LandmarkType::kBox && lm.solid) w.addStaticBox(lm.center_m, lm.size_m);
  for (const auto& oc : s.occluders) w.addStaticBox(oc.center_m, oc.size_m);

  // The vehicle: a flat box for contacts; mass and inertia set explicitly (not from the box).
  w.vehicle_shape = std::make_unique<btBoxShape>(bt(s.vehicle.collision_half_extents_m));
  btRigidBody::btRigidBodyConstructionInfo vinfo(mass_kg_, nullptr, w.vehicle_shape.get(),
                                                 bt(s.vehicle.inertia_kg_m2));
  w.vehicle = std::make_unique<btRigidBody>(vinfo);
  w.vehicle->setActivationState(DISABLE_DEACTIVATION);
  w.vehicle->setDamping(0.0, 0.0);
  w.vehicle->setFlags(w.vehicle->getFlags() | BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY);
  w.world.addRigidBody(w.vehicle.get());
  reset(s.start.position_m, s.start.yaw_deg * M_PI / 180.0, s.start.velocity_m_s);
}

VehicleWorld::~VehicleWorld() = default;

double VehicleWorld::hoverMotorThrustN() const { return mass_kg_ * kGravity / 4.0; }

void VehicleWorld::reset(const Eigen::Vector3d& p_m, double yaw_rad, const Eigen::Vector3d& v_m_s) {
  btTransform tf;
  tf.setIdentity();
  tf.setOrigin(bt(p_m));
  tf.setRotation(btQuaternion(btVector3(0, 0, 1), yaw_rad));
  btRigidBody& b = *impl_->vehicle;
  b.setWorldTransform(tf);
  b.setCenterOfMassTransform(tf);
  b.setLinearVelocity(bt(v_m_s));
  b.setAngularVelocity(btVector3(0, 0, 0));
  b.clearForces();
  const double hover = std::clamp(hoverMotorThrustN(), min_motor_n_, max_motor_n_);
  motor_cmd_n_.fill(hover);
  motor_thrust_n_.fill(hover);
  last_v_m_s_ = v_m_s;
  last_a_m_s2_.setZero();
  crashed_ = false;
}

void VehicleWorld::setMotorCommands(const std::array<double, 4>& thrust_n) {
  for (int i = 0; i < 4; ++i) {
    const double c = std::isfinite(thrust_n[i]) ? thrust_n[i] : min_motor_n_;
    motor_cmd_n_[i] = std::clamp(c, min_motor_n_, max_motor_n_);
  }
}

Eigen::Vector3d VehicleWorld::wind_m_s() const { return wind_base_m_s_ + gust_m_s_ + extra_wind_m_s_; }

bool VehicleWorld::step() {
  if (crashed_) return false;
  btRigidBody& b = *impl_->vehicle;
  // Motors: exact discretisation of the first-order lag.
  const double alpha = tau_s_ > 0 ? 1.0 - std::exp(-dt_s_ / tau_s_) : 1.0;
  for (int i = 0; i < 4; ++i) motor_thrust_n_[i] += alpha * (motor_cmd_n_[i] - motor_thrust_n_[i]);
  // Gusts: Ornstein-Uhlenbeck per axis with stationary std gust_std_m_s_.
  if (gust_std_m_s_ > 0) {
    const double a = dt_s_ / gust_tau_s_;
    for (int k = 0; k < 3; ++k)
      gust_m_s_[k] += -a * gust_m_s_[k] + gust_std_m_s_ * std::sqrt(2.0 * a) * normal_(rng_);
  }

  const btMatrix3x3 r = b.getCenterOfMassTransform().getBasis();
  const btVector3 z_w = r.getColumn(2);
  double yaw_torque = 0;
  for (int i = 0; i < 4; ++i) {
    const double f = motor_thrust_n_[i] * motor_factor_[i];
    b.applyForce(z_w * f, r * bt(layout_.position_b_m[i]));  // at the arm tip
    yaw_torque += layout_.yaw_torque_sign[i] * kappa_m_ * f;
  }
  b.applyTorque(z_w * yaw_torque);
  // Linear drag on the air-relative velocity, coefficients in body axes.
  const btVector3 v_rel_b = r.transpose() * (b.getLinearVelocity() - bt(wind_m_s()));
  const btVector3 f_drag_b(-drag_n_s_m_.x() * v_rel_b.x(), -drag_n_s_m_.y() * v_rel_b.y(),
                           -drag_n_s_m_.z() * v_rel_b.z());
  b.applyCentralForce(r * f_drag_b);

  impl_->world.stepSimulation(dt_s_, 0);
  t_s_ += dt_s_;
  b.clearForces();

  const Eigen::Vector3d v = eig(b.getLinearVelocity());
  last_a_m_s2_ = (v - last_v_m_s_) / dt_s_;
  last_v_m_s_ = v;

  btDispatcher& d = impl_->dispatcher;
  for (int m = 0; m < d.getNumManifolds(); ++m) {
    const btPersistentManifold* pm = d.getManifoldByIndexInternal(m);
    if (pm->getBody0() != &b && pm->getBody1() != &b) continue;
    for (int c = 0; c < pm->getNumContacts(); ++c)
      if (pm->getContactPoint(c).getDistance() < kContactDistance_m) crashed_ = true;
  }
  return !crashed_;
}

TrueState VehicleWorld::state() const {
  const btRigidBody& b = *impl_->vehicle;
  const btTransform& tf = b.getCenterOfMassTransform();
  TrueState s;
  s.t_s = t_s_;
  s.p_m = eig(tf.getOrigin());
  const btQuaternion q = tf.getRotation();
  s.q = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized();
  s.v_m_s = eig(b.getLinearVelocity());
  s.w_b_rad_s = s.q.conjugate() * eig(b.getAngularVelocity());
  s.a_m_s2 = last_a_m_s2_;
  return s;
}

double VehicleWorld::firstHitDistance(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const {
  RayIgnoring cb(bt(from), bt(to), impl_->vehicle.get());
  impl_->world.rayTest(bt(from), bt(to), cb);
  if (!cb.hasHit()) return std::numeric_limits<double>::infinity();
  return cb.m_closestHitFraction * (to - from).norm();
}

}  // namespace sim
}  // namespace pampc
