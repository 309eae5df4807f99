// IK round trips: random configurations within the joint limits -> FK pose -> IK from another seed -> the
// same pose (the joints may differ: the arm has several solutions), with the joint limits respected.
#include <chrono>
#include <random>

#include <gtest/gtest.h>

#include "sim/physics/ik.h"
#include "sim/physics/planner.h"
#include "sim/physics/robot_description.h"

namespace h2rat::sim {
namespace {

const ArmKinematics& kin() {
  static const RobotDescription robot = RobotDescription::load(default_jaco_urdf_path());
  static const ArmKinematics k(robot);
  return k;
}
const ArmJoints kHome = (ArmJoints() << 4.8046852, 2.92482, 1.002, 4.2031852, 1.4458, 1.3233).finished();

ArmJoints random_joints(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  ArmJoints q;
  for (int j = 0; j < kArmDof; ++j) {
    // Stay a little inside the revolute limits: poses right at a limit are reachable but knife-edged.
    const double lo = kin().continuous(j) ? 0.0 : kin().lower(j) + 0.1;
    const double hi = kin().continuous(j) ? 6.283185307179586 : kin().upper(j) - 0.1;
    q[j] = lo + (hi - lo) * u(rng);
  }
  return q;
}

TEST(Ik, RoundTripsOnRandomReachablePoses) {
  std::mt19937 rng(12345);
  int solved = 0;
  const int trials = 100;
  double worst_position = 0.0, worst_orientation = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < trials; ++i) {
    const ArmJoints q_true = random_joints(rng);
    const Eigen::Isometry3d target = kin().tip_pose(q_true);
    const IkResult r = solve_ik(kin(), target, kHome);
    if (!r.success) continue;
    ++solved;
    EXPECT_TRUE(kin().within_limits(r.q)) << r.q.transpose();
    const Eigen::Isometry3d got = kin().tip_pose(r.q);
    worst_position = std::max(worst_position, (got.translation() - target.translation()).norm());
    worst_orientation = std::max(worst_orientation, rotation_error(got.linear(), target.linear()).norm());
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("IK: %d/%d random poses solved, worst %.3f mm / %.2e rad, %.2f ms per solve\n", solved, trials,
              worst_position * 1e3, worst_orientation, ms / trials);
  EXPECT_GE(solved, 97);  // every pose is reachable by construction; allow a rare miss from bad restarts
  EXPECT_LT(worst_position, 3e-4);
  EXPECT_LT(worst_orientation, 3e-3);
}

TEST(Ik, NearbySeedGivesNearbySolution) {
  std::mt19937 rng(99);
  for (int i = 0; i < 20; ++i) {
    const ArmJoints q = random_joints(rng);
    ArmJoints seed = q;
    seed += ArmJoints::Constant(0.05);
    const IkResult r = solve_ik(kin(), kin().tip_pose(q), kin().clamp(seed));
    ASSERT_TRUE(r.success);
    EXPECT_LT((r.q - q).cwiseAbs().maxCoeff(), 0.2) << "q " << q.transpose() << "\nik " << r.q.transpose();
  }
}

TEST(Ik, UnreachablePoseFailsCleanly) {
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(2.0, 0, 0.5);
  const IkResult r = solve_ik(kin(), far, kHome);
  EXPECT_FALSE(r.success);
  EXPECT_GT(r.position_error, 0.5);
  EXPECT_TRUE(kin().within_limits(r.q));
}

TEST(Planner, TopDownStraightLinesStayAboveTheTable) {
  PlannerOptions options;
  options.table_height = 0.0;
  const MotionPlanner planner(kin(), Eigen::Isometry3d::Identity(), options);
  const Eigen::Isometry3d above = top_down_pose({0.45, 0.1, 0.25}, 0.0);
  const Eigen::Isometry3d down = top_down_pose({0.45, 0.1, 0.08}, 0.0);
  const Eigen::Isometry3d across = top_down_pose({0.1, 0.45, 0.25}, 1.2);
  std::string why;
  const auto path = planner.plan(kHome, above, {down, above, across}, &why);
  ASSERT_TRUE(path.has_value()) << why;
  for (const ArmJoints& q : *path) {
    EXPECT_TRUE(planner.clear_of_table(q));
    EXPECT_TRUE(kin().within_limits(q));
  }
  for (size_t i = 1; i < path->size(); ++i) EXPECT_LT(((*path)[i] - (*path)[i - 1]).cwiseAbs().maxCoeff(), 0.25);
  const Eigen::Isometry3d end = planner.hand_pose(path->back());
  EXPECT_LT((end.translation() - across.translation()).norm(), 1e-3);
  // A pose under the table is refused with a reason.
  EXPECT_FALSE(planner.cartesian_path(kHome, {top_down_pose({0.45, 0.1, -0.05}, 0.0)}, &why).has_value());
  EXPECT_FALSE(why.empty());
}

}  // namespace
}  // namespace h2rat::sim
