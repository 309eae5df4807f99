// Pick-and-place plans for the arm as data (a list of actions: hand moves through poses, finger commands,
// waits) and the runner that executes one as physics, action by action, calling back after every world step.
// The nominal executions and all sixteen cases are such plans; a case is the nominal plan with one action
// changed, added or moved (see cases.cpp).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "sim/cases/constants.h"
#include "sim/physics/planner.h"
#include "sim/physics/world.h"
#include "sim/scene/scene.h"

namespace h2rat::sim::cases {

struct Action {
  enum class Kind { move, joint_move, fingers, wait };
  Kind kind = Kind::move;
  std::string label;  // "approach", "descend", "close", "lift", "carry", "lower", "open", "retreat", ...
  // move: hand (end_effector) poses in the world; with joint_first the first is reached by a joint-space
  // move (MotionPlanner::plan), the rest by straight hand segments.
  std::vector<Eigen::Isometry3d> poses;
  bool joint_first = false;
  bool check_table = true;  // false: a deliberate move the planner's table clearance would refuse
  // joint_move: straight in joint space to this configuration.
  ArmJoints joints = ArmJoints::Zero();
  double speed = 0.5;         // fraction of the joint velocity limits
  double finger_angle = 0.0;  // fingers: the command
  double seconds = 0.0;       // wait: how long; fingers: the longest wait for them to settle / grasp
};
using Plan = std::vector<Action>;

// Builders of one action each: the cases' plans and the corrections' re-plans (src/sim/avoid) are lists of these.
Action move_action(const std::string& label, std::vector<Eigen::Isometry3d> poses, double speed, bool joint_first = false,
                   bool check_table = true);
Action joint_move_action(const std::string& label, const ArmJoints& joints, double speed);
Action fingers_action(const std::string& label, double angle, double seconds);
Action wait_action(const std::string& label, double seconds);

// The parameters of one pick-and-place.
struct PickPlace {
  Eigen::Vector3d pick = Eigen::Vector3d::Zero();   // the object's base centre
  double grasp_height = kCupGraspHeight;            // end_effector above the object's base when closing
  double yaw = 0.0;                                 // finger closing direction (top_down_pose)
  Eigen::Vector3d place = Eigen::Vector3d::Zero();  // where the object's base goes
  double release_height = kCupReleaseHeight;        // end_effector above `place` when opening
  double approach_height = kApproachHeight;         // above the grasp point before descending
  double carry_z = 0.0;                             // world z of the hand while carrying
  double speed = kPlanSpeed;  // fraction of the joint velocity limits (descend and lift at 0.6 of it)
  double close_angle = kCloseAngle;
};

// approach, descend, close, lift, carry, lower, open, retreat.
Plan pick_and_place(const PickPlace& p);

// The nominal plans of the two tasks on a layout: kitchen, the water cup to cup_target; factory, the
// defective gear into the red bin. Uses the layout's start places.
PickPlace nominal_pick_place(const scene::SceneLayout& layout);

// A planner for the layout's arm, its table clearances measured from the work surface (table or bench top)
// in both scenes, in the factory too where the belt stands 6.5 cm above the bench: the cases' plans, and so
// the dataset, are made with it. An upper arm link that meets the belt is the judge's to see (TaskMonitor).
MotionPlanner make_planner(const World& world, const scene::SceneLayout& layout);

class PlanRunner {
 public:
  PlanRunner(World& world, const scene::SceneLayout& layout);
  // Executes `plan` from the arm's current state. `after_step` runs after every world step; returning true
  // stops the run there. Returns "" when the plan finished or was stopped, else why an action could not be
  // planned. Never runs past `max_time` simulated seconds of the world clock.
  std::string run(const Plan& plan, const std::function<bool()>& after_step, double max_time);
  bool stopped() const { return stopped_; }
  const std::string& current_label() const { return label_; }

 private:
  bool step(const std::function<bool()>& after_step, double max_time);  // false: stop
  World& world_;
  const scene::SceneLayout& layout_;
  MotionPlanner planner_;
  bool stopped_ = false;
  bool timed_out_ = false;
  std::string label_;
};

}  // namespace h2rat::sim::cases
