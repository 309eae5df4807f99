#include "sim/physics/arm.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyFixedConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyGearConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include "sim/physics/world.h"

namespace h2rat::sim {
namespace {

btVector3 bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
btQuaternion bt(const Eigen::Matrix3d& r) {
  const Eigen::Quaterniond q(r);
  return btQuaternion(q.x(), q.y(), q.z(), q.w());
}
btTransform bt(const Eigen::Isometry3d& t) {
  return btTransform(bt(Eigen::Matrix3d(t.linear())), bt(Eigen::Vector3d(t.translation())));
}
Eigen::Isometry3d eig(const btTransform& t) {
  const btQuaternion q = t.getRotation();
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized().toRotationMatrix();
  out.translation() = Eigen::Vector3d(t.getOrigin().x(), t.getOrigin().y(), t.getOrigin().z());
  return out;
}

// Collision shape of a link in its centre-of-mass frame (Bullet's link frame), from the URDF primitives.
std::unique_ptr<btCompoundShape> link_shape(const LinkDescription& link,
                                            std::vector<std::unique_ptr<btCollisionShape>>& owned) {
  auto compound = std::make_unique<btCompoundShape>();
  const Eigen::Isometry3d com_inv(Eigen::Translation3d(-link.com));
  for (const Primitive& p : link.collisions) {
    std::unique_ptr<btCollisionShape> child;
    switch (p.kind) {
      case Primitive::Kind::box: child = std::make_unique<btBoxShape>(bt(Eigen::Vector3d(p.size * 0.5))); break;
      case Primitive::Kind::cylinder:
        child = std::make_unique<btCylinderShapeZ>(btVector3(p.size.x(), p.size.x(), p.size.z() * 0.5));
        break;
      case Primitive::Kind::sphere: child = std::make_unique<btSphereShape>(p.size.x()); break;
      case Primitive::Kind::mesh: continue;  // collide with primitives only (bullet-grasping.md)
    }
    child->setMargin(0.001);
    compound->addChildShape(bt(com_inv * p.origin), child.get());
    owned.push_back(std::move(child));
  }
  return compound;
}

const char* kFingerNames[3] = {"joint_finger_1", "joint_finger_2", "joint_finger_3"};
const char* kTipNames[3] = {"joint_finger_tip_1", "joint_finger_tip_2", "joint_finger_tip_3"};
constexpr double kFingerUpper = 1.51;
constexpr int kGraspContactSteps = 8;  // steps of opposing finger contact before the assist engages
constexpr double kHoldSqueeze = 0.01;  // rad past the contact angle while the grasp assist holds

}  // namespace

Arm::Arm(World& world, const ArmOptions& options)
    : world_(world),
      options_(options),
      robot_(RobotDescription::load(options.urdf_path.empty() ? default_jaco_urdf_path() : options.urdf_path)),
      kinematics_(robot_),
      base_pose_(Eigen::Isometry3d::Identity()) {
  if (!(options.finger_force > 0) || !(options.tip_force > 0)) throw std::invalid_argument("arm: finger forces must be positive");
  build_multibody();
  add_colliders();
  reset_joints(options.initial_q, 0.0);
}

Arm::~Arm() {
  btMultiBodyDynamicsWorld& dyn = world_.dynamics();
  release_grasp();
  for (auto& c : constraints_) dyn.removeMultiBodyConstraint(c.get());
  for (auto& c : colliders_) dyn.removeCollisionObject(c.get());
  dyn.removeMultiBody(body_.get());
}

void Arm::build_multibody() {
  const int root = 0;
  // The multibody base is the first link below the root that has mass (link_base); fixed, massless links
  // (root, end_effector) are frames carried by their parent.
  links_.assign(robot_.links.size(), LinkInfo{});
  for (size_t i = 0; i < robot_.links.size(); ++i) links_[i].description_link = static_cast<int>(i);
  int base = -1;
  for (const JointDescription& j : robot_.joints) {
    if (j.parent_link == root && j.type == JointDescription::Type::fixed && robot_.links[j.child_link].mass > 0) {
      base = j.child_link;
      base_pose_ = j.origin;
    }
  }
  if (base < 0) throw std::runtime_error("arm: the URDF root needs a fixed joint to a massive base link");
  base_pose_ = options_.base_pose * base_pose_;

  int movable = 0;
  for (const JointDescription& j : robot_.joints)
    if (j.movable()) ++movable;
  const LinkDescription& base_link = robot_.links[base];
  body_ = std::make_unique<btMultiBody>(movable, base_link.mass, bt(base_link.inertia), true, false);
  links_[base].mb_link = -1;
  links_[base].com = base_link.com;
  links_[root].mb_link = -2;
  links_[root].carrier = base;
  links_[root].in_carrier = options_.base_pose.inverse() * base_pose_;  // root frame in link_base frame
  links_[root].in_carrier = links_[root].in_carrier.inverse();

  int next = 0;
  for (const JointDescription& j : robot_.joints) {
    if (j.child_link == base || j.parent_link == root) continue;
    const LinkDescription& child = robot_.links[j.child_link];
    LinkInfo& info = links_[j.child_link];
    info.com = child.com;
    const LinkInfo& parent = links_[j.parent_link];
    if (!j.movable()) {
      if (child.mass > 0) throw std::runtime_error("arm: fixed joint " + j.name + " to a link with mass is unsupported");
      info.mb_link = -2;
      // Carried by the nearest massive ancestor.
      info.carrier = parent.mb_link == -2 ? parent.carrier : j.parent_link;
      info.in_carrier = (parent.mb_link == -2 ? parent.in_carrier : Eigen::Isometry3d::Identity()) * j.origin;
      continue;
    }
    if (parent.mb_link == -2) throw std::runtime_error("arm: movable joint " + j.name + " below a frame-only link");
    if (!(child.mass > 0)) throw std::runtime_error("arm: movable link " + child.name + " needs a mass");
    info.mb_link = next++;
    const Eigen::Vector3d parent_com = links_[j.parent_link].com;
    // Bullet's link frames sit at the centre of mass with the URDF link's axes; the joint pivot is the
    // URDF joint origin. rotParentToThis takes parent-frame vectors into this frame at q = 0.
    const btQuaternion parent_to_this = bt(Eigen::Matrix3d(j.origin.linear().transpose()));
    body_->setupRevolute(info.mb_link, child.mass, bt(child.inertia), parent.mb_link, parent_to_this, bt(j.axis),
                         bt(Eigen::Vector3d(j.origin.translation() - parent_com)), bt(child.com), true);
    body_->getLink(info.mb_link).m_jointDamping = 0;
    body_->getLink(info.mb_link).m_jointFriction = 0;
  }
  body_->finalizeMultiDof();
  body_->setBaseWorldTransform(bt(Eigen::Isometry3d(base_pose_ * Eigen::Translation3d(base_link.com))));
  body_->setHasSelfCollision(false);
  body_->setLinearDamping(0.0);
  body_->setAngularDamping(0.0);
  body_->setUseGyroTerm(true);
  world_.dynamics().addMultiBody(body_.get());

  // Motors and limits.
  auto mb_of_joint = [&](const std::string& name) {
    const int j = robot_.joint_index(name);
    if (j < 0) throw std::runtime_error("arm: the URDF has no joint " + name);
    return links_[robot_.joints[j].child_link].mb_link;
  };
  const double dt = world_.time_step();
  auto add_motor = [&](int mb_link, double effort) {
    auto motor = std::make_unique<btMultiBodyJointMotor>(body_.get(), mb_link, 0, 0, effort * dt);
    motor->setPositionTarget(0, options_.motor_position_gain);
    motor->setVelocityTarget(0, options_.motor_velocity_gain);
    btMultiBodyJointMotor* raw = motor.get();
    world_.dynamics().addMultiBodyConstraint(raw);
    constraints_.push_back(std::move(motor));
    return raw;
  };
  auto add_limit = [&](int mb_link, double lower, double upper) {
    auto limit = std::make_unique<btMultiBodyJointLimitConstraint>(body_.get(), mb_link, lower, upper);
    world_.dynamics().addMultiBodyConstraint(limit.get());
    constraints_.push_back(std::move(limit));
  };
  for (int i = 0; i < kArmDof; ++i) {
    const int mb = mb_of_joint(kinematics_.joint_name(i));
    arm_mb_links_.push_back(mb);
    arm_motors_.push_back(add_motor(mb, kinematics_.effort_limit(i)));
    if (!kinematics_.continuous(i)) add_limit(mb, kinematics_.lower(i), kinematics_.upper(i));
  }
  for (int f = 0; f < 3; ++f) {
    const JointDescription& fj = robot_.joints[robot_.joint_index(kFingerNames[f])];
    const JointDescription& tj = robot_.joints[robot_.joint_index(kTipNames[f])];
    finger_mb_links_.push_back(mb_of_joint(fj.name));
    tip_mb_links_.push_back(mb_of_joint(tj.name));
    finger_motors_.push_back(add_motor(finger_mb_links_.back(), options_.finger_force));
    tip_motors_.push_back(add_motor(tip_mb_links_.back(), options_.tip_force));
    add_limit(finger_mb_links_.back(), fj.lower, fj.upper);
    add_limit(tip_mb_links_.back(), tj.lower, tj.upper);
  }
  // Finger coupling (bullet-grasping.md): opposing fingers cancel each other's forces, so nothing keeps an
  // object centred and two fingers out-push the third. Gear constraints tie fingers 2 and 3 to finger 1
  // (equal angles, like the real hand's synchronised closing), with bounded strength.
  for (int f = 1; f < 3; ++f) {
    auto gear = std::make_unique<btMultiBodyGearConstraint>(body_.get(), finger_mb_links_[0], body_.get(),
                                                            finger_mb_links_[f], btVector3(0, 0, 0), btVector3(0, 0, 0),
                                                            btMatrix3x3::getIdentity(), btMatrix3x3::getIdentity());
    gear->setGearRatio(-1);  // q_1 - q_f = 0
    gear->setErp(0.2);
    gear->setMaxAppliedImpulse(options_.finger_coupling_force * dt);
    world_.dynamics().addMultiBodyConstraint(gear.get());
    finger_couplings_.push_back(gear.get());
    constraints_.push_back(std::move(gear));
  }
  hand_mb_link_ = links_[robot_.link_index("link_6")].mb_link;
}

void Arm::add_colliders() {
  for (size_t i = 0; i < robot_.links.size(); ++i) {
    LinkInfo& info = links_[i];
    const LinkDescription& link = robot_.links[i];
    if (info.mb_link == -2) continue;
    if (!link.visuals.empty() || !link.collisions.empty()) {
      info.entity_id = world_.add_entity(link.name, EntityKind::arm_link);
      link_entity_ids_.push_back(info.entity_id);
    }
    for (const Primitive& v : link.visuals) {
      VisualShape s;
      s.color = v.color;
      switch (v.kind) {
        case Primitive::Kind::mesh:
          s.kind = VisualShape::Kind::mesh;
          s.mesh_path = v.mesh_path;
          s.mesh_scale = v.size.cast<float>();
          break;
        case Primitive::Kind::box: s.kind = VisualShape::Kind::box; s.size = v.size.cast<float>(); break;
        case Primitive::Kind::cylinder: s.kind = VisualShape::Kind::cylinder; s.size = v.size.cast<float>(); break;
        case Primitive::Kind::sphere: s.kind = VisualShape::Kind::sphere; s.size = v.size.cast<float>(); break;
      }
      info.shapes.push_back(s);
      info.shape_origins.push_back(v.origin.cast<float>());
    }
    if (link.collisions.empty()) continue;
    auto collider = std::make_unique<btMultiBodyLinkCollider>(body_.get(), info.mb_link);
    std::unique_ptr<btCompoundShape> shape = link_shape(link, shapes_);
    collider->setCollisionShape(shape.get());
    collider->setFriction(1.0);
    collider->setRollingFriction(0.005);
    collider->setSpinningFriction(0.005);
    collider->setRestitution(0.0);
    collider->setUserIndex(info.entity_id);
    const bool is_base = info.mb_link == -1;
    collider->setWorldTransform(is_base ? body_->getBaseWorldTransform() : btTransform::getIdentity());
    world_.dynamics().addCollisionObject(collider.get(), is_base ? kGroupArmBase : kGroupArm,
                                         is_base ? 0 : (kGroupFurniture | kGroupObject));
    if (is_base) {
      body_->setBaseCollider(collider.get());
    } else {
      body_->getLink(info.mb_link).m_collider = collider.get();
    }
    shapes_.push_back(std::move(shape));
    colliders_.push_back(std::move(collider));
  }
}

ArmJoints Arm::q() const {
  ArmJoints q;
  for (int i = 0; i < kArmDof; ++i) q[i] = body_->getJointPos(arm_mb_links_[i]);
  return q;
}

ArmJoints Arm::qd() const {
  ArmJoints v;
  for (int i = 0; i < kArmDof; ++i) v[i] = body_->getJointVel(arm_mb_links_[i]);
  return v;
}

Eigen::Vector3d Arm::finger_angles() const {
  return {body_->getJointPos(finger_mb_links_[0]), body_->getJointPos(finger_mb_links_[1]),
          body_->getJointPos(finger_mb_links_[2])};
}

Eigen::Vector3d Arm::finger_tip_angles() const {
  return {body_->getJointPos(tip_mb_links_[0]), body_->getJointPos(tip_mb_links_[1]),
          body_->getJointPos(tip_mb_links_[2])};
}

Eigen::Isometry3d Arm::link_pose_by_index(int l) const {
  const LinkInfo& info = links_[l];
  if (info.mb_link == -2) return link_pose_by_index(info.carrier) * info.in_carrier;
  // The collider's world transform is Bullet's link (centre-of-mass) frame, updated every step.
  const btTransform com_frame = info.mb_link == -1 ? body_->getBaseWorldTransform()
                                                   : body_->getLink(info.mb_link).m_collider->getWorldTransform();
  return eig(com_frame) * Eigen::Translation3d(-info.com);
}

Eigen::Isometry3d Arm::link_pose(const std::string& link) const {
  const int l = robot_.link_index(link);
  if (l < 0) throw std::invalid_argument("arm: no link named '" + link + "'");
  return link_pose_by_index(l);
}

int Arm::link_entity(const std::string& link) const {
  const int l = robot_.link_index(link);
  return l < 0 ? 0 : links_[l].entity_id;
}

void Arm::reset_joints(const ArmJoints& q, double finger_angle) {
  release_grasp();
  for (int i = 0; i < kArmDof; ++i) {
    body_->setJointPos(arm_mb_links_[i], q[i]);
    body_->setJointVel(arm_mb_links_[i], 0);
  }
  finger_angle = std::clamp(finger_angle, 0.0, kFingerUpper);
  for (int f = 0; f < 3; ++f) {
    body_->setJointPos(finger_mb_links_[f], finger_angle);
    body_->setJointVel(finger_mb_links_[f], 0);
    body_->setJointPos(tip_mb_links_[f], options_.tip_coupling * finger_angle);
    body_->setJointVel(tip_mb_links_[f], 0);
  }
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_v;
  body_->forwardKinematics(scratch_q, scratch_v);
  body_->updateCollisionObjectWorldTransforms(scratch_q, scratch_v);
  setpoint_ = q;
  trajectory_ = JointTrajectory();
  finger_target_ = finger_setpoint_ = finger_angle;
  for (int i = 0; i < kArmDof; ++i) {
    arm_motors_[i]->setPositionTarget(q[i], options_.motor_position_gain);
    arm_motors_[i]->setVelocityTarget(0, options_.motor_velocity_gain);
  }
}

void Arm::follow(const JointTrajectory& trajectory) {
  if (trajectory.empty()) throw std::invalid_argument("arm: empty trajectory");
  trajectory_ = trajectory;
  trajectory_time_ = 0.0;
}

void Arm::move_to(const ArmJoints& target, double speed) {
  ArmJoints limits;
  for (int i = 0; i < kArmDof; ++i) limits[i] = kinematics_.velocity_limit(i);
  follow(JointTrajectory({setpoint_, target}, limits, speed));
}

bool Arm::trajectory_done() const { return trajectory_.empty() || trajectory_time_ >= trajectory_.duration(); }

void Arm::set_fingers(double angle) {
  if (!std::isfinite(angle)) throw std::invalid_argument("arm: finger command must be finite");
  finger_target_ = std::clamp(angle, 0.0, kFingerUpper);
}

bool Arm::fingers_settled() const {
  if (std::abs(finger_setpoint_ - finger_target_) > 1e-9) return false;
  for (int f = 0; f < 3; ++f)
    if (std::abs(body_->getJointVel(finger_mb_links_[f])) > 0.02) return false;
  return true;
}

void Arm::before_step(double dt) {
  // Arm set-point from the trajectory; motors track it with bounded impulse (effort limit x dt).
  ArmJoints qd = ArmJoints::Zero();
  if (!trajectory_.empty()) {
    trajectory_time_ += dt;
    trajectory_.sample(trajectory_time_, setpoint_, qd);
  }
  for (int i = 0; i < kArmDof; ++i) {
    arm_motors_[i]->setPositionTarget(setpoint_[i], options_.motor_position_gain);
    arm_motors_[i]->setVelocityTarget(qd[i], options_.motor_velocity_gain);
  }
  // Finger set-point ramps at the fingers' velocity limit (1 rad/s in the URDF).
  const JointDescription& fj = robot_.joints[robot_.joint_index(kFingerNames[0])];
  const double max_step = fj.velocity * dt;
  const double delta = std::clamp(finger_target_ - finger_setpoint_, -max_step, max_step);
  finger_setpoint_ += delta;
  const double finger_rate = delta / dt;
  // The coupling centres an object while closing; while holding, the fingers stay where they stopped.
  for (btMultiBodyConstraint* c : finger_couplings_)
    c->setMaxAppliedImpulse(grasp_constraint_ ? 0.0 : options_.finger_coupling_force * dt);
  for (int f = 0; f < 3; ++f) {
    if (grasp_constraint_) {
      // Holding: each finger keeps the angle at which the object stopped it (a slight squeeze), so the
      // fingers do not keep driving into a body the assist already holds (that fight makes it slip).
      finger_motors_[f]->setPositionTarget(grasp_finger_angles_[f] + kHoldSqueeze, options_.motor_position_gain);
      finger_motors_[f]->setVelocityTarget(0, options_.motor_velocity_gain);
      tip_motors_[f]->setPositionTarget(grasp_tip_angles_[f] + kHoldSqueeze, options_.motor_position_gain);
      tip_motors_[f]->setVelocityTarget(0, options_.motor_velocity_gain);
      continue;
    }
    finger_motors_[f]->setPositionTarget(finger_setpoint_, options_.motor_position_gain);
    finger_motors_[f]->setVelocityTarget(finger_rate, options_.motor_velocity_gain);
    tip_motors_[f]->setPositionTarget(options_.tip_coupling * finger_setpoint_, options_.motor_position_gain);
    tip_motors_[f]->setVelocityTarget(options_.tip_coupling * finger_rate, options_.motor_velocity_gain);
  }
}

void Arm::after_step(double dt) { update_grasp(dt); }

GraspState Arm::grasp() const {
  GraspState s;
  s.holding = grasp_constraint_ != nullptr;
  s.body = grasped_;
  s.entity_id = grasped_ ? grasped_->getUserIndex() : 0;
  s.last_release = last_release_;
  s.releases = releases_;
  return s;
}

namespace {
// While held, the body does not collide with the arm's links: the constraint alone fixes where it sits in
// the hand (frozen fingers pressing on a constrained body only make the solver fight and the body slip).
// It still collides with everything else in the scene.
void set_collides_with_arm(btMultiBodyDynamicsWorld& world, btRigidBody& body, bool collides) {
  btBroadphaseProxy* proxy = body.getBroadphaseHandle();
  if (!proxy) return;
  const int group = proxy->m_collisionFilterGroup;
  const int mask = collides ? (proxy->m_collisionFilterMask | kGroupArm) : (proxy->m_collisionFilterMask & ~kGroupArm);
  // Re-adding the body is how Bullet applies a new filter to pairs that already exist.
  world.removeRigidBody(&body);
  world.addRigidBody(&body, group, mask);
}
}  // namespace

void Arm::release_grasp() {
  if (grasped_) set_collides_with_arm(world_.dynamics(), *grasped_, true);
  if (grasp_constraint_) world_.dynamics().removeMultiBodyConstraint(grasp_constraint_.get());
  grasp_constraint_.reset();
  grasped_ = nullptr;
  grasp_overload_steps_ = 0;
}

bool Arm::try_grasp() {
  // Contacts between finger links and dynamic bodies, grouped by body: finger 1 on one side, 2/3 opposite.
  struct Touch {
    btRigidBody* body = nullptr;
    bool side_a = false, side_b = false;
    Eigen::Vector3d normal_a = Eigen::Vector3d::Zero(), normal_b = Eigen::Vector3d::Zero();
  };
  std::vector<Touch> touches;
  btDispatcher* dispatcher = world_.dynamics().getDispatcher();
  for (int m = 0; m < dispatcher->getNumManifolds(); ++m) {
    btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
    if (manifold->getNumContacts() == 0) continue;
    const btCollisionObject* a = manifold->getBody0();
    const btCollisionObject* b = manifold->getBody1();
    const btMultiBodyLinkCollider* finger = btMultiBodyLinkCollider::upcast(a);
    const btCollisionObject* other = b;
    double sign = 1.0;  // normal on B points from B to A; we want it pointing from the object to the finger
    if (!finger || finger->m_multiBody != body_.get()) {
      finger = btMultiBodyLinkCollider::upcast(b);
      other = a;
      sign = -1.0;
    }
    if (!finger || finger->m_multiBody != body_.get()) continue;
    btRigidBody* object = const_cast<btRigidBody*>(btRigidBody::upcast(other));
    if (!object || object->getInvMass() == 0) continue;
    int side = -1;
    for (int f = 0; f < 3; ++f)
      if (finger->m_link == finger_mb_links_[f] || finger->m_link == tip_mb_links_[f]) side = f == 0 ? 0 : 1;
    if (side < 0) continue;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    int touching = 0;
    for (int c = 0; c < manifold->getNumContacts(); ++c) {
      const btManifoldPoint& p = manifold->getContactPoint(c);
      if (p.getDistance() > 0.002) continue;
      normal += sign * Eigen::Vector3d(p.m_normalWorldOnB.x(), p.m_normalWorldOnB.y(), p.m_normalWorldOnB.z());
      ++touching;
    }
    if (touching == 0) continue;
    auto it = std::find_if(touches.begin(), touches.end(), [&](const Touch& t) { return t.body == object; });
    if (it == touches.end()) {
      touches.push_back(Touch{object});
      it = touches.end() - 1;
    }
    if (side == 0) {
      it->side_a = true;
      it->normal_a += normal;
    } else {
      it->side_b = true;
      it->normal_b += normal;
    }
  }
  btRigidBody* opposed = nullptr;
  for (const Touch& t : touches) {
    // Opposing: the fingers push the object from roughly opposite directions.
    if (t.side_a && t.side_b && t.normal_a.normalized().dot(t.normal_b.normalized()) < -0.3) opposed = t.body;
  }
  // The opposing contacts must persist (a brush in passing is not a grasp).
  grasp_contact_steps_ = opposed && opposed == grasp_candidate_ ? grasp_contact_steps_ + 1 : (opposed ? 1 : 0);
  grasp_candidate_ = opposed;
  if (!opposed || grasp_contact_steps_ < kGraspContactSteps) return false;
  for (const Touch& t : touches) {
    if (t.body != opposed) continue;
    const Eigen::Isometry3d hand = eig(body_->getLink(hand_mb_link_).m_collider->getWorldTransform());
    const Eigen::Isometry3d object = eig(t.body->getWorldTransform());
    const Eigen::Isometry3d object_in_hand = hand.inverse() * object;
    grasp_object_in_hand_ = object_in_hand;
    // Pivot at the object's origin: frameInA is the object's orientation in the hand's frame.
    grasp_constraint_ = std::make_unique<btMultiBodyFixedConstraint>(
        body_.get(), hand_mb_link_, t.body, bt(Eigen::Vector3d(object_in_hand.translation())), btVector3(0, 0, 0),
        btMatrix3x3(bt(Eigen::Matrix3d(object_in_hand.linear()))), btMatrix3x3::getIdentity());
    grasp_constraint_->setMaxAppliedImpulse(options_.grasp_break_force * world_.time_step());
    world_.dynamics().addMultiBodyConstraint(grasp_constraint_.get());
    grasped_ = t.body;
    set_collides_with_arm(world_.dynamics(), *grasped_, false);
    grasp_finger_angles_ = finger_angles();
    grasp_tip_angles_ = finger_tip_angles();
    finger_setpoint_ = finger_target_;  // the command is considered reached; opening starts from here
    grasp_overload_steps_ = 0;
    // A resting arm holds the posture the contacts left it in: its set-point may lie a few millimetres
    // "inside" the object's support (the fingers lifted the hand as they closed), and pressing on towards
    // it would squeeze the held body into the table.
    if (trajectory_done()) {
      setpoint_ = q();
      trajectory_ = JointTrajectory();
    }
    return true;
  }
  return false;
}

void Arm::update_grasp(double dt) {
  if (grasp_constraint_) {
    // Release from finger motion: the command opens, or the fingers are pushed open.
    const bool opening = finger_target_ < finger_setpoint_ - 1e-6;
    const bool pushed_open = (grasp_finger_angles_ - finger_angles()).maxCoeff() > 0.15;
    // Break: the constraint saturates (holding needs more than the break force) for a while.
    double impulse = 0;
    for (int r = 0; r < grasp_constraint_->getNumRows(); ++r)
      impulse = std::max(impulse, std::abs(static_cast<double>(grasp_constraint_->getAppliedImpulse(r))));
    // Saturation alone also happens while the held body still rests on its support (the contact and the
    // constraint both hard); the grasp breaks only if the body is also being torn out of place in the hand.
    const Eigen::Isometry3d hand = eig(body_->getLink(hand_mb_link_).m_collider->getWorldTransform());
    const Eigen::Isometry3d drift = grasp_object_in_hand_.inverse() * (hand.inverse() * eig(grasped_->getWorldTransform()));
    const bool torn = drift.translation().norm() > 0.005 || Eigen::AngleAxisd(drift.linear()).angle() > 0.08;
    const bool saturated = impulse >= 0.98 * options_.grasp_break_force * dt;
    grasp_overload_steps_ = saturated && torn ? grasp_overload_steps_ + 1 : 0;
    if (opening) {
      // Open from where the fingers actually are, not from the (further closed) command.
      finger_setpoint_ = std::min(finger_setpoint_, grasp_finger_angles_.maxCoeff() + kHoldSqueeze);
    }
    const bool overloaded = grasp_overload_steps_ > 6;
    if (opening || pushed_open || overloaded) {
      last_release_ = opening ? "fingers opened" : pushed_open ? "fingers pushed open" : "break force exceeded";
      ++releases_;
      release_grasp();
    }
    return;
  }
  if (!options_.grasp_assist) return;
  // Only while the command squeezes: closing, or held closed beyond where the fingers are. Opening
  // fingers that still touch the object must not take hold of it again.
  if (finger_target_ <= 0.05 || finger_target_ < finger_angles().maxCoeff() + 0.05) {
    grasp_contact_steps_ = 0;
    grasp_candidate_ = nullptr;
    return;
  }
  try_grasp();
}

void Arm::visuals(std::vector<VisualInstance>& out) const {
  for (size_t l = 0; l < links_.size(); ++l) {
    const LinkInfo& info = links_[l];
    if (info.shapes.empty()) continue;
    const Eigen::Isometry3f pose = link_pose_by_index(static_cast<int>(l)).cast<float>();
    for (size_t s = 0; s < info.shapes.size(); ++s) {
      out.push_back(VisualInstance{&info.shapes[s], pose * info.shape_origins[s], info.entity_id});
    }
  }
}

}  // namespace h2rat::sim
