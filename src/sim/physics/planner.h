// A simple waypoint planner for the arm: the hand moves along straight lines between end_effector poses
// (world frame; positions interpolated linearly, orientations by slerp), sampled every `resolution` metres,
// each sample solved by IK seeded from the previous one so the joint path is continuous; a path is refused
// if any sample is unreachable, jumps in joint space, or brings the elbow, wrist or hand below the table
// clearance. Pick-and-place executions chain such segments: approach from above, descend, lift, carry high,
// descend, retreat.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "sim/physics/ik.h"
#include "sim/physics/kinematics.h"

namespace h2rat::sim {

struct PlannerOptions {
  double resolution = 0.01;          // m between IK samples along a segment
  double max_joint_jump = 0.25;      // rad between neighbouring samples (more = a wrist flip: refuse)
  double table_height = 0.0;         // world z of the surface the arm works above
  double link_clearance = 0.06;      // elbow and wrist origins stay this far above the table
  double hand_clearance = 0.015;     // end_effector origin stays this far above the table
  IkOptions ik;
};

class MotionPlanner {
 public:
  // `base_pose`: the arm's base (link_base) frame in the world.
  MotionPlanner(const ArmKinematics& kinematics, const Eigen::Isometry3d& base_pose, PlannerOptions options = {});

  // IK to a world-frame end_effector pose; nullopt if unreachable.
  std::optional<ArmJoints> solve(const Eigen::Isometry3d& world_pose, const ArmJoints& seed) const;
  // Joint waypoints from `start` through straight hand segments to each pose in turn (the first segment
  // starts at FK(start)). On failure returns nullopt and says why in `why`.
  std::optional<std::vector<ArmJoints>> cartesian_path(const ArmJoints& start,
                                                       const std::vector<Eigen::Isometry3d>& poses,
                                                       std::string* why = nullptr) const;
  // A joint-space move from `start` to IK(`pose`) (sampled, checked against the table), then straight hand
  // segments through `then`. Joint-space first because a straight hand line from an arbitrary start
  // posture may cross joint limits; the segments near objects are the straight ones.
  std::optional<std::vector<ArmJoints>> plan(const ArmJoints& start, const Eigen::Isometry3d& pose,
                                             const std::vector<Eigen::Isometry3d>& then = {},
                                             std::string* why = nullptr) const;
  // True if the configuration keeps elbow, wrist and hand above the table clearance.
  bool clear_of_table(const ArmJoints& q) const;

  Eigen::Isometry3d hand_pose(const ArmJoints& q) const { return base_ * kin_.tip_pose(q); }
  const PlannerOptions& options() const { return options_; }

 private:
  const ArmKinematics& kin_;
  Eigen::Isometry3d base_;
  PlannerOptions options_;
};

// A top-down grasp frame: end_effector z (the approach axis) pointing down, fingers closing along the
// horizontal direction at angle `yaw` (end_effector x), centred at `position`.
Eigen::Isometry3d top_down_pose(const Eigen::Vector3d& position, double yaw);

}  // namespace h2rat::sim
