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
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "sim/cases/constants.h"
#include "sim/physics/world.h"
#include "sim/scene/scene.h"

namespace h2rat::sim::cases {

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
  Judgement judge(const World& world) const;

  double max_cup_tilt() const { return max_cup_tilt_; }
  const std::string& arm_hit() const { return arm_hit_; }  // what an upper arm link touched first ("" none)

 private:
  bool is_upper_arm(int entity) const;
  bool is_obstacle(int entity) const;

  const scene::SceneLayout& layout_;
  std::vector<EntityKind> kinds_;     // by entity id
  std::vector<std::string> names_;    // by entity id
  std::vector<bool> upper_arm_;       // by entity id
  const btRigidBody* cup_ = nullptr;  // kitchen: the water cup
  double max_cup_tilt_ = 0.0;
  std::string arm_hit_;
};

}  // namespace h2rat::sim::cases
