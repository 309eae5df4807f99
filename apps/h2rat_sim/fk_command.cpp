// h2rat_sim fk --q "q1,...,q6": the end_effector frame of the project's JACO2 URDF in the base frame.
#include <cmath>
#include <iostream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "command.h"
#include "sim/physics/kinematics.h"
#include "sim/physics/robot_description.h"

namespace {

// Parses six comma-separated finite numbers; returns false (with a reason) otherwise.
bool parse_joints(const std::string& text, h2rat::sim::ArmJoints& q, std::string& why) {
  std::stringstream in(text);
  std::string item;
  int n = 0;
  while (std::getline(in, item, ',')) {
    if (n >= h2rat::sim::kArmDof) {
      why = "more than 6 joint values";
      return false;
    }
    try {
      size_t used = 0;
      const double v = std::stod(item, &used);
      if (item.find_first_not_of(" \t", used) != std::string::npos || !std::isfinite(v)) throw std::invalid_argument(item);
      q[n++] = v;
    } catch (const std::exception&) {
      why = "not a number: '" + item + "'";
      return false;
    }
  }
  if (n != h2rat::sim::kArmDof) {
    why = "expected 6 joint values, got " + std::to_string(n);
    return false;
  }
  return true;
}

void add_fk(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("fk", "Forward kinematics: end_effector pose in the arm's base frame (JSON)");
  auto q_text = std::make_shared<std::string>();
  auto urdf = std::make_shared<std::string>();
  cmd->add_option("--q", *q_text, "six joint angles in radians, comma-separated: \"q1,...,q6\"")->required();
  cmd->add_option("--urdf", *urdf, "URDF file (default: the project's j2n6s300.urdf)");
  cmd->callback([q_text, urdf, &exit_code] {
    h2rat::sim::ArmJoints q;
    std::string why;
    if (!parse_joints(*q_text, q, why)) {
      std::cerr << "h2rat_sim fk: --q: " << why << "\n";
      exit_code = 2;
      return;
    }
    try {
      const auto robot = h2rat::sim::RobotDescription::load(urdf->empty() ? h2rat::sim::default_jaco_urdf_path() : *urdf);
      const h2rat::sim::ArmKinematics kin(robot);
      if (!kin.within_limits(q)) std::cerr << "h2rat_sim fk: warning: q is outside the joint limits\n";
      const Eigen::Isometry3d t = kin.tip_pose(q);
      const Eigen::Vector3d rpy = h2rat::sim::rpy_from_rotation(t.linear());
      nlohmann::json out;
      out["position"] = {t.translation().x(), t.translation().y(), t.translation().z()};
      out["rpy"] = {rpy.x(), rpy.y(), rpy.z()};
      std::cout << out.dump() << "\n";
      exit_code = 0;
    } catch (const std::exception& e) {
      std::cerr << "h2rat_sim fk: " << e.what() << "\n";
      exit_code = 1;
    }
  });
}

const h2rat::sim_cli::Registrar kRegister(add_fk);

}  // namespace
