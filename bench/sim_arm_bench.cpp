// Simulator physics speed (single-threaded: Bullet runs on one core): wall time per simulated second of
// (1) the JACO2 alone following a joint trajectory with fingers closing, and (2) the kitchen and factory
// scenes during their nominal executions (arm, contacts, grasp). Target: well under 1 s per simulated second.
//   build-*/bench/sim_arm_bench  (from the source root)
#include <benchmark/benchmark.h>

#include "sim/physics/arm.h"
#include "sim/physics/world.h"
#include "sim/cases/nominal.h"

namespace {

using namespace h2rat::sim;

void BM_ArmAloneOneSimulatedSecond(benchmark::State& state) {
  for (auto _ : state) {
    state.PauseTiming();
    World world;
    Arm& arm = world.add_arm(ArmOptions{});
    arm.move_to((ArmJoints() << 4.0, 2.2, 1.6, 3.6, 2.0, 0.5).finished(), 1.0);
    arm.set_fingers(1.0);
    state.ResumeTiming();
    world.step(1.0);
    benchmark::DoNotOptimize(arm.q());
  }
  state.SetLabel("wall time per simulated second (240 steps)");
}
BENCHMARK(BM_ArmAloneOneSimulatedSecond)->Unit(benchmark::kMillisecond);

void BM_NominalRun(benchmark::State& state) {
  const auto scenario = static_cast<scene::Scenario>(state.range(0));
  double simulated = 0.0;
  for (auto _ : state) {
    const cases::Judgement j = cases::run_nominal(scenario, 7);
    simulated += j.measured["sim_seconds"].get<double>();
    if (!j.success) state.SkipWithError(j.reason.c_str());
  }
  // Wall seconds per simulated second, over the whole run (scene set-up and planning included).
  state.counters["sim_s_per_run"] = simulated / state.iterations();
  state.counters["wall_per_sim_s"] =
      benchmark::Counter(simulated, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(scene::scenario_name(scenario));
}
BENCHMARK(BM_NominalRun)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
