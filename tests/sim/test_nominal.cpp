// Nominal executions on a few seeds (the 20-seed sweep is test_nominal_slow.cpp), and the judgement
// failing when the same script is perturbed: put down on the plate, dropped beside the red bin.
#include <gtest/gtest.h>

#include "sim/scene/nominal.h"
#include "sim/scene/scene_view.h"

namespace h2rat::sim::scene {
namespace {

TEST(Nominal, KitchenSucceedsByThePhysics) {
  for (std::uint32_t seed : {3u, 11u}) {
    const Judgement j = run_nominal(Scenario::kitchen, seed);
    EXPECT_TRUE(j.success) << "seed " << seed << ": " << j.reason << "\n" << j.state.dump();
    EXPECT_LT(j.state["max_tilt_while_held_deg"].get<double>(), 10.0);
  }
}

TEST(Nominal, FactorySucceedsByThePhysics) {
  for (std::uint32_t seed : {3u, 11u}) {
    const Judgement j = run_nominal(Scenario::factory, seed);
    EXPECT_TRUE(j.success) << "seed " << seed << ": " << j.reason << "\n" << j.state.dump();
  }
}

// The script's place poses replaced: the physics then ends elsewhere, and the judge says so.
Script moved_release(Script s, const Eigen::Vector3d& offset) {
  for (Phase& p : s.phases) {
    if (p.name == "carry" || p.name == "lower" || p.name == "retreat") {
      for (Eigen::Isometry3d& pose : p.poses) pose.translation() += offset;
    }
  }
  return s;
}

TEST(Nominal, CupPutOnThePlateFails) {
  SceneWorld s = make_scene_world(Scenario::kitchen, 5);
  s.world->step(0.5);
  const Eigen::Vector3d target = s.layout.place("cup_target").position, plate = s.layout.place("plate").position;
  Script script = moved_release(kitchen_nominal_script(s.layout, *s.world),
                                Eigen::Vector3d(plate.x() - target.x(), plate.y() - target.y(), plate.z() - target.z()));
  const Judgement j = run_script(s.layout, *s.world, script);
  EXPECT_FALSE(j.success) << j.state.dump();
  EXPECT_TRUE(j.state["grasped_during_run"].get<bool>());
}

TEST(Nominal, GearDroppedBesideTheBinFails) {
  SceneWorld s = make_scene_world(Scenario::factory, 5);
  s.world->step(0.5);
  // Released 16 cm beyond the bin, towards the conveyor: the gear lands on the bench, not in the bin.
  const Script script = moved_release(factory_nominal_script(s.layout, *s.world), Eigen::Vector3d(0.16, 0.0, 0.0));
  const Judgement j = run_script(s.layout, *s.world, script);
  EXPECT_FALSE(j.success) << j.state.dump();
  EXPECT_GT(j.state["distance_to_red_bin_centre_m"].get<double>(), 0.067);
}

}  // namespace
}  // namespace h2rat::sim::scene
