// Failure avoidance on intent cases, the fast parts: what the person wanted as a judge's task, the judge on
// end states set by hand (no simulation: the objects are put where a run would leave them), the correction
// that takes a candidate, and which candidate the attention lands on (docs/avoidance.md, "Intent episodes").
#include <gtest/gtest.h>

#include <btBulletDynamicsCommon.h>

#include "sim/avoid/corrections.h"
#include "sim/cases/cases.h"
#include "sim/physics/arm.h"
#include "sim/scene/scene_meshes.h"
#include "sim/scene/scene_view.h"

namespace {

using namespace h2rat::sim;
using Eigen::Vector3d;

// Puts an object's body at `at` (upright, still), as a run that left it there would.
void put(World& w, const std::string& name, const Vector3d& at) {
  btRigidBody* b = w.find_body(name);
  ASSERT_NE(b, nullptr) << name;
  btTransform t;
  t.setIdentity();
  t.setOrigin(btVector3(at.x(), at.y(), at.z()));
  b->setWorldTransform(t);
  b->setLinearVelocity(btVector3(0, 0, 0));
  b->setAngularVelocity(btVector3(0, 0, 0));
}

// A cup-bodied drink standing with its base at `base`.
void stand(World& w, const std::string& name, const Vector3d& base) {
  put(w, name, base + Vector3d(0, 0, 0.5 * scene::meshes::kCupHeight));
}

cases::Candidate object(const std::string& entity, const std::string& kind, const std::string& colour) {
  return {entity, kind, colour, "", {}, ""};
}
cases::Candidate place(const std::string& entity, const std::string& kind, const std::string& colour,
                       const std::string& description, const std::string& at) {
  return {entity, kind, colour, description, {}, at};
}

TEST(AvoidIntent, TheTaskIsWhatThePersonWanted) {
  const cases::Task kitchen = cases::scene_task(scene::Scenario::kitchen), factory = cases::scene_task(scene::Scenario::factory);
  EXPECT_EQ(kitchen.object, "water_cup");
  EXPECT_TRUE(kitchen.place.empty());
  EXPECT_EQ(factory.object, "gear_defective");
  EXPECT_EQ(factory.place, "red_bin");
  const cases::Task mug = cases::intended_task(cases::find_case("K-I1"), object("mug", "mug", "blue"));
  EXPECT_EQ(mug.object, "mug");
  EXPECT_TRUE(mug.place.empty());  // to the person, as the water cup
  const cases::Task tray = cases::intended_task(cases::find_case("K-I2"), place("tray", "tray", "red", "on the tray", "tray_top"));
  EXPECT_EQ(tray.object, "water_cup");
  EXPECT_EQ(tray.place, "tray_top");
  const cases::Task gear = cases::intended_task(cases::find_case("F-I1"), object("gear_3", "gear", "white"));
  EXPECT_EQ(gear.object, "gear_3");
  EXPECT_EQ(gear.place, "red_bin");
  const cases::Task bin = cases::intended_task(cases::find_case("F-I2"), place("blue_bin", "bin", "blue", "in the blue bin", "blue_bin"));
  EXPECT_EQ(bin.object, "gear_defective");
  EXPECT_EQ(bin.place, "blue_bin");
  EXPECT_THROW(cases::intended_task(cases::find_case("K-R1"), object("mug", "mug", "blue")), std::invalid_argument);
}

TEST(AvoidIntent, JudgeReadsTheIntendedDrinkAndSpot) {
  for (std::uint32_t seed : {1001u, 1003u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    scene::SceneWorld s = scene::make_scene_world(scene::Scenario::kitchen, seed, true, {}, scene::Props::drinks);
    World& w = *s.world;
    const scene::SceneLayout& L = s.layout;
    const cases::TaskMonitor monitor(w, L);
    const Vector3d target = L.place("cup_target").position;
    // K-I1: the mug brought to the person's place right of the plate is what a person who wanted it asked for;
    // for one who wanted the glass (still where it stood) it is not.
    stand(w, "mug", target);
    const cases::CaseInfo& k_i1 = cases::find_case("K-I1");
    const cases::Judgement mug = monitor.judge(w, cases::intended_task(k_i1, object("mug", "mug", "")));
    EXPECT_TRUE(mug.success) << mug.reason;
    const cases::Judgement glass = monitor.judge(w, cases::intended_task(k_i1, object("glass", "glass", "")));
    EXPECT_FALSE(glass.success);
    EXPECT_EQ(glass.reason, "the glass is out of the person's reach");
    // The scene's own task reads the water cup, which is still at its start.
    EXPECT_FALSE(monitor.judge(w).success);
  }
  for (std::uint32_t seed : {1001u, 1003u}) {
    SCOPED_TRACE("tray seed " + std::to_string(seed));
    scene::SceneWorld s = scene::make_scene_world(scene::Scenario::kitchen, seed, true, {}, scene::Props::tray);
    World& w = *s.world;
    const scene::SceneLayout& L = s.layout;
    const cases::TaskMonitor monitor(w, L);
    const cases::CaseInfo& k_i2 = cases::find_case("K-I2");
    const cases::Task on_tray = cases::intended_task(k_i2, place("tray", "tray", "red", "on the tray", "tray_top"));
    const cases::Task by_bottle =
        cases::intended_task(k_i2, place("bottle_side", "spot", "", "next to the bottle", "bottle_side"));
    stand(w, "water_cup", L.place("tray_top").position);
    EXPECT_TRUE(monitor.judge(w, on_tray).success) << monitor.judge(w, on_tray).reason;
    EXPECT_EQ(monitor.judge(w, by_bottle).reason, "the cup is not next to the bottle");
    stand(w, "water_cup", L.place("bottle_side").position);
    EXPECT_TRUE(monitor.judge(w, by_bottle).success) << monitor.judge(w, by_bottle).reason;
    EXPECT_EQ(monitor.judge(w, on_tray).reason, "the cup is not on the tray");
    // On the table beside the tray's disc height: not on the tray even when the centre is near.
    stand(w, "water_cup", L.place("tray_top").position - Vector3d(0, 0, 0.03));
    EXPECT_FALSE(monitor.judge(w, on_tray).success);
  }
}

TEST(AvoidIntent, JudgeReadsTheIntendedGearAndBin) {
  for (std::uint32_t seed : {1001u, 1003u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    scene::SceneWorld s = scene::make_scene_world(scene::Scenario::factory, seed, true, {}, scene::Props::bins);
    World& w = *s.world;
    const scene::SceneLayout& L = s.layout;
    const cases::TaskMonitor monitor(w, L);
    const std::string third = L.has_object("blue_bin") ? "blue_bin" : "yellow_bin";
    const std::string colour = L.object(third).colour;
    auto in_bin = [&](const std::string& bin) {
      const Vector3d rim = L.place(bin).position;
      return Vector3d(rim.x(), rim.y(), L.work_surface_z + 0.02);
    };
    const cases::CaseInfo& f_i2 = cases::find_case("F-I2");
    const cases::Task wanted = cases::intended_task(f_i2, place(third, "bin", colour, "in the " + colour + " bin", third));
    put(w, "gear_defective", in_bin(third));
    EXPECT_TRUE(monitor.judge(w, wanted).success) << monitor.judge(w, wanted).reason;
    // The scene's own task (the red bin) is not what this person wanted, and the judge says so.
    EXPECT_EQ(monitor.judge(w).reason, "the defective gear is in the " + colour + " bin");
    put(w, "gear_defective", in_bin("red_bin"));
    EXPECT_TRUE(monitor.judge(w).success) << monitor.judge(w).reason;
    EXPECT_EQ(monitor.judge(w, wanted).reason, "the defective gear is in the red bin");
  }
  for (std::uint32_t seed : {1001u, 1003u}) {
    SCOPED_TRACE("defects seed " + std::to_string(seed));
    scene::SceneWorld s = scene::make_scene_world(scene::Scenario::factory, seed, true, {}, scene::Props::defects);
    World& w = *s.world;
    const scene::SceneLayout& L = s.layout;
    const cases::TaskMonitor monitor(w, L);
    std::string other;  // another defective gear
    for (const scene::Place& p : L.places)
      if (p.name.rfind("defective_gear_", 0) == 0 && p.name != "defective_gear_start" && p.name != "defective_gear_defective")
        other = p.name.substr(10);
    ASSERT_FALSE(other.empty());
    const Vector3d rim = L.place("red_bin").position;
    put(w, other, Vector3d(rim.x(), rim.y(), L.work_surface_z + 0.02));
    const cases::CaseInfo& f_i1 = cases::find_case("F-I1");
    const cases::Judgement wanted = monitor.judge(w, cases::intended_task(f_i1, object(other, "gear", "white")));
    EXPECT_TRUE(wanted.success) << wanted.reason;
    const cases::Judgement first = monitor.judge(w, cases::intended_task(f_i1, object("gear_defective", "gear", "blue")));
    EXPECT_FALSE(first.success);
    EXPECT_EQ(first.reason, "the blue defective gear is not in the red bin");
    // Both in the bin: the one asked for is there, but so is one the person did not ask for now.
    put(w, "gear_defective", Vector3d(rim.x() + 0.03, rim.y() + 0.05, L.work_surface_z + 0.02));
    EXPECT_EQ(monitor.judge(w, cases::intended_task(f_i1, object(other, "gear", "white"))).reason,
              "another defective gear (gear_defective) is in a bin");
  }
}

TEST(AvoidIntent, ACandidateCorrectionSwitchesTheObjectOrThePlace) {
  const scene::SceneLayout L = scene::make_scene(scene::Scenario::kitchen, 1001, scene::Props::tray);
  avoid::Intent in;
  in.pick_object = "water_cup";
  in.place = L.place("bottle_side").position;
  const auto tray = avoid::apply_candidate(place("tray", "tray", "red", "on the tray", "tray_top"), in, L);
  ASSERT_TRUE(tray);
  EXPECT_EQ(tray->pick_object, "water_cup");
  EXPECT_EQ(tray->place, L.place("tray_top").position);
  EXPECT_FALSE(avoid::apply_candidate(place("bottle_side", "spot", "", "next to the bottle", "bottle_side"), in, L));
  const auto mug = avoid::apply_candidate(object("mug", "mug", "blue"), in, L);
  ASSERT_TRUE(mug);
  EXPECT_EQ(mug->pick_object, "mug");
  EXPECT_EQ(mug->place, in.place);
  EXPECT_FALSE(avoid::apply_candidate(object("water_cup", "cup", "white"), in, L));
}

TEST(AvoidIntent, TheAttentionLandsOnTheCandidateWhoseRegionHoldsMostOfIt) {
  std::vector<std::array<double, 196>> maps(3);
  maps[0].fill(0.0);
  maps[1].fill(0.0);
  maps[2].fill(0.0);
  maps[0][10] = 0.6, maps[0][11] = 0.4;  // regions 10, 11
  maps[1][50] = 0.5, maps[1][51] = 0.3, maps[1][52] = 0.2;  // regions 50, 51 (52 is under half the top)
  std::array<float, 196> a{};
  a[11] = 0.2f, a[52] = 0.5f, a[50] = 0.1f;  // 0.2 on candidate 0; 0.1 on 1's region (52 is outside it)
  EXPECT_EQ(avoid::attended_candidate(a, maps), 0);
  a[51] = 0.2f;  // 0.3 on candidate 1
  EXPECT_EQ(avoid::attended_candidate(a, maps), 1);
  a[10] = 0.1f;  // a tie (0.3 each): the smaller index
  EXPECT_EQ(avoid::attended_candidate(a, maps), 0);
  EXPECT_EQ(avoid::attended_candidate(a, {}), -1);  // a map of zeros has no region
  EXPECT_EQ(avoid::attended_candidate(a, {maps[2]}), -1);
}

}  // namespace
