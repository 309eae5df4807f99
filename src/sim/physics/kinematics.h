// Forward kinematics, Jacobian and joint limits of the arm's 6-joint chain (link_base -> end_effector),
// computed from the URDF description alone (no Bullet), so that it can be checked against Bullet's link
// transforms and against Kinova's DH table.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "sim/physics/robot_description.h"

namespace h2rat::sim {

constexpr int kArmDof = 6;
using ArmJoints = Eigen::Matrix<double, kArmDof, 1>;
using ArmJacobian = Eigen::Matrix<double, 6, kArmDof>;

class ArmKinematics {
 public:
  // Builds the chain from `base_link` to `tip_link`; throws std::runtime_error if it does not have exactly
  // six movable joints.
  explicit ArmKinematics(const RobotDescription& robot, const std::string& base_link = "link_base",
                         const std::string& tip_link = "end_effector");

  // Tip frame in the base link frame.
  Eigen::Isometry3d tip_pose(const ArmJoints& q) const;
  // Frames of every link along the chain in the base frame: base first (identity), tip last.
  std::vector<Eigen::Isometry3d> chain_frames(const ArmJoints& q) const;
  const std::vector<std::string>& chain_link_names() const { return chain_links_; }
  // Geometric Jacobian at the tip in the base frame: rows 0-2 linear velocity, rows 3-5 angular velocity.
  ArmJacobian jacobian(const ArmJoints& q) const;

  bool continuous(int joint) const { return continuous_[joint]; }
  double lower(int joint) const { return lower_[joint]; }  // -inf..inf for continuous joints
  double upper(int joint) const { return upper_[joint]; }
  double velocity_limit(int joint) const { return velocity_[joint]; }
  double effort_limit(int joint) const { return effort_[joint]; }
  const std::string& joint_name(int joint) const { return joint_names_[joint]; }
  bool within_limits(const ArmJoints& q, double tolerance = 1e-9) const;
  ArmJoints clamp(const ArmJoints& q) const;

 private:
  struct Step {
    Eigen::Isometry3d origin;  // joint frame in the previous link frame
    Eigen::Vector3d axis;
    int dof = -1;  // -1 for a fixed joint
  };
  std::vector<Step> steps_;
  std::vector<std::string> chain_links_;
  std::array<std::string, kArmDof> joint_names_;
  std::array<bool, kArmDof> continuous_{};
  std::array<double, kArmDof> lower_{}, upper_{}, velocity_{}, effort_{};
};

// URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll). Returns (roll, pitch, yaw), pitch in [-pi/2, pi/2].
Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& r);
Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy);
// Rotation error as an angle-axis vector taking `from` to `to` (world frame).
Eigen::Vector3d rotation_error(const Eigen::Matrix3d& from, const Eigen::Matrix3d& to);

}  // namespace h2rat::sim
