// The JACO2 arm in Bullet: a fixed-base btMultiBody built from the URDF description (urdfdom), position-
// controlled through btMultiBodyJointMotors whose impulse is bounded by each joint's effort limit and whose
// set-points follow velocity-limited trajectories; three two-joint fingers closed by force-limited motors;
// and a grasp assist (see GraspAssist below). Created through World::add_arm.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "sim/physics/kinematics.h"
#include "sim/physics/robot_description.h"
#include "sim/physics/trajectory.h"
#include "sim/visual.h"

class btMultiBody;
class btMultiBodyConstraint;
class btMultiBodyFixedConstraint;
class btMultiBodyJointMotor;
class btMultiBodyLinkCollider;
class btRigidBody;
class btCollisionShape;

namespace h2rat::sim {

class World;

struct ArmOptions {
  std::string urdf_path;  // empty: the project's j2n6s300.urdf
  Eigen::Isometry3d base_pose = Eigen::Isometry3d::Identity();  // URDF root (bottom of link_base) in the world
  ArmJoints initial_q = (ArmJoints() << 4.8046852, 2.92482, 1.002, 4.2031852, 1.4458, 1.3233).finished();  // Home
  double finger_force = 2.0;       // N m per proximal finger joint (the URDF's effort limit)
  double tip_force = 0.6;          // N m per distal joint
  double finger_coupling_force = 10.0;  // N m: gear constraints keeping fingers 2, 3 at finger 1's angle
  double tip_coupling = 0.35;      // distal set-point = coupling * proximal set-point (wraps round objects)
  double motor_position_gain = 0.3;  // Bullet joint-motor kp (fraction of position error corrected per step)
  double motor_velocity_gain = 1.0;  // Bullet joint-motor kd
  bool grasp_assist = true;
  double grasp_break_force = 100.0;  // N: the assist lets go above this (the object is torn out of the hand)
};

// The grasp assist (documented practice, shared/reference/bullet-grasping.md): when the fingers are closing
// and finger 1 and finger 2 or 3 both touch the same dynamic body from opposite sides (read from Bullet's
// contact manifolds), a fixed constraint between the hand and the body holds it where the contacts put it.
// It is released as soon as the finger command opens or the fingers are pushed open, and it breaks when
// holding the body needs more than grasp_break_force. It never moves a body by itself.
struct GraspState {
  bool holding = false;
  const btRigidBody* body = nullptr;
  int entity_id = 0;
  const char* last_release = "";  // why the last grasp ended: fingers opened / pushed open / break force
  int releases = 0;                // how many grasps have ended so far
};

class Arm {
 public:
  Arm(World& world, const ArmOptions& options);
  ~Arm();
  Arm(const Arm&) = delete;
  Arm& operator=(const Arm&) = delete;

  const RobotDescription& description() const { return robot_; }
  const ArmKinematics& kinematics() const { return kinematics_; }
  const Eigen::Isometry3d& base_pose() const { return base_pose_; }  // link_base frame in the world

  // Joint state (from Bullet).
  ArmJoints q() const;
  ArmJoints qd() const;
  // Finger proximal joint angles (rad), fingers 1..3 as indices 0..2.
  Eigen::Vector3d finger_angles() const;
  Eigen::Vector3d finger_tip_angles() const;

  // Frames from Bullet's link transforms, in the world: any URDF link ("link_3", "end_effector", ...).
  Eigen::Isometry3d link_pose(const std::string& link) const;
  Eigen::Isometry3d end_effector_pose() const { return link_pose("end_effector"); }
  // Entity id of a visible link, 0 if none.
  int link_entity(const std::string& link) const;
  const std::vector<int>& link_entities() const { return link_entity_ids_; }

  // Teleports the arm (set-up only, before an execution starts): joints, zero velocity, targets there.
  void reset_joints(const ArmJoints& q, double finger_angle = 0.0);
  // The motors follow this trajectory from now on (replacing any other); the final point is then held.
  void follow(const JointTrajectory& trajectory);
  // Convenience: a straight joint-space move to `target` at `speed` of the velocity limits.
  void move_to(const ArmJoints& target, double speed = 0.5);
  bool trajectory_done() const;
  ArmJoints setpoint() const { return setpoint_; }

  // Finger command: proximal set-point in [0, 1.51] rad (0 open, ~1.3 closed on nothing); moves at the
  // joints' velocity limit; closing force is the finger_force option.
  void set_fingers(double angle);
  double finger_command() const { return finger_target_; }
  bool fingers_settled() const;  // finger set-point reached and fingers no longer moving

  GraspState grasp() const;
  void set_grasp_assist(bool enabled) { options_.grasp_assist = enabled; }

  // Visual shapes of every link with its world pose and entity id (appended to `out`).
  void visuals(std::vector<VisualInstance>& out) const;

  // Called by World::step around each Bullet step.
  void before_step(double dt);
  void after_step(double dt);

  btMultiBody& multibody() { return *body_; }

 private:
  struct LinkInfo {
    int description_link = -1;  // index into robot_.links
    int mb_link = -2;           // -1 base, >= 0 multibody link, -2 frame only (fixed, massless)
    Eigen::Isometry3d in_carrier = Eigen::Isometry3d::Identity();  // frame-only links: pose in the carrier link
    int carrier = -1;            // description link index that carries this frame
    Eigen::Vector3d com = Eigen::Vector3d::Zero();
    int entity_id = 0;
    std::vector<VisualShape> shapes;
    std::vector<Eigen::Isometry3f> shape_origins;
  };

  void build_multibody();
  void add_colliders();
  Eigen::Isometry3d link_pose_by_index(int description_link) const;
  void update_grasp(double dt);
  void release_grasp();
  bool try_grasp();

  World& world_;
  ArmOptions options_;
  RobotDescription robot_;
  ArmKinematics kinematics_;
  Eigen::Isometry3d base_pose_;
  std::unique_ptr<btMultiBody> body_;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints_;  // motors and joint limits
  std::vector<LinkInfo> links_;        // per description link
  std::vector<int> arm_mb_links_;      // multibody link of each of the 6 arm joints
  std::vector<int> finger_mb_links_;   // proximal 1..3
  std::vector<int> tip_mb_links_;      // distal 1..3
  int hand_mb_link_ = -1;              // link_6
  std::vector<btMultiBodyJointMotor*> arm_motors_, finger_motors_, tip_motors_;
  std::vector<btMultiBodyConstraint*> finger_couplings_;
  std::vector<int> link_entity_ids_;

  JointTrajectory trajectory_;
  double trajectory_time_ = 0.0;
  ArmJoints setpoint_ = ArmJoints::Zero();
  double finger_target_ = 0.0;
  double finger_setpoint_ = 0.0;

  std::unique_ptr<btMultiBodyFixedConstraint> grasp_constraint_;
  btRigidBody* grasped_ = nullptr;
  Eigen::Vector3d grasp_finger_angles_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d grasp_tip_angles_ = Eigen::Vector3d::Zero();
  int grasp_overload_steps_ = 0;
  Eigen::Isometry3d grasp_object_in_hand_ = Eigen::Isometry3d::Identity();  // hand (COM) frame
  const char* last_release_ = "";
  int releases_ = 0;
  btRigidBody* grasp_candidate_ = nullptr;
  int grasp_contact_steps_ = 0;
};

}  // namespace h2rat::sim
