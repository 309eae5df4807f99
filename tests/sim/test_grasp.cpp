// Grasping: the hand comes down over a cup (a 0.25 kg cylinder) and over a gear-like disc lying flat, the
// fingers close through contacts, and the object stays in the hand while the arm lifts and carries it;
// opening the fingers lets it go. The grasp assist only engages from real opposing finger contacts.
#include <cmath>
#include <cstdio>

#include <btBulletDynamicsCommon.h>
#include <gtest/gtest.h>

#include "sim/physics/arm.h"
#include "sim/physics/planner.h"
#include "sim/physics/world.h"

namespace h2rat::sim {
namespace {

constexpr double kTable = 0.75;

struct Bench {
  World world;
  Arm* arm = nullptr;
  btRigidBody* object = nullptr;
  std::unique_ptr<MotionPlanner> planner;
  int steps_not_holding = 0;

  Bench(double radius, double height, double mass, const Eigen::Vector3d& base_centre) {
    RigidBodySpec table;
    table.name = "table";
    table.kind = EntityKind::furniture;
    table.shape = std::make_unique<btBoxShape>(btVector3(0.6, 0.6, 0.02));
    table.pose = Eigen::Translation3d(0.3, 0, kTable - 0.02) * Eigen::Isometry3d::Identity();
    world.add_body(std::move(table));
    RigidBodySpec thing;
    thing.name = "thing";
    thing.mass = mass;
    thing.shape = std::make_unique<btCylinderShapeZ>(btVector3(radius, radius, height / 2));
    thing.pose = Eigen::Translation3d(base_centre + Eigen::Vector3d(0, 0, height / 2)) * Eigen::Isometry3d::Identity();
    thing.surface.friction = 1.0;
    object = &world.add_body(std::move(thing));
    ArmOptions options;
    options.base_pose = Eigen::Translation3d(0, 0, kTable) * Eigen::Isometry3d::Identity();
    arm = &world.add_arm(options);
    PlannerOptions p;
    p.table_height = kTable;
    planner = std::make_unique<MotionPlanner>(arm->kinematics(), arm->base_pose(), p);
  }

