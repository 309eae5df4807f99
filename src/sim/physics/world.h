// The simulator's physics world: one Bullet btMultiBodyDynamicsWorld stepped at a fixed rate, the JACO2 arm,
// the scene's rigid bodies, and the list of entities (for the id buffer and attention truth).
//
// HOW SCENE CODE USES IT (scene engineer):
//   World world;                                    // gravity -z, 1/240 s steps, 80 solver iterations
//   ArmOptions arm_options; arm_options.base_pose = ...; // URDF root (bottom of link_base) in the world
//   Arm& arm = world.add_arm(arm_options);          // one per world; registers an entity per link
//   RigidBodySpec cup;                              // one call per physics body
//   cup.name = "water_cup"; cup.kind = EntityKind::object; cup.mass = 0.25;
//   cup.shape = std::make_unique<btCylinderShapeZ>(btVector3(0.035, 0.035, 0.05));  // frame at its centre
//   cup.pose = Eigen::Isometry3d(Eigen::Translation3d(0.5, 0.1, 0.80));
//   cup.visuals.push_back({shape, local_pose});      // what the renderer draws, in the body frame
//   btRigidBody& body = world.add_body(std::move(cup));   // world owns shape and body; entity id assigned
//   ... world.step(1.0 / 30);                        // advances in fixed steps (arm controllers run inside)
//   world.visuals(instances);                        // scene bodies + arm links, world poses, entity ids
// Static furniture: mass 0 (and kind furniture). Several bodies may share one entity: set spec.entity_id to
// an id from add_entity(). Visual-only things (a wall's trim, the water surface) go in a body's visuals, or
// add_static_visual(). Never move bodies by script during an execution: everything after set-up is physics.
#pragma once

#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "sim/visual.h"

class btBroadphaseInterface;
class btCollisionDispatcher;
class btCollisionShape;
class btDefaultCollisionConfiguration;
class btMultiBodyConstraintSolver;
class btMultiBodyDynamicsWorld;
class btRigidBody;

namespace h2rat::sim {

class Arm;
struct ArmOptions;

// A visual shape attached to a body; `local` is the shape frame in the body frame.
struct BodyVisual {
  VisualShape shape;
  Eigen::Isometry3f local = Eigen::Isometry3f::Identity();
};

// Contact properties (see shared/reference/bullet-grasping.md: friction about 1, a little rolling and
// spinning friction so held objects do not pivot, no restitution).
struct SurfaceProperties {
  double friction = 0.9;
  double rolling_friction = 0.002;
  double spinning_friction = 0.002;
  double restitution = 0.0;
};

// Collision groups: the arm's links collide with objects and furniture; the arm base (link_base) is mounted
// on furniture and collides with nothing, so the pedestal it stands on does not push it.
enum CollisionGroup : int {
  kGroupFurniture = 1 << 0,
  kGroupObject = 1 << 1,
  kGroupArm = 1 << 2,
  kGroupArmBase = 1 << 3,
};

struct RigidBodySpec {
  std::string name;
  EntityKind kind = EntityKind::object;
  int entity_id = 0;  // 0: a new entity named `name`; otherwise an id from World::add_entity (shared entity)
  std::unique_ptr<btCollisionShape> shape;  // in the body frame; the world takes ownership
  // Children of a btCompoundShape are owned here too (the compound does not own them).
  std::vector<std::unique_ptr<btCollisionShape>> child_shapes;
  double mass = 0.0;  // 0 = static (furniture); the inertia comes from the shape
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // body frame in the world
  SurfaceProperties surface;
  std::vector<BodyVisual> visuals;
};

class World {
 public:
  struct Options {
    Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, -9.81);
    double time_step = 1.0 / 240.0;  // s; every step is exactly this long (determinism)
    int solver_iterations = 80;      // multibody solver; grasps hold better with more (bullet-grasping.md)
  };

  World();
  explicit World(const Options& options);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Entities: ids are 1, 2, 3, ... in order of creation, unique in the world.
  int add_entity(const std::string& name, EntityKind kind);
  const std::vector<Entity>& entities() const { return entities_; }
  const Entity* find_entity(const std::string& name) const;  // nullptr if none

  // Adds a rigid body; the entity id is stored in body.getUserIndex(). Throws std::invalid_argument on a
  // spec without a shape or with a negative mass.
  btRigidBody& add_body(RigidBodySpec spec);
  btRigidBody* find_body(const std::string& name) const;  // first body of that entity name, or nullptr
  btRigidBody* body_of_entity(int entity_id) const;         // first body of that entity, or nullptr

  // Draws without physics (a floor pattern, a wall picture): world pose fixed.
  void add_static_visual(int entity_id, const VisualShape& shape, const Eigen::Isometry3f& pose);

  // The arm (one per world). Registers one entity per visible link ("link_base", "link_1", ...).
  Arm& add_arm(const ArmOptions& options);
  Arm* arm() { return arm_.get(); }
  const Arm* arm() const { return arm_.get(); }

  // Advances the simulation by whole fixed steps covering `seconds` (at least one step when seconds > 0).
  void step(double seconds);
  void step_once();
  double time() const { return time_; }
  double time_step() const { return options_.time_step; }
  long steps() const { return steps_; }

  // Everything to draw now: scene bodies, static visuals, arm links. Appends to `out`.
  void visuals(std::vector<VisualInstance>& out) const;

  btMultiBodyDynamicsWorld& dynamics() { return *dynamics_; }
  const btMultiBodyDynamicsWorld& dynamics() const { return *dynamics_; }

 private:
  struct Body {
    btRigidBody* body = nullptr;  // owned by `bodies_storage_`
    int entity_id = 0;
    std::vector<BodyVisual> visuals;
  };
  struct StaticVisual {
    VisualShape shape;
    Eigen::Isometry3f pose;
    int entity_id = 0;
  };

  Options options_;
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btBroadphaseInterface> broadphase_;
  std::unique_ptr<btMultiBodyConstraintSolver> solver_;
  std::unique_ptr<btMultiBodyDynamicsWorld> dynamics_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btRigidBody>> bodies_storage_;
  std::deque<Body> bodies_;  // deque: VisualShape addresses stay valid as bodies are added
  std::deque<StaticVisual> static_visuals_;
  std::vector<Entity> entities_;
  std::unique_ptr<Arm> arm_;
  double time_ = 0.0;
  long steps_ = 0;
};

// Rigid body pose as an Eigen isometry (world frame).
Eigen::Isometry3d pose_of(const btRigidBody& body);

}  // namespace h2rat::sim
