#include "sim/cases/plan.h"

#include <algorithm>
#include <cmath>

#include "sim/physics/arm.h"

namespace h2rat::sim::cases {
namespace {

constexpr double kSettle = 0.1;  // s after a move's trajectory ends (the motors catch up)

ArmJoints velocity_limits(const Arm& arm) {
  ArmJoints v;
  for (int j = 0; j < kArmDof; ++j) v[j] = arm.kinematics().velocity_limit(j);
  return v;
}

}  // namespace

Action move_action(const std::string& label, std::vector<Eigen::Isometry3d> poses, double speed, bool joint_first,
                   bool check_table) {
  Action a;
  a.kind = Action::Kind::move;
  a.label = label;
  a.poses = std::move(poses);
  a.speed = speed;
  a.joint_first = joint_first;
  a.check_table = check_table;
  return a;
}

Action joint_move_action(const std::string& label, const ArmJoints& joints, double speed) {
  Action a;
  a.kind = Action::Kind::joint_move;
  a.label = label;
  a.joints = joints;
  a.speed = speed;
  return a;
}

Action fingers_action(const std::string& label, double angle, double seconds) {
  Action a;
  a.kind = Action::Kind::fingers;
  a.label = label;
  a.finger_angle = angle;
  a.seconds = seconds;
  return a;
}

Action wait_action(const std::string& label, double seconds) {
  Action a;
  a.kind = Action::Kind::wait;
  a.label = label;
  a.seconds = seconds;
  return a;
}

Plan pick_and_place(const PickPlace& p) {
  const Eigen::Vector3d grasp = p.pick + Eigen::Vector3d(0, 0, p.grasp_height);
  const Eigen::Vector3d above = grasp + Eigen::Vector3d(0, 0, p.approach_height);
  const Eigen::Vector3d lifted(grasp.x(), grasp.y(), p.carry_z);
  const Eigen::Vector3d over(p.place.x(), p.place.y(), p.carry_z);
  const Eigen::Vector3d release = p.place + Eigen::Vector3d(0, 0, p.release_height);
  Plan plan;
  plan.push_back(move_action("approach", {top_down_pose(above, p.yaw)}, p.speed, true));
  plan.push_back(move_action("descend", {top_down_pose(grasp, p.yaw)}, 0.6 * p.speed));
  plan.push_back(fingers_action("close", p.close_angle, 1.6));
  plan.push_back(move_action("lift", {top_down_pose(lifted, p.yaw)}, 0.6 * p.speed));
  plan.push_back(move_action("carry", {top_down_pose(over, p.yaw)}, p.speed));
  if (release.z() < p.carry_z - 0.005) plan.push_back(move_action("lower", {top_down_pose(release, p.yaw)}, 0.6 * p.speed));
  plan.push_back(fingers_action("open", 0.0, 1.0));
  plan.push_back(move_action("retreat", {top_down_pose(release + Eigen::Vector3d(0, 0, 0.10), p.yaw)}, p.speed));
  return plan;
}

PickPlace nominal_pick_place(const scene::SceneLayout& layout) {
  PickPlace p;
  const double top = layout.work_surface_z;
  if (layout.scenario == scene::Scenario::kitchen) {
    p.pick = layout.place("water_cup_start").position;
    p.place = layout.place("cup_target").position;
    p.grasp_height = kCupGraspHeight;
    p.release_height = kCupReleaseHeight;
    p.carry_z = top + kCarryAboveSurface;
  } else {
    p.pick = layout.place("defective_gear_start").position;
    const scene::Place& bin = layout.place("red_bin");
    p.place = bin.position;  // the opening at rim height: the gear drops in from above it
    p.grasp_height = kGearGraspHeight;
    p.release_height = kGearReleaseHeight;
    p.carry_z = std::max(bin.position.z() + kCarryAboveBin, top + kCarryAboveSurface);
  }
  // Fingers close across the line from the base to the object: a wrist posture the IK reaches everywhere.
  p.yaw = std::atan2(p.pick.y(), p.pick.x()) + 1.5707963267948966;
  return p;
}

MotionPlanner make_planner(const World& world, const scene::SceneLayout& layout) {
  PlannerOptions o;
  o.table_height = layout.work_surface_z;
  return MotionPlanner(world.arm()->kinematics(), world.arm()->base_pose(), o);
}

PlanRunner::PlanRunner(World& world, const scene::SceneLayout& layout)
    : world_(world), layout_(layout), planner_(make_planner(world, layout)) {}

bool PlanRunner::step(const std::function<bool()>& after_step, double max_time) {
  world_.step_once();
  if (world_.time() >= max_time) timed_out_ = true;
  if (after_step && after_step()) {
    stopped_ = true;
    return false;
  }
  return world_.time() < max_time;
}

std::string PlanRunner::run(const Plan& plan, const std::function<bool()>& after_step, double max_time) {
  Arm& arm = *world_.arm();
  stopped_ = false;
  PlannerOptions loose = planner_.options();
  loose.table_height = -10.0;  // deliberate moves into the table (the arm's links then hit it)
  const MotionPlanner unchecked(arm.kinematics(), arm.base_pose(), loose);
  for (const Action& a : plan) {
    label_ = a.label;
    switch (a.kind) {
      case Action::Kind::move:
      case Action::Kind::joint_move: {
        std::vector<ArmJoints> path;
        const ArmJoints start = arm.setpoint();
        if (a.kind == Action::Kind::joint_move) {
          path = {start, a.joints};
        } else if (a.poses.empty()) {
          return a.label + ": no posture found";
        } else {
          const MotionPlanner& planner = a.check_table ? planner_ : unchecked;
          std::string why;
          std::optional<std::vector<ArmJoints>> p;
          if (a.joint_first) {
            const std::vector<Eigen::Isometry3d> rest(a.poses.begin() + 1, a.poses.end());
            p = planner.plan(start, a.poses.front(), rest, &why);
          } else {
            p = planner.cartesian_path(start, a.poses, &why);
          }
          if (!p) return a.label + ": " + why;
          path = std::move(*p);
        }
        arm.follow(JointTrajectory(path, velocity_limits(arm), a.speed));
        while (!arm.trajectory_done()) {
          if (!step(after_step, max_time)) return stopped_ ? "" : "ran out of time in '" + a.label + "'";
        }
        const double end = world_.time() + kSettle;
        while (world_.time() < end) {
          if (!step(after_step, max_time)) return stopped_ ? "" : "ran out of time in '" + a.label + "'";
        }
        break;
      }
      case Action::Kind::fingers: {
        arm.set_fingers(a.finger_angle);
        const double end = world_.time() + a.seconds;
        const bool closing = a.finger_angle > 0.5;
        double held_since = -1;
        while (world_.time() < end) {
          if (!step(after_step, max_time)) return stopped_ ? "" : "ran out of time in '" + a.label + "'";
          // Closing: done a moment after the grasp holds; opening (or closing on nothing): once settled.
          if (closing && arm.grasp().holding) {
            if (held_since < 0) held_since = world_.time();
            if (world_.time() - held_since > 0.2) break;
          } else if (arm.fingers_settled() && world_.time() > end - a.seconds + 0.25) {
            break;
          }
        }
        break;
      }
      case Action::Kind::wait: {
        const double end = world_.time() + a.seconds;
        while (world_.time() < end) {
          if (!step(after_step, max_time)) return stopped_ ? "" : "ran out of time in '" + a.label + "'";
        }
        break;
      }
    }
  }
  label_ = "done";
  return timed_out_ ? "ran out of time in '" + label_ + "'" : "";
}

}  // namespace h2rat::sim::cases
