#include "sim/cases/nominal.h"

#include <cmath>

#include <btBulletDynamicsCommon.h>

#include "sim/physics/arm.h"
#include "sim/scene/scene_parts.h"

namespace h2rat::sim::cases {
namespace {

using Eigen::Vector3d;

// The hand held over the work area (a seeded spot), fingers across the line to the task object.
ArmJoints ready_pose(const World& w, const scene::SceneLayout& L, scene::parts::Rng& rng) {
  const MotionPlanner planner = make_planner(w, L);
  const PickPlace p = nominal_pick_place(L);
  for (int k = 0; k < 8; ++k) {
    const Vector3d at(0.30 + rng.uniform(-0.04, 0.04), rng.uniform(-0.08, 0.08), L.work_surface_z + 0.32 + rng.uniform(-0.03, 0.03));
    if (auto q = planner.solve(top_down_pose(at, p.yaw), w.arm()->q())) return *q;
  }
  return w.arm()->q();
}

}  // namespace

scene::SceneWorld make_task_world(scene::Scenario scenario, std::uint32_t seed, scene::Props props) {
  World::Options physics;
  physics.time_step = kStepSeconds;
  physics.solver_iterations = kSolverIterations;
  return scene::make_scene_world(scenario, seed, true, physics, props);
}

scene::SceneWorld start_task(scene::Scenario scenario, std::uint32_t seed, scene::parts::Rng& rng,
                             scene::Props props) {
  scene::SceneWorld s = make_task_world(scenario, seed, props);
  s.world->arm()->reset_joints(ready_pose(*s.world, s.layout, rng));
  s.world->step(kReadySettleSeconds);
  return s;
}

std::uint32_t execution_seed(std::uint32_t seed, std::uint32_t index, std::uint32_t variation) {
  std::uint32_t h = seed * 0x9E3779B1u ^ (index + 1) * 0x85EBCA77u ^ (variation + 7) * 0xC2B2AE3Du;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  return h;
}

void come_to_rest(World& world, TaskMonitor& monitor, const std::function<void()>& after_step,
                  const btRigidBody* watched) {
  const long rest = std::lround(kRestSeconds / world.time_step());
  const long most = watched ? std::lround((kRestSeconds + kLongerRestSeconds) / world.time_step()) : rest;
  for (long k = 0; k < most; ++k) {
    if (k >= rest && watched->getLinearVelocity().length() < kStillSpeed) break;
    world.step_once();
    monitor.observe(world);
    if (after_step) after_step();
  }
}

Judgement run_plan(scene::Scenario scenario, std::uint32_t seed,
                   const std::function<Plan(const scene::SceneLayout&)>& make_plan, const TaskRunOptions& options) {
  scene::parts::Rng rng(execution_seed(seed, kNominalIndex, 0));
  scene::SceneWorld s = start_task(scenario, seed, rng);
  World& w = *s.world;
  TaskMonitor monitor(w, s.layout);
  double next_frame = w.time();
  auto frame = [&] {
    if (options.on_frame && w.time() + 1e-9 >= next_frame) {
      options.on_frame(w, s.layout);
      next_frame += options.frame_interval;
    }
  };
  frame();
  PlanRunner runner(w, s.layout);
  const std::string error = runner.run(make_plan(s.layout), [&] {
    monitor.observe(w);
    frame();
    return false;
  }, w.time() + options.max_time);
  come_to_rest(w, monitor, frame);
  Judgement j = monitor.judge(w);
  if (!error.empty()) j.measured["plan_stopped"] = error;
  j.measured["scenario"] = scene::scenario_name(scenario);
  j.measured["seed"] = seed;
  j.measured["sim_seconds"] = w.time();
  return j;
}

Judgement run_nominal(scene::Scenario scenario, std::uint32_t seed, const TaskRunOptions& options) {
  return run_plan(scenario, seed, [](const scene::SceneLayout& L) { return pick_and_place(nominal_pick_place(L)); },
                  options);
}

}  // namespace h2rat::sim::cases
