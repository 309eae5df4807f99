// FK of the project's JACO2 URDF against the reference file's named configurations
// (shared/reference/jaco2-kinematics.md), Kinova's DH table (implemented here independently), and Bullet's
// link transforms of the multibody built from the same URDF.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "sim/physics/arm.h"
#include "sim/physics/kinematics.h"
#include "sim/physics/robot_description.h"
#include "sim/physics/world.h"

namespace h2rat::sim {
namespace {

constexpr double kPi = 3.141592653589793;
constexpr double kMm = 1e-3;

const RobotDescription& jaco() {
  static const RobotDescription robot = RobotDescription::load(default_jaco_urdf_path());
  return robot;
}

ArmJoints joints(double a, double b, double c, double d, double e, double f) {
  return (ArmJoints() << a, b, c, d, e, f).finished();
}
const ArmJoints kHome = joints(4.8046852, 2.92482, 1.002, 4.2031852, 1.4458, 1.3233);
const ArmJoints kRetract = joints(-1.56695, 2.6189, 0.4688, -1.6088, 0.0904, 1.741);
const ArmJoints kVertical = ArmJoints::Constant(3.1415);

// Kinova's DH table, standard convention T_i = Rz(theta) Tz(d) Tx(a) Rx(alpha), written from the reference.
Eigen::Isometry3d dh_end_effector(const ArmJoints& q) {
  struct Row { double a, d, alpha, theta; };
  const Row rows[6] = {{0, 0.2755, kPi / 2, -q[0]},         {0.41, 0, kPi, q[1] - kPi / 2},
                       {0, -0.0098, kPi / 2, q[2] + kPi / 2}, {0, -0.2500817, kPi / 3, q[3]},
                       {0, -0.0855633, kPi / 3, q[4] - kPi}, {0, -0.2027817, kPi, q[5] + kPi / 2}};
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (const Row& r : rows) {
    t = t * Eigen::AngleAxisd(r.theta, Eigen::Vector3d::UnitZ()) * Eigen::Translation3d(0, 0, r.d) *
        Eigen::Translation3d(r.a, 0, 0) * Eigen::AngleAxisd(r.alpha, Eigen::Vector3d::UnitX());
  }
  return t;
}

TEST(ArmFk, DescriptionHasTheReferenceJointsAndMasses) {
  const RobotDescription& r = jaco();
  EXPECT_EQ(r.joints.size(), 14u);
  const JointDescription& j2 = r.joints[r.joint_index("joint_2")];
  EXPECT_EQ(j2.type, JointDescription::Type::revolute);
  EXPECT_NEAR(j2.lower, 0.8203047, 1e-9);
  EXPECT_NEAR(j2.upper, 5.4628806, 1e-9);
  EXPECT_NEAR(j2.effort, 80, 1e-9);
  EXPECT_EQ(r.joints[r.joint_index("joint_1")].type, JointDescription::Type::continuous);
  EXPECT_NEAR(r.links[r.link_index("link_2")].mass, 0.99, 1e-9);
  EXPECT_NEAR(r.links[r.link_index("link_4")].mass, 0.426367, 1e-9);
  EXPECT_NEAR(r.links[r.link_index("link_finger_tip_2")].mass, 0.01, 1e-9);
  for (const LinkDescription& l : r.links) {
    if (l.mass > 0) {
      EXPECT_FALSE(l.collisions.empty()) << l.name;
      ASSERT_EQ(l.visuals.size(), 1u) << l.name;
      EXPECT_EQ(l.visuals[0].kind, Primitive::Kind::mesh);
    }
  }
}

TEST(ArmFk, VerticalMatchesReferenceEndEffectorAndLinkOrigins) {
  const ArmKinematics kin(jaco());
  const Eigen::Vector3d ee = kin.tip_pose(kVertical).translation();
  EXPECT_LT((ee - Eigen::Vector3d(-0.0001, 0.2595, 0.8769)).norm(), kMm) << ee.transpose();
  const auto frames = kin.chain_frames(kVertical);
  const auto& names = kin.chain_link_names();
  const std::pair<const char*, Eigen::Vector3d> expected[] = {
      {"link_2", {0, -0.0016, 0.2755}}, {"link_3", {0, -0.0016, 0.6855}}, {"link_4", {0, 0.0098, 0.8928}},
      {"link_5", {0, 0.0468, 0.9569}},  {"link_6", {0, 0.1209, 0.9569}}};
  for (const auto& [name, origin] : expected) {
    const auto it = std::find(names.begin(), names.end(), name);
    ASSERT_NE(it, names.end()) << name;
    const Eigen::Vector3d got = frames[it - names.begin()].translation();
    EXPECT_LT((got - origin).norm(), kMm) << name << " at " << got.transpose();
  }
}

TEST(ArmFk, MatchesKinovaDhTableOnNamedAndRandomConfigurations) {
  const ArmKinematics kin(jaco());
  // The DH end frame and the URDF end_effector frame differ by a constant rotation; find it at Home.
  const Eigen::Matrix3d offset = kin.tip_pose(kHome).linear().transpose() * dh_end_effector(kHome).linear();
  std::vector<ArmJoints> configs{kHome, kRetract, kVertical};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 50; ++i) {
    ArmJoints q;
    for (int j = 0; j < kArmDof; ++j) {
      const double lo = kin.continuous(j) ? 0.0 : kin.lower(j), hi = kin.continuous(j) ? 2 * kPi : kin.upper(j);
      q[j] = lo + (hi - lo) * u(rng);
    }
    configs.push_back(q);
  }
  double worst_mm = 0.0, worst_rad = 0.0;
  for (const ArmJoints& q : configs) {
    const Eigen::Isometry3d urdf = kin.tip_pose(q), dh = dh_end_effector(q);
    worst_mm = std::max(worst_mm, (urdf.translation() - dh.translation()).norm() / kMm);
    worst_rad = std::max(worst_rad, rotation_error(urdf.linear() * offset, dh.linear()).norm());
  }
  EXPECT_LT(worst_mm, 1.0);
  EXPECT_LT(worst_rad, 1e-3);
  std::printf("URDF vs DH over %zu configurations: worst position %.4f mm, worst rotation %.2e rad\n",
              configs.size(), worst_mm, worst_rad);
}

TEST(ArmFk, JacobianMatchesFiniteDifferences) {
  const ArmKinematics kin(jaco());
  const ArmJacobian jac = kin.jacobian(kHome);
  const double h = 1e-6;
  for (int j = 0; j < kArmDof; ++j) {
    ArmJoints qp = kHome, qm = kHome;
    qp[j] += h;
    qm[j] -= h;
    const Eigen::Isometry3d tp = kin.tip_pose(qp), tm = kin.tip_pose(qm);
    const Eigen::Vector3d dv = (tp.translation() - tm.translation()) / (2 * h);
    const Eigen::Vector3d dw = rotation_error(tm.linear(), tp.linear()) / (2 * h);
    EXPECT_LT((dv - jac.block<3, 1>(0, j)).norm(), 1e-6) << "joint " << j;
    EXPECT_LT((dw - jac.block<3, 1>(3, j)).norm(), 1e-6) << "joint " << j;
  }
}

TEST(ArmFk, BulletLinkTransformsMatchOwnFk) {
  World world;
  ArmOptions options;
  options.base_pose = Eigen::Translation3d(0.3, -0.2, 0.75) * Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ());
  Arm& arm = world.add_arm(options);
  const ArmKinematics& kin = arm.kinematics();
  for (const ArmJoints& q : {kHome, kRetract, kVertical}) {
    arm.reset_joints(q);
    const auto frames = kin.chain_frames(q);
    for (size_t i = 0; i < frames.size(); ++i) {
      const Eigen::Isometry3d expected = arm.base_pose() * frames[i];
      const Eigen::Isometry3d got = arm.link_pose(kin.chain_link_names()[i]);
      EXPECT_LT((got.translation() - expected.translation()).norm(), 1e-5) << kin.chain_link_names()[i];
      EXPECT_LT(rotation_error(got.linear(), expected.linear()).norm(), 1e-5) << kin.chain_link_names()[i];
    }
    EXPECT_LT((arm.q() - q).norm(), 1e-6);
  }
}

TEST(ArmFk, BadUrdfIsAClearError) {
  EXPECT_THROW(RobotDescription::load("/nonexistent/arm.urdf"), std::runtime_error);
  EXPECT_THROW(RobotDescription::load(std::string(H2RAT_SOURCE_DIR) + "/CMakeLists.txt"), std::runtime_error);
}

}  // namespace
}  // namespace h2rat::sim
