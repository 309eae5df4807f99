// Where every execution starts, and the nominal one. The nominal run, each of the sixteen cases and each
// avoidance episode start alike: the scene for (scenario, seed) in a world stepping at kStepSeconds, the arm
// put at a seeded ready pose (the hand over the work area, so that no run spends simulated seconds unfolding
// from Home), kReadySettleSeconds of physics. Then a Plan runs (PlanRunner) while a TaskMonitor watches every
// step, the world comes to rest for kRestSeconds and the monitor judges the final state.
//
// The nominal tasks (nominal_pick_place):
//   kitchen: grasp the water cup from above, carry it upright, put it down in front of the person, within
//            their reach, to the right of the plate (as the person sees it), let go and withdraw;
//   factory: pick the defective gear from the conveyor and drop it into the red bin.
#pragma once

#include <cstdint>
#include <functional>

#include "sim/cases/constants.h"
#include "sim/cases/judge.h"
#include "sim/cases/plan.h"
#include "sim/scene/scene_view.h"

namespace h2rat::sim::scene::parts {
class Rng;
}

namespace h2rat::sim::cases {

// The scene for (scenario, seed) with the arm, in a world stepping at kStepSeconds with kSolverIterations.
scene::SceneWorld make_task_world(scene::Scenario scenario, std::uint32_t seed,
                                  scene::Props props = scene::Props::none);

// make_task_world with the arm at a ready pose drawn from `rng` (which the caller may go on drawing from),
// stepped kReadySettleSeconds.
scene::SceneWorld start_task(scene::Scenario scenario, std::uint32_t seed, scene::parts::Rng& rng,
                             scene::Props props = scene::Props::none);

// The seed of the draws of one execution: scene seed, which execution (a case's index; the nominal run's is
// kNominalIndex), which variation of it.
std::uint32_t execution_seed(std::uint32_t seed, std::uint32_t index, std::uint32_t variation);
constexpr std::uint32_t kNominalIndex = 1000;

// kRestSeconds of steps after a plan, each observed by the monitor and followed by `after_step` (if any);
// with `watched`, up to kLongerRestSeconds more while that body still moves faster than kStillSpeed (a gear
// rattling in the bin is judged once it lies still).
void come_to_rest(World& world, TaskMonitor& monitor, const std::function<void()>& after_step = {},
                  const btRigidBody* watched = nullptr);

struct TaskRunOptions {
  double max_time = kMaxRunSeconds;  // simulated seconds of the plan
  // Called with the world at the start and then every `frame_interval` simulated seconds until it has come
  // to rest (a video, a controller's camera).
  std::function<void(const World&, const scene::SceneLayout&)> on_frame;
  double frame_interval = 1.0 / 30.0;
};

// Starts the task for (scenario, seed) as the nominal run does, runs the plan `make_plan` makes for its
// layout to the end, lets the world come to rest and judges it. `measured` also holds "scenario", "seed",
// "sim_seconds" (the whole run's simulated time) and, when an action could not be planned, "plan_stopped".
Judgement run_plan(scene::Scenario scenario, std::uint32_t seed,
                   const std::function<Plan(const scene::SceneLayout&)>& make_plan, const TaskRunOptions& options = {});

// The nominal execution, run and judged: what the cases' "fails when left alone" is measured against.
Judgement run_nominal(scene::Scenario scenario, std::uint32_t seed, const TaskRunOptions& options = {});

}  // namespace h2rat::sim::cases
