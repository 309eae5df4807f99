// The catalogue of corrections for failure avoidance, and their execution from the physical state at the
// reminder moment.
//
// The robot's executor holds an INTENT: which object it picks (or which spot it reaches into), where it puts it
// down, and how it handles it; in an abnormal case one part of that intent is wrong (the case's perturbation:
// a wrong object or spot, or a wrong way of handling: pushing from the side, a rolled wrist, a rotated hand,
// a dropped elbow, fingers that open mid-way). A correction names one part and sets it right:
//   - if the intent has nothing wrong there ("lift instead of pushing" while the hand is carrying), the
//     correction asks for what the robot already does: the robot carries on with its plan, as if uncorrected;
//   - otherwise the robot stops where it is and re-plans the rest of the task from the physical state now
//     (IK, straight hand segments, joint moves, a real grasp of the object where it lies now: no teleport).
// A wrong correction may still change something (put the cup to the right of the plate when it was out of
// reach): that re-plan runs too, and the judge decides.
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/cases/cases.h"

namespace h2rat::sim::avoid {

// The fixed list, in table order (model files carry the names; the avoid command maps by name).
const std::vector<std::string>& correction_names();
int correction_index(const std::string& name);  // -1 when unknown
// The correction that fixes a case's perturbation (one per case; several cases share one).
int oracle_correction(const std::string& case_id);

// Ways of handling that the perturbed executors get wrong.
enum class Handling { pushes_from_side, rolls_wrist, opens_midway, hand_rotated, elbow_low };

struct Intent {
  scene::Scenario scenario = scene::Scenario::kitchen;
  std::string pick_object;  // "" = reaching into an empty spot (pick_spot)
  Eigen::Vector3d pick_spot = Eigen::Vector3d::Zero();
  Eigen::Vector3d place = Eigen::Vector3d::Zero();  // where the object's base goes (factory: a bin's rim centre)
  std::set<Handling> wrong_handling;
};

// What the case's executor intends, read at its reminder moment: the case's own plan (the robot knows what it
// was doing) located with the moment's physical state (where its hand is, which wrong object or spot).
Intent intent_at_moment(const cases::CaseInfo& info, const cases::CaseResult& result, const World& world,
                        const scene::SceneLayout& layout);

// The intent after `correction`; nullopt when the correction changes nothing (see above).
std::optional<Intent> apply_correction(int correction, const Intent& intent, const World& world,
                                       const scene::SceneLayout& layout);

// Intent cases: the correction that takes a candidate. An object candidate (K-I1's drinks, F-I1's gears):
// switch to that object; a place candidate (K-I2's spots, F-I2's bins): put the held object there. nullopt
// when it is what the robot already goes for.
std::optional<Intent> apply_candidate(const cases::Candidate& candidate, const Intent& intent,
                                      const scene::SceneLayout& layout);

// The candidate the attention lands on: the one whose own truth map's human region (its regions at or above
// half the map's maximum, the attention metric's region) holds the most attention mass; ties go to the
// smaller index; -1 when there is no candidate with a region.
int attended_candidate(const std::array<float, 196>& attention, const std::vector<std::array<double, 196>>& maps);

struct Recovery {
  std::string plan_error;  // a step that could not be planned (the run then stops; the judge still judges)
  std::vector<std::string> steps;  // what was executed, for logs
};

// Executes `intent` (which must have no wrong handling) from the world's state now: stop, let things settle,
// back off, pick the object where it lies now (or keep it if held), carry it, put it down, let go, withdraw.
// `after_step` runs after every world step (feed the monitor, record frames). Never past `max_time` (world).
Recovery execute_intent(World& world, const scene::SceneLayout& layout, const Intent& intent,
                        const std::function<void()>& after_step, double max_time);

}  // namespace h2rat::sim::avoid
