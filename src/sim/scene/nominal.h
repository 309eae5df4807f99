// Scripted executions of the two tasks, run by the physics, and their judgement from the final physical
// state. A Script is a list of phases (hand motions through world-frame poses, finger commands, waits);
// the ScriptRunner plans each motion when its phase starts, from the arm's actual joints, and then only
// the motors move the arm. Nothing moves an object but the physics. The abnormal executions (issue 6) are
// perturbed copies of these scripts: change a phase's poses, speed or finger command, insert or drop phases.
//
// Nominal tasks:
//   kitchen: grasp the water cup from above, carry it upright, put it down in front of the person, within
//            their reach, to the right of the plate (as the person sees it), let go and withdraw;
//   factory: pick the defective gear from the conveyor and drop it into the red bin.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "sim/physics/arm.h"
#include "sim/physics/planner.h"
#include "sim/physics/world.h"
#include "sim/scene/scene.h"

namespace h2rat::sim::scene {

struct Phase {
  enum class Kind { move, fingers, wait };
  Kind kind = Kind::wait;
  std::string name;                       // "approach", "descend", "close", "lift", "carry", ...
  std::vector<Eigen::Isometry3d> poses;   // move: end_effector poses in the world, straight hand segments
  bool joint_space_first = false;         // move: reach poses[0] by a joint-space move, then straight lines
  double speed = 0.5;                     // move: fraction of the joints' velocity limits
  double fingers = 0.0;                   // fingers: proximal finger set-point (rad)
  double duration = 0.0;                  // wait: seconds; fingers: the longest wait for them to settle
};

struct Script {
  std::vector<Phase> phases;
  std::string object;  // the entity the task is about ("water_cup", "gear_defective")
};

// Runs a script in a world: call advance() until it returns false.
class ScriptRunner {
 public:
  ScriptRunner(World& world, const PlannerOptions& planner_options, Script script);
  // Advances the physics by one step; returns false once the script has finished or failed.
  bool advance();
  bool finished() const { return index_ >= script_.phases.size(); }
  bool failed() const { return !failure_.empty(); }
  const std::string& failure() const { return failure_; }  // e.g. "carry: segment 0: unreachable pose ..."
  int phase_index() const { return static_cast<int>(index_); }
  const Phase* current_phase() const { return finished() ? nullptr : &script_.phases[index_]; }
  const Script& script() const { return script_; }
  double phase_time() const { return phase_time_; }

 private:
  bool start_phase();

  World& world_;
  Arm& arm_;
  MotionPlanner planner_;
  Script script_;
  size_t index_ = 0;
  bool started_ = false;
  double phase_time_ = 0.0;
  std::string failure_;
};

// What was measured during a run, for the judgement (the water spills if the cup tilts, whatever the end).
struct RunLog {
  double max_object_tilt_held = 0.0;  // rad: the task object's largest tilt from upright while held
  double duration = 0.0;              // simulated seconds
  bool grasped = false;               // the task object was held at some point
};

struct Judgement {
  bool success = false;
  std::string reason;
  nlohmann::json state;  // measured final state (object pose, distances, tilt, ...)
};

// The nominal scripts for a scene set up with make_scene_world (the arm at its start pose).
Script kitchen_nominal_script(const SceneLayout& layout, const World& world);
Script factory_nominal_script(const SceneLayout& layout, const World& world);
Script nominal_script(const SceneLayout& layout, const World& world);
PlannerOptions planner_options_for(const SceneLayout& layout);

// Judgements from the physical state now.
Judgement judge_kitchen(const SceneLayout& layout, const World& world, const RunLog& log);
Judgement judge_factory(const SceneLayout& layout, const World& world, const RunLog& log);
Judgement judge(const SceneLayout& layout, const World& world, const RunLog& log);

// Runs a script to the end (plus a settle), calling on_frame every frame_interval of simulated time
// (for a video), and judges the result.
using FrameCallback = std::function<void(const World&, const SceneLayout&)>;
Judgement run_script(const SceneLayout& layout, World& world, Script script, const FrameCallback& on_frame = {},
                     double frame_interval = 1.0 / 30.0, RunLog* log = nullptr);

// The scene for (scenario, seed) with its nominal script, run and judged.
Judgement run_nominal(Scenario scenario, std::uint32_t seed, const FrameCallback& on_frame = {},
                      double frame_interval = 1.0 / 30.0);

// Tilt of a body's z axis from the world's vertical (rad).
double tilt_from_upright(const Eigen::Isometry3d& pose);

}  // namespace h2rat::sim::scene
