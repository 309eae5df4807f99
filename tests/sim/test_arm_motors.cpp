// The arm under gravity with effort-limited joint motors: it holds its posture, reaches commanded targets
// without exceeding the velocity limits, and the revolute joints stay within their limits even when a
// target lies beyond them. Also prints how fast the arm simulates (not a timed assertion).
#include <chrono>
#include <cmath>

#include <gtest/gtest.h>

#include "sim/physics/arm.h"
#include "sim/physics/world.h"

namespace h2rat::sim {
namespace {

const ArmJoints kHome = (ArmJoints() << 4.8046852, 2.92482, 1.002, 4.2031852, 1.4458, 1.3233).finished();
const ArmJoints kRetract = (ArmJoints() << -1.56695, 2.6189, 0.4688, -1.6088, 0.0904, 1.741).finished();

TEST(ArmMotors, HoldsHomeUnderGravity) {
  World world;
  Arm& arm = world.add_arm(ArmOptions{});
  world.step(2.0);
  EXPECT_LT((arm.q() - kHome).cwiseAbs().maxCoeff(), 0.01) << (arm.q() - kHome).transpose();
  EXPECT_LT(arm.qd().cwiseAbs().maxCoeff(), 0.01);
}

TEST(ArmMotors, ReachesTargetsWithinVelocityLimits) {
  World world;
  Arm& arm = world.add_arm(ArmOptions{});
  const ArmJoints targets[] = {(ArmJoints() << 4.0, 2.2, 1.6, 3.6, 2.0, 0.5).finished(), kRetract + ArmJoints::Constant(0.0),
                               kHome};
  ArmJoints limits;
  for (int j = 0; j < kArmDof; ++j) limits[j] = arm.kinematics().velocity_limit(j);
  for (const ArmJoints& target : targets) {
    arm.move_to(target, 0.8);
    double worst_ratio = 0.0;
    int steps = 0;
    while (!arm.trajectory_done() && steps < 240 * 30) {
      world.step_once();
      ++steps;
      worst_ratio = std::max(worst_ratio, (arm.qd().cwiseAbs().array() / limits.array()).maxCoeff());
      ASSERT_TRUE(arm.kinematics().within_limits(arm.q(), 0.01));
    }
    world.step(0.5);
    EXPECT_LT((arm.q() - target).cwiseAbs().maxCoeff(), 0.01) << (arm.q() - target).transpose();
    EXPECT_LT(worst_ratio, 1.05) << "a joint ran faster than its velocity limit";
  }
}

TEST(ArmMotors, RevoluteJointsStopAtTheirLimits) {
  World world;
  Arm& arm = world.add_arm(ArmOptions{});
  ArmJoints beyond = kHome;
  beyond[2] = arm.kinematics().upper(2) + 0.4;  // joint_3 past its upper limit
  // Past the limit the set-point is unreachable: the motor pushes and the limit constraint holds.
  arm.move_to(beyond, 1.0);
  world.step(12.0);
  EXPECT_LE(arm.q()[2], arm.kinematics().upper(2) + 0.01);
  EXPECT_GT(arm.q()[2], arm.kinematics().upper(2) - 0.05);
}

TEST(ArmMotors, FingersCloseAndOpenAtTheirSpeed) {
  World world;
  Arm& arm = world.add_arm(ArmOptions{});
  arm.set_fingers(1.2);
  world.step(0.6);
  const Eigen::Vector3d half = arm.finger_angles();
  EXPECT_LT(half.maxCoeff(), 0.7);  // 1 rad/s: not there yet after 0.6 s
  world.step(1.5);
  EXPECT_LT((arm.finger_angles() - Eigen::Vector3d::Constant(1.2)).cwiseAbs().maxCoeff(), 0.02);
  EXPECT_TRUE(arm.fingers_settled());
  arm.set_fingers(0.0);
  world.step(2.0);
  EXPECT_LT(arm.finger_angles().cwiseAbs().maxCoeff(), 0.02);
}

TEST(ArmMotors, SimulationSpeed) {
  World world;
  Arm& arm = world.add_arm(ArmOptions{});
  arm.move_to((ArmJoints() << 4.0, 2.2, 1.6, 3.6, 2.0, 0.5).finished(), 1.0);
  arm.set_fingers(1.0);
  const auto t0 = std::chrono::steady_clock::now();
  world.step(3.0);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("arm alone: 1 simulated second takes %.1f ms of wall time (%ld steps of %.4f s)\n", wall / 3.0 * 1e3,
              world.steps(), world.time_step());
  EXPECT_GT(wall, 0.0);
}

}  // namespace
}  // namespace h2rat::sim