  // Follows a planned path to completion (plus a short settle); fails the test if planning fails.
  void go(const std::vector<Eigen::Isometry3d>& poses, double speed, std::vector<Eigen::Isometry3d>* object_in_hand = nullptr) {
    std::string why;
    const auto path = planner->cartesian_path(arm->q(), poses, &why);
    ASSERT_TRUE(path.has_value()) << why;
    ArmJoints limits;
    for (int j = 0; j < kArmDof; ++j) limits[j] = arm->kinematics().velocity_limit(j);
    arm->follow(JointTrajectory(*path, limits, speed));
    while (!arm->trajectory_done()) {
      world.step_once();
      if (object_in_hand) {
        object_in_hand->push_back(arm->end_effector_pose().inverse() * pose_of(*object));
        if (!arm->grasp().holding) ++steps_not_holding;
      }
    }
    world.step(0.3);
  }
};

// Largest distance and tilt of the object relative to the hand over a motion.
void drift(const std::vector<Eigen::Isometry3d>& rel, double& mm, double& deg) {
  mm = deg = 0;
  for (const auto& r : rel) {
    mm = std::max(mm, (r.translation() - rel.front().translation()).norm() * 1e3);
    deg = std::max(deg, Eigen::AngleAxisd(r.linear() * rel.front().linear().transpose()).angle() * 180 / M_PI);
  }
}

void pick_lift_carry(Bench& b, double grasp_height, double yaw, const char* what) {
  const Eigen::Vector3d start = pose_of(*b.object).translation();
  const Eigen::Vector3d above(start.x(), start.y(), kTable + 0.25);
  const auto q0 = b.planner->solve(top_down_pose(above, yaw), (ArmJoints() << 4.8046852, 2.92482, 1.002, 4.2031852, 1.4458, 1.3233).finished());
  ASSERT_TRUE(q0.has_value());
  b.arm->reset_joints(*q0);
  b.world.step(0.3);
  b.go({top_down_pose({start.x(), start.y(), kTable + grasp_height}, yaw)}, 0.4);
  EXPECT_FALSE(b.arm->grasp().holding) << "no contact yet, no grasp";
  b.arm->set_fingers(1.35);
  b.world.step(1.6);
  ASSERT_TRUE(b.arm->grasp().holding) << what << ": fingers at " << b.arm->finger_angles().transpose();
  EXPECT_EQ(b.arm->grasp().body, b.object);
  std::vector<Eigen::Isometry3d> rel;
  b.go({top_down_pose({start.x(), start.y(), kTable + 0.25}, yaw), top_down_pose({0.40, 0.20, kTable + 0.25}, yaw + 0.5),
        top_down_pose({0.35, 0.20, kTable + 0.30}, yaw + 0.5)},
       0.6, &rel);
  double mm, deg;
  drift(rel, mm, deg);
  std::printf("%s: held during lift and carry, moved %.2f mm and tilted %.2f deg in the hand; fingers %.3f %.3f %.3f\n",
              what, mm, deg, b.arm->finger_angles()[0], b.arm->finger_angles()[1], b.arm->finger_angles()[2]);
  EXPECT_TRUE(b.arm->grasp().holding);
  EXPECT_EQ(b.steps_not_holding, 0) << "the grasp let go during the carry: " << b.arm->grasp().last_release;
  EXPECT_GT(pose_of(*b.object).translation().z(), kTable + 0.1);
  EXPECT_LT(mm, 5.0);
  EXPECT_LT(deg, 3.0);
  // Opening the fingers lets it go: it falls to the table.
  b.arm->set_fingers(0.0);
  b.world.step(1.5);
  EXPECT_FALSE(b.arm->grasp().holding);
  EXPECT_LT(pose_of(*b.object).translation().z(), kTable + 0.08);
}

TEST(Grasp, HoldsACupWhileTheArmMoves) {
  Bench b(0.037, 0.10, 0.25, {0.45, -0.20, kTable});
  pick_lift_carry(b, 0.075, 0.3, "cup");
}

TEST(Grasp, HoldsAGearLikeDiscWhileTheArmMoves) {
  Bench b(0.045, 0.02, 0.12, {0.40, -0.15, kTable});
  pick_lift_carry(b, 0.055, -0.4, "disc");
}

TEST(Grasp, TooHeavyABodyIsTornOutOfTheGrasp) {
  // 15 kg: its weight (147 N) is more than the assist's 100 N break force, though the fingers close on it.
  Bench b(0.037, 0.10, 15.0, {0.45, -0.20, kTable});
  const auto q0 = b.planner->solve(top_down_pose({0.45, -0.20, kTable + 0.25}, 0.3),
                                   (ArmJoints() << 4.8046852, 2.92482, 1.002, 4.2031852, 1.4458, 1.3233).finished());
  ASSERT_TRUE(q0.has_value());
  b.arm->reset_joints(*q0);
  b.go({top_down_pose({0.45, -0.20, kTable + 0.075}, 0.3)}, 0.4);
  b.arm->set_fingers(1.35);
  b.world.step(1.6);
  ASSERT_TRUE(b.arm->grasp().holding);
  b.arm->set_grasp_assist(false);  // no second grasp after the break
  b.go({top_down_pose({0.45, -0.20, kTable + 0.25}, 0.3)}, 0.3);
  EXPECT_FALSE(b.arm->grasp().holding);
  EXPECT_STREQ(b.arm->grasp().last_release, "break force exceeded");
  EXPECT_LT(pose_of(*b.object).translation().z(), kTable + 0.08) << "the heavy body stays on the table";
}

TEST(Grasp, ClosingOnNothingGraspsNothing) {
  Bench b(0.037, 0.10, 0.25, {0.45, -0.20, kTable});
  b.arm->set_fingers(1.3);
  b.world.step(2.0);
  EXPECT_FALSE(b.arm->grasp().holding);
  EXPECT_NEAR(b.arm->finger_angles().mean(), 1.3, 0.03);
}

}  // namespace
}  // namespace h2rat::sim
