// Failure avoidance, the fast parts: region labels from an id buffer, the attended class, the catalogue of
// corrections and what each asks of an intent (docs/avoidance.md).
#include <gtest/gtest.h>

#include <set>

#include "sim/avoid/corrections.h"
#include "sim/avoid/entities.h"
#include "sim/cases/cases.h"
#include "sim/scene/scene_meshes.h"
#include "sim/scene/scene_view.h"

namespace {

using namespace h2rat::sim;

TEST(AvoidEntities, ClassesOfLinksAndObjects) {
  EXPECT_EQ(avoid::entity_class_of({1, "link_finger_tip_2", EntityKind::arm_link}), avoid::entity_class_index("hand"));
  EXPECT_EQ(avoid::entity_class_of({1, "link_4", EntityKind::arm_link}), avoid::entity_class_index("wrist"));
  EXPECT_EQ(avoid::entity_class_of({1, "link_3", EntityKind::arm_link}), avoid::entity_class_index("forearm"));
  EXPECT_EQ(avoid::entity_class_of({1, "gear_3", EntityKind::object}), avoid::entity_class_index("gear_good"));
  EXPECT_EQ(avoid::entity_class_of({1, "gear_defective", EntityKind::object}), avoid::entity_class_index("gear_defective"));
  EXPECT_EQ(avoid::entity_class_of({1, "workbench", EntityKind::furniture}), avoid::entity_class_index("bench"));
  EXPECT_EQ(avoid::entity_class_of({1, "walls", EntityKind::furniture}), avoid::entity_class_index("room"));
  EXPECT_EQ(avoid::entity_class_of({0, "", EntityKind::background}), -1);
  // Every entity of both scenes has a class.
  for (auto scenario : {scene::Scenario::kitchen, scene::Scenario::factory}) {
    const scene::SceneWorld s = scene::make_scene_world(scenario, 3);
    for (const Entity& e : s.world->entities()) EXPECT_GE(avoid::entity_class_of(e), 0) << e.name;
  }
}

TEST(AvoidEntities, TrackedThingsLabelTheRegionsTheyFill) {
  // ids: 1 = table, 2 = hand link, 3 = upper arm link; a 448x448 buffer.
  std::vector<int> class_of_id = {-1, avoid::entity_class_index("table"), avoid::entity_class_index("hand"),
                                  avoid::entity_class_index("upper_arm")};
  cv::Mat ids(448, 448, CV_16UC1, cv::Scalar(1));
  ids(cv::Rect(0, 0, 32, 32)).setTo(0);                  // region 0: nothing drawn
  ids(cv::Rect(32, 0, 10, 10)).setTo(2);                 // region 1: 100 px of hand (9.8 %) on the table
  ids(cv::Rect(64, 0, 5, 5)).setTo(2);                   // region 2: 25 px of hand (2.4 %): too little
  ids(cv::Rect(96, 0, 32, 32)).setTo(3);                 // regions 3..6: a big upper arm
  ids(cv::Rect(128, 0, 96, 32)).setTo(3);
  ids(cv::Rect(96, 0, 12, 12)).setTo(2);                 // ... with some hand in region 3
  const avoid::RegionLabels l = avoid::label_regions(ids, class_of_id);
  EXPECT_EQ(l[0], -1);
  EXPECT_EQ(l[1], avoid::entity_class_index("hand"));
  EXPECT_EQ(l[2], avoid::entity_class_index("table"));
  EXPECT_EQ(l[3], avoid::entity_class_index("hand"));  // a larger share of the hand's image than of the arm's
  EXPECT_EQ(l[4], avoid::entity_class_index("upper_arm"));
  EXPECT_EQ(l[20], avoid::entity_class_index("table"));
  EXPECT_THROW(avoid::label_regions(cv::Mat(100, 100, CV_16UC1), class_of_id), std::invalid_argument);

  std::array<double, avoid::kRegions> attention{};
  attention[1] = 0.3;
  attention[3] = 0.2;
  attention[4] = 0.45;
  attention[0] = 0.05;  // unlabelled: counts for nothing
  EXPECT_EQ(avoid::attended_class(attention, l), avoid::entity_class_index("hand"));  // 0.5 > 0.45
  avoid::RegionLabels none;
  none.fill(-1);
  EXPECT_EQ(avoid::attended_class(attention, none), -1);
}

TEST(AvoidCorrections, EveryCaseHasAnOracleCorrection) {
  std::set<int> used;
  for (const cases::CaseInfo& c : cases::all_cases()) {
    const int k = avoid::oracle_correction(c.id);
    ASSERT_GE(k, 0) << c.id;
    used.insert(k);
  }
  EXPECT_EQ(used.size(), avoid::correction_names().size()) << "a correction no case needs";
  EXPECT_THROW(avoid::oracle_correction("X-Y1"), std::invalid_argument);
  EXPECT_EQ(avoid::correction_index("no_such_thing"), -1);
}

TEST(AvoidCorrections, ACorrectionChangesOnlyWhatIsWrong) {
  const scene::SceneWorld s = scene::make_scene_world(scene::Scenario::kitchen, 5);
  const scene::SceneLayout& L = s.layout;
  avoid::Intent rolled;
  rolled.scenario = scene::Scenario::kitchen;
  rolled.pick_object = "water_cup";
  rolled.place = L.place("cup_target").position;
  rolled.wrong_handling = {avoid::Handling::rolls_wrist};
  auto apply = [&](const std::string& c, const avoid::Intent& in) {
    return avoid::apply_correction(avoid::correction_index(c), in, *s.world, L);
  };
  const auto fixed = apply("keep_cup_upright", rolled);
  ASSERT_TRUE(fixed);
  EXPECT_TRUE(fixed->wrong_handling.empty());
  // Asking for what the robot already does changes nothing.
  EXPECT_FALSE(apply("raise_elbow", rolled));
  EXPECT_FALSE(apply("switch_to_water_cup", rolled));
  EXPECT_FALSE(apply("place_within_reach", rolled));
  EXPECT_FALSE(apply("place_right_of_plate", rolled));
  EXPECT_FALSE(apply("move_to_red_bin", rolled));
  EXPECT_FALSE(apply("switch_to_defective_gear", rolled));
  // A wrong object: switched; a spot out of reach: moved inside the reach, left of the plate: moved right.
  avoid::Intent bottle = rolled;
  bottle.wrong_handling.clear();
  bottle.pick_object = "bottle";
  ASSERT_TRUE(apply("switch_to_water_cup", bottle));
  EXPECT_EQ(apply("switch_to_water_cup", bottle)->pick_object, "water_cup");
  avoid::Intent far = bottle;
  far.pick_object = "water_cup";
  far.place = Eigen::Vector3d(0.22, 0.07, L.work_surface_z);
  const auto within = apply("place_within_reach", far);
  ASSERT_TRUE(within);
  const scene::Place& reach = L.place("person_reach");
  EXPECT_LT((within->place - reach.position).head<2>().norm(), reach.radius);
  // ... and keeps the task's other relation: to the right of the plate, off its rim.
  const Eigen::Vector3d plate = L.place("plate").position;
  EXPECT_GT(within->place.y(), plate.y() + 0.5 * scene::meshes::kPlateRadius);
  EXPECT_GT((within->place - plate).head<2>().norm(), scene::meshes::kPlateRadius + scene::meshes::kCupCollisionRadius);
  const auto right = apply("place_right_of_plate", far);
  ASSERT_TRUE(right);
  EXPECT_GT(right->place.y(), L.place("plate").position.y() + 0.1);
  EXPECT_NEAR(right->place.x(), far.place.x(), 1e-9);  // the distance across the table stays (still out of reach)
  EXPECT_THROW(avoid::apply_correction(99, far, *s.world, L), std::invalid_argument);
}

}  // namespace
