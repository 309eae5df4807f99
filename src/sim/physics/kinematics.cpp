#include "sim/physics/kinematics.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace h2rat::sim {

ArmKinematics::ArmKinematics(const RobotDescription& robot, const std::string& base_link,
                             const std::string& tip_link) {
  const int base = robot.link_index(base_link);
  int link = robot.link_index(tip_link);
  if (base < 0 || link < 0) throw std::runtime_error("arm kinematics: no link " + (base < 0 ? base_link : tip_link));
  std::vector<int> joints;  // tip to base
  std::vector<std::string> links{robot.links[link].name};
  while (link != base) {
    const int j = robot.links[link].parent_joint;
    if (j < 0) throw std::runtime_error("arm kinematics: " + tip_link + " is not below " + base_link);
    joints.push_back(j);
    link = robot.joints[j].parent_link;
    links.push_back(robot.links[link].name);
  }
  chain_links_.assign(links.rbegin(), links.rend());
  int dof = 0;
  for (auto it = joints.rbegin(); it != joints.rend(); ++it) {
    const JointDescription& jd = robot.joints[*it];
    Step s{jd.origin, jd.axis, -1};
    if (jd.movable()) {
      if (dof >= kArmDof) throw std::runtime_error("arm kinematics: more than 6 movable joints to " + tip_link);
      s.dof = dof;
      joint_names_[dof] = jd.name;
      continuous_[dof] = jd.type == JointDescription::Type::continuous;
      lower_[dof] = continuous_[dof] ? -std::numeric_limits<double>::infinity() : jd.lower;
      upper_[dof] = continuous_[dof] ? std::numeric_limits<double>::infinity() : jd.upper;
      velocity_[dof] = jd.velocity;
      effort_[dof] = jd.effort;
      ++dof;
    }
    steps_.push_back(s);
  }
  if (dof != kArmDof) throw std::runtime_error("arm kinematics: expected 6 movable joints, found " + std::to_string(dof));
}

std::vector<Eigen::Isometry3d> ArmKinematics::chain_frames(const ArmJoints& q) const {
  std::vector<Eigen::Isometry3d> frames{Eigen::Isometry3d::Identity()};
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (const Step& s : steps_) {
    t = t * s.origin;
    if (s.dof >= 0) t = t * Eigen::AngleAxisd(q[s.dof], s.axis);
    frames.push_back(t);
  }
  return frames;
}

Eigen::Isometry3d ArmKinematics::tip_pose(const ArmJoints& q) const {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (const Step& s : steps_) {
    t = t * s.origin;
    if (s.dof >= 0) t = t * Eigen::AngleAxisd(q[s.dof], s.axis);
  }
  return t;
}

ArmJacobian ArmKinematics::jacobian(const ArmJoints& q) const {
  ArmJacobian jac = ArmJacobian::Zero();
  std::array<Eigen::Vector3d, kArmDof> axis_w, origin_w;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (const Step& s : steps_) {
    t = t * s.origin;
    if (s.dof >= 0) {
      axis_w[s.dof] = t.linear() * s.axis;  // the axis is the same before and after the joint's rotation
      origin_w[s.dof] = t.translation();
      t = t * Eigen::AngleAxisd(q[s.dof], s.axis);
    }
  }
  const Eigen::Vector3d tip = t.translation();
  for (int i = 0; i < kArmDof; ++i) {
    jac.block<3, 1>(0, i) = axis_w[i].cross(tip - origin_w[i]);
    jac.block<3, 1>(3, i) = axis_w[i];
  }
  return jac;
}

bool ArmKinematics::within_limits(const ArmJoints& q, double tolerance) const {
  for (int i = 0; i < kArmDof; ++i) {
    if (!std::isfinite(q[i])) return false;
    if (!continuous_[i] && (q[i] < lower_[i] - tolerance || q[i] > upper_[i] + tolerance)) return false;
  }
  return true;
}

ArmJoints ArmKinematics::clamp(const ArmJoints& q) const {
  ArmJoints out = q;
  for (int i = 0; i < kArmDof; ++i)
    if (!continuous_[i]) out[i] = std::min(upper_[i], std::max(lower_[i], q[i]));
  return out;
}

Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& r) {
  const double pitch = std::asin(std::max(-1.0, std::min(1.0, -r(2, 0))));
  double roll, yaw;
  if (std::abs(r(2, 0)) < 1.0 - 1e-9) {
    roll = std::atan2(r(2, 1), r(2, 2));
    yaw = std::atan2(r(1, 0), r(0, 0));
  } else {  // gimbal lock: put everything in yaw
    roll = 0.0;
    yaw = std::atan2(-r(0, 1), r(1, 1));
  }
  return {roll, pitch, yaw};
}

Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d rotation_error(const Eigen::Matrix3d& from, const Eigen::Matrix3d& to) {
  const Eigen::AngleAxisd aa(to * from.transpose());
  return aa.angle() * aa.axis();
}

}  // namespace h2rat::sim
