// Both nominal executions succeed by the physics on 20 seeds each (labelled slow: about a second each).
#include <chrono>
#include <cstdio>

#include <gtest/gtest.h>

#include "sim/cases/nominal.h"

namespace h2rat::sim::cases {
namespace {

void sweep(scene::Scenario scenario) {
  int ok = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::uint32_t seed = 0; seed < 20; ++seed) {
    const Judgement j = run_nominal(scenario, seed);
    EXPECT_TRUE(j.success) << scene::scenario_name(scenario) << " seed " << seed << ": " << j.reason << "\n"
                           << j.measured.dump();
    ok += j.success;
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s nominal: %d/20 seeds succeed, %.2f s wall per run\n", scene::scenario_name(scenario), ok, s / 20);
}

TEST(NominalSweep, KitchenTwentySeeds) { sweep(scene::Scenario::kitchen); }
TEST(NominalSweep, FactoryTwentySeeds) { sweep(scene::Scenario::factory); }

}  // namespace
}  // namespace h2rat::sim::cases
