#include "sim/physics/world.h"

#include <cmath>
#include <stdexcept>

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

#include "sim/physics/arm.h"

namespace h2rat::sim {

World::World() : World(Options{}) {}

World::World(const Options& options) : options_(options) {
  if (!(options.time_step > 0.0 && options.time_step <= 0.05)) {
    throw std::invalid_argument("world: time step must be in (0, 0.05] s");
  }
  if (options.solver_iterations < 1) throw std::invalid_argument("world: solver iterations must be >= 1");
  collision_config_ = std::make_unique<btDefaultCollisionConfiguration>();
  dispatcher_ = std::make_unique<btCollisionDispatcher>(collision_config_.get());
  broadphase_ = std::make_unique<btDbvtBroadphase>();
  solver_ = std::make_unique<btMultiBodyConstraintSolver>();
  dynamics_ = std::make_unique<btMultiBodyDynamicsWorld>(dispatcher_.get(), broadphase_.get(), solver_.get(),
                                                         collision_config_.get());
  dynamics_->setGravity(btVector3(options.gravity.x(), options.gravity.y(), options.gravity.z()));
  btContactSolverInfo& info = dynamics_->getSolverInfo();
  info.m_numIterations = options.solver_iterations;
  info.m_restitution = 0;
  // Deterministic: no random order of constraints between runs.
  info.m_solverMode &= ~SOLVER_RANDMIZE_ORDER;
}

World::~World() {
  arm_.reset();  // removes its multibody and constraints from the dynamics world first
  for (auto& b : bodies_storage_) {
    dynamics_->removeRigidBody(b.get());
    delete b->getMotionState();
  }
}

int World::add_entity(const std::string& name, EntityKind kind) {
  if (name.empty()) throw std::invalid_argument("world: an entity needs a name");
  Entity e;
  e.id = static_cast<int>(entities_.size()) + 1;
  e.name = name;
  e.kind = kind;
  entities_.push_back(e);
  return e.id;
}

const Entity* World::find_entity(const std::string& name) const {
  for (const Entity& e : entities_)
    if (e.name == name) return &e;
  return nullptr;
}

btRigidBody& World::add_body(RigidBodySpec spec) {
  if (!spec.shape) throw std::invalid_argument("world: body '" + spec.name + "' has no collision shape");
  if (!(spec.mass >= 0.0) || !std::isfinite(spec.mass)) {
    throw std::invalid_argument("world: body '" + spec.name + "' has a bad mass");
  }
  int entity = spec.entity_id;
  if (entity == 0) {
    entity = add_entity(spec.name, spec.kind);
  } else if (entity < 1 || entity > static_cast<int>(entities_.size())) {
    throw std::invalid_argument("world: body '" + spec.name + "' names an unknown entity id");
  }
  btCollisionShape* shape = spec.shape.get();
  shapes_.push_back(std::move(spec.shape));
  for (auto& child : spec.child_shapes) shapes_.push_back(std::move(child));

  btVector3 inertia(0, 0, 0);
  if (spec.mass > 0) shape->calculateLocalInertia(spec.mass, inertia);
  const Eigen::Quaterniond q(spec.pose.linear());
  const Eigen::Vector3d t = spec.pose.translation();
  btTransform start(btQuaternion(q.x(), q.y(), q.z(), q.w()), btVector3(t.x(), t.y(), t.z()));
  auto* motion = new btDefaultMotionState(start);
  btRigidBody::btRigidBodyConstructionInfo info(spec.mass, motion, shape, inertia);
  info.m_friction = spec.surface.friction;
  info.m_rollingFriction = spec.surface.rolling_friction;
  info.m_spinningFriction = spec.surface.spinning_friction;
  info.m_restitution = spec.surface.restitution;
  auto body = std::make_unique<btRigidBody>(info);
  body->setUserIndex(entity);
  body->setActivationState(DISABLE_DEACTIVATION);  // sleeping bodies would ignore a hand approaching slowly
  const bool is_static = spec.mass == 0.0;
  const int group = is_static ? kGroupFurniture : kGroupObject;
  const int mask = is_static ? (kGroupObject | kGroupArm) : (kGroupFurniture | kGroupObject | kGroupArm);
  dynamics_->addRigidBody(body.get(), group, mask);
  btRigidBody& ref = *body;
  bodies_storage_.push_back(std::move(body));
  bodies_.push_back(Body{&ref, entity, std::move(spec.visuals)});
  return ref;
}

btRigidBody* World::find_body(const std::string& name) const {
  const Entity* e = find_entity(name);
  return e ? body_of_entity(e->id) : nullptr;
}

btRigidBody* World::body_of_entity(int entity_id) const {
  for (const Body& b : bodies_)
    if (b.entity_id == entity_id) return b.body;
  return nullptr;
}

void World::add_static_visual(int entity_id, const VisualShape& shape, const Eigen::Isometry3f& pose) {
  static_visuals_.push_back(StaticVisual{shape, pose, entity_id});
}

Arm& World::add_arm(const ArmOptions& options) {
  if (arm_) throw std::logic_error("world: the arm was already added");
  arm_ = std::make_unique<Arm>(*this, options);
  return *arm_;
}

void World::step_once() {
  const double dt = options_.time_step;
  if (arm_) arm_->before_step(dt);
  // maxSubSteps = 0: exactly one step of dt, no interpolation (deterministic, same as the controllers' dt).
  dynamics_->stepSimulation(static_cast<btScalar>(dt), 0, static_cast<btScalar>(dt));
  if (arm_) arm_->after_step(dt);
  ++steps_;
  time_ = steps_ * dt;
}

void World::step(double seconds) {
  if (!(seconds >= 0.0) || !std::isfinite(seconds)) throw std::invalid_argument("world: bad step duration");
  const long n = std::max(seconds > 0 ? 1L : 0L, std::lround(seconds / options_.time_step));
  for (long i = 0; i < n; ++i) step_once();
}

Eigen::Isometry3d pose_of(const btRigidBody& body) {
  const btTransform& t = body.getWorldTransform();
  const btQuaternion q = t.getRotation();
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).toRotationMatrix();
  out.translation() = Eigen::Vector3d(t.getOrigin().x(), t.getOrigin().y(), t.getOrigin().z());
  return out;
}

void World::visuals(std::vector<VisualInstance>& out) const {
  for (const Body& b : bodies_) {
    const Eigen::Isometry3f pose = pose_of(*b.body).cast<float>();
    for (const BodyVisual& v : b.visuals) out.push_back(VisualInstance{&v.shape, pose * v.local, b.entity_id});
  }
  for (const StaticVisual& s : static_visuals_) out.push_back(VisualInstance{&s.shape, s.pose, s.entity_id});
  if (arm_) arm_->visuals(out);
}

}  // namespace h2rat::sim
