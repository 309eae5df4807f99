// Whether a pick-and-place execution did its task, judged from the physics alone: what the bodies did while it
// ran (the monitor watches every step) and where they rest at the end. The same judgement applies to the
// nominal run and to every abnormal case, so "left alone, the case fails" means exactly "this judge says no".
//
// Kitchen (bring the water to the person): the water cup stands upright, released and at rest, on the table
// inside the person's reach, to the right of the plate as the person sees it (+y of it) and not on it; it never
// tilted past the spill angle (water would have left the cup); no arm link above the hand (link_2..link_5)
// touched the table, the person or their chair.
// Factory (reject the defective gear): the defective gear rests inside the red bin, released; no good gear
// ended up in a bin; no arm link above the hand touched the bench, the conveyor or a bin.
//
// That is the scene's own task (scene_task). An intent case's person wants something else of the same scene
// (cases.h, intended_task): another drink brought to them, the cup put down at another spot, another gear in
// the red bin, the gear in another bin. One judge reads them all; a Task names the object and where it goes.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/cases/constants.h"
#include "sim/physics/world.h"
#include "sim/scene/scene.h"

namespace h2rat::sim::cases {

// What an execution must achieve: which object, and where it must end.
struct Task {
  std::string object = "water_cup";  // the body to deliver (kitchen) or to reject (factory)
  std::string noun = "cup";          // how the judgement's reasons name it: "cup", "mug", "blue defective gear"
  // "" (kitchen): inside the person's reach, right of the plate. Otherwise a layout place: a disc on a surface
  // the object must stand on (kitchen: "tray_top", "bottle_side", "cup_target"), or the bin it must lie in
  // (factory: "red_bin", "blue_bin", ...).
  std::string place;
  std::string where;  // the place in words, for the reasons ("on the tray"); "" for the person's reach
};

// The scene's own task: the water cup to the person; the defective gear into the red bin.
Task scene_task(scene::Scenario scenario);

struct Judgement {
  bool success = false;
  std::string reason;       // the first failed condition, or "delivered" / "rejected"
  nlohmann::json measured;  // the final state the judgement read
};

// Tilt of a body's z axis from the world's vertical, degrees.
double tilt_degrees(const Eigen::Isometry3d& pose);

class TaskMonitor {
 public:
  TaskMonitor(const World& world, const scene::SceneLayout& layout);
  // Call after every world step (cheap: one pose read and the contact manifolds).
  void observe(const World& world);
  // Judged against the scene's own task, or against `task`.
  Judgement judge(const World& world) const;
  Judgement judge(const World& world, const Task& task) const;

  // The largest tilt so far of an object that holds water (the water cup, the glass), degrees; 0 for others.
  double max_tilt(const std::string& object) const;
  const std::string& arm_hit() const { return arm_hit_; }  // what an upper arm link touched first ("" none)

 private:
  bool is_upper_arm(int entity) const;
  bool is_obstacle(int entity) const;
  void judge_kitchen(const World& world, const Task& task, Judgement& j) const;
  void judge_factory(const World& world, const Task& task, Judgement& j) const;

  const scene::SceneLayout& layout_;
  std::vector<EntityKind> kinds_;     // by entity id
  std::vector<std::string> names_;    // by entity id
  std::vector<bool> upper_arm_;       // by entity id
  // Every object that holds water (its water would leave it when tilted), with its largest tilt so far: any of
  // them may be the one a task delivers.
  struct WaterHolder {
    std::string name;
    const btRigidBody* body;
    double max_tilt;
  };
  std::vector<WaterHolder> water_;
  std::string arm_hit_;
};

}  // namespace h2rat::sim::cases
