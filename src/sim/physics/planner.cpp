#include "sim/physics/planner.h"

#include <cmath>

namespace h2rat::sim {

MotionPlanner::MotionPlanner(const ArmKinematics& kinematics, const Eigen::Isometry3d& base_pose, PlannerOptions options)
    : kin_(kinematics), base_(base_pose), options_(options) {}

std::optional<ArmJoints> MotionPlanner::solve(const Eigen::Isometry3d& world_pose, const ArmJoints& seed) const {
  const IkResult r = solve_ik(kin_, base_.inverse() * world_pose, seed, options_.ik);
  if (!r.success) return std::nullopt;
  return r.q;
}

bool MotionPlanner::clear_of_table(const ArmJoints& q) const {
  const std::vector<Eigen::Isometry3d> frames = kin_.chain_frames(q);
  const auto& names = kin_.chain_link_names();
  for (size_t i = 0; i < frames.size(); ++i) {
    const double z = (base_ * frames[i]).translation().z();
    const std::string& n = names[i];
    if (n == "end_effector") {
      if (z < options_.table_height + options_.hand_clearance) return false;
    } else if (n == "link_3" || n == "link_4" || n == "link_5" || n == "link_6") {
      if (z < options_.table_height + options_.link_clearance) return false;
    }
  }
  return true;
}

std::optional<std::vector<ArmJoints>> MotionPlanner::cartesian_path(const ArmJoints& start,
                                                                    const std::vector<Eigen::Isometry3d>& poses,
                                                                    std::string* why) const {
  auto fail = [&](const std::string& reason) -> std::optional<std::vector<ArmJoints>> {
    if (why) *why = reason;
    return std::nullopt;
  };
  std::vector<ArmJoints> path{start};
  ArmJoints q = start;
  Eigen::Isometry3d from = hand_pose(start);
  for (size_t k = 0; k < poses.size(); ++k) {
    const Eigen::Isometry3d& to = poses[k];
    const double length = (to.translation() - from.translation()).norm();
    const double angle = Eigen::AngleAxisd(to.linear() * from.linear().transpose()).angle();
    // Orientation changes are sampled as if 10 cm per radian, so a turn in place is also subdivided.
    const int samples = std::max(1, static_cast<int>(std::ceil(std::max(length, 0.1 * angle) / options_.resolution)));
    const Eigen::Quaterniond qa(from.linear()), qb(to.linear());
    for (int s = 1; s <= samples; ++s) {
      const double f = static_cast<double>(s) / samples;
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.translation() = from.translation() + f * (to.translation() - from.translation());
      pose.linear() = qa.slerp(f, qb).toRotationMatrix();
      const std::optional<ArmJoints> next = solve(pose, q);
      if (!next) return fail("segment " + std::to_string(k) + ": unreachable pose at sample " + std::to_string(s));
      if ((*next - q).cwiseAbs().maxCoeff() > options_.max_joint_jump) {
        return fail("segment " + std::to_string(k) + ": joint jump (wrist flip) at sample " + std::to_string(s));
      }
      if (!clear_of_table(*next)) return fail("segment " + std::to_string(k) + ": arm too close to the table");
      q = *next;
      path.push_back(q);
    }
    from = to;
  }
  return path;
}

std::optional<std::vector<ArmJoints>> MotionPlanner::plan(const ArmJoints& start, const Eigen::Isometry3d& pose,
                                                          const std::vector<Eigen::Isometry3d>& then,
                                                          std::string* why) const {
  const std::optional<ArmJoints> goal = solve(pose, start);
  if (!goal) {
    if (why) *why = "first pose unreachable";
    return std::nullopt;
  }
  const int samples = std::max(1, static_cast<int>(std::ceil((*goal - start).cwiseAbs().maxCoeff() / 0.05)));
  std::vector<ArmJoints> path{start};
  for (int s = 1; s <= samples; ++s) {
    const ArmJoints q = start + (static_cast<double>(s) / samples) * (*goal - start);
    if (!clear_of_table(q)) {
      if (why) *why = "joint move to the first pose passes too close to the table";
      return std::nullopt;
    }
    path.push_back(q);
  }
  if (then.empty()) return path;
  std::optional<std::vector<ArmJoints>> rest = cartesian_path(*goal, then, why);
  if (!rest) return std::nullopt;
  path.insert(path.end(), rest->begin() + 1, rest->end());
  return path;
}

Eigen::Isometry3d top_down_pose(const Eigen::Vector3d& position, double yaw) {
  const Eigen::Vector3d z(0, 0, -1);
  const Eigen::Vector3d x(std::cos(yaw), std::sin(yaw), 0);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = x;
  t.linear().col(1) = z.cross(x);
  t.linear().col(2) = z;
  t.translation() = position;
  return t;
}

}  // namespace h2rat::sim
