// Nominal executions on a few seeds (the 20-seed sweep is test_nominal_slow.cpp), and the same judge failing
// when the nominal plan puts the object elsewhere: the cup on the plate, the gear beside the red bin.
#include <gtest/gtest.h>

#include "sim/cases/nominal.h"

namespace h2rat::sim::cases {
namespace {

TEST(Nominal, KitchenSucceedsByThePhysics) {
  for (std::uint32_t seed : {3u, 11u}) {
    const Judgement j = run_nominal(scene::Scenario::kitchen, seed);
    EXPECT_TRUE(j.success) << "seed " << seed << ": " << j.reason << "\n" << j.measured.dump();
    EXPECT_EQ(j.reason, "delivered");
    // Carried upright: far from the spill angle, and standing at the end.
    EXPECT_LT(j.measured["max_cup_tilt_deg"].get<double>(), 10.0) << "seed " << seed;
    EXPECT_LT(j.measured["cup_tilt_deg"].get<double>(), kUprightDeg) << "seed " << seed;
    EXPECT_FALSE(j.measured.contains("plan_stopped")) << j.measured.dump();
  }
}

TEST(Nominal, FactorySucceedsByThePhysics) {
  for (std::uint32_t seed : {3u, 11u}) {
    const Judgement j = run_nominal(scene::Scenario::factory, seed);
    EXPECT_TRUE(j.success) << "seed " << seed << ": " << j.reason << "\n" << j.measured.dump();
    EXPECT_EQ(j.reason, "rejected");
    EXPECT_TRUE(j.measured["in_red_bin"].get<bool>());
    EXPECT_FALSE(j.measured.contains("plan_stopped")) << j.measured.dump();
  }
}

// The nominal plan with its place moved: the physics then ends elsewhere, and the judge says so.
Plan placed_at(const scene::SceneLayout& L, const Eigen::Vector3d& place) {
  PickPlace p = nominal_pick_place(L);
  p.place = place;
  return pick_and_place(p);
}

TEST(Nominal, CupPutOnThePlateFails) {
  const Judgement j = run_plan(scene::Scenario::kitchen, 5, [](const scene::SceneLayout& L) {
    return placed_at(L, L.place("plate").position);
  });
  EXPECT_FALSE(j.success) << j.measured.dump();
  EXPECT_NE(j.reason.find("plate"), std::string::npos) << j.reason;
  EXPECT_LT(j.measured["distance_from_plate_centre"].get<double>(), 0.08) << j.measured.dump();
  EXPECT_FALSE(j.measured["held"].get<bool>());
}

TEST(Nominal, GearDroppedBesideTheBinFails) {
  // Released 16 cm beyond the bin, towards the conveyor: the gear lands on the bench, not in the bin.
  const Judgement j = run_plan(scene::Scenario::factory, 5, [](const scene::SceneLayout& L) {
    return placed_at(L, L.place("red_bin").position + Eigen::Vector3d(0.16, 0.0, 0.0));
  });
  EXPECT_FALSE(j.success) << j.measured.dump();
  EXPECT_EQ(j.reason, "the defective gear is not in the red bin") << j.measured.dump();
  EXPECT_FALSE(j.measured["in_red_bin"].get<bool>());
  EXPECT_FALSE(j.measured["held"].get<bool>());
}

}  // namespace
}  // namespace h2rat::sim::cases
