// A robot description read from a URDF file with urdfdom, reduced to what the simulator needs: links (mass,
// centre of mass, diagonal inertia, collision primitives, visual meshes) and joints in tree order (every
// joint's parent link comes before its child). Independent of Bullet: FK and IK are computed from this.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace h2rat::sim {

struct Primitive {
  enum class Kind { box, cylinder, sphere, mesh } kind = Kind::box;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // box: extents; cylinder: radius, radius, length (z); sphere: r
  std::string mesh_path;                            // absolute path, for Kind::mesh
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // in the link frame
  Eigen::Vector3f color = Eigen::Vector3f(0.5f, 0.5f, 0.5f);
};

struct LinkDescription {
  std::string name;
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      // centre of mass in the link frame
  Eigen::Vector3d inertia = Eigen::Vector3d::Zero();  // principal moments about the com, link-frame axes
  std::vector<Primitive> collisions;
  std::vector<Primitive> visuals;
  int parent_joint = -1;  // index into joints, -1 for the root
};

struct JointDescription {
  enum class Type { fixed, revolute, continuous } type = Type::fixed;
  std::string name;
  int parent_link = -1;
  int child_link = -1;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // child joint frame in the parent link frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double lower = 0.0, upper = 0.0;  // rad; only for revolute
  double velocity = 0.0;            // rad/s
  double effort = 0.0;              // N m
  bool has_limits() const { return type == Type::revolute; }
  bool movable() const { return type != Type::fixed; }
};

struct RobotDescription {
  std::string name;
  std::vector<LinkDescription> links;    // links[0] is the root
  std::vector<JointDescription> joints;  // ordered so that a joint's parent link precedes its child link

  // Reads and checks a URDF. Throws std::runtime_error with the file name and the reason (missing file,
  // XML error, unsupported joint type, prismatic/floating joints, non-diagonal inertia is diagonalised away).
  static RobotDescription load(const std::string& urdf_path);

  int link_index(const std::string& name) const;   // -1 if absent
  int joint_index(const std::string& name) const;  // -1 if absent
};

// The simulator's assets (JACO2 URDF and meshes, scene meshes): the source tree's src/sim/assets where it
// exists (a build on its own machine), else the installed copy, <prefix>/share/h2rat/sim (a package
// installed on another machine; H2RAT_SIM_ASSETS_INSTALLED comes from cmake/H2ratInstall.cmake).
std::string sim_assets_dir();

// The project's JACO2 description (<sim_assets_dir()>/jaco2/j2n6s300.urdf).
std::string default_jaco_urdf_path();

}  // namespace h2rat::sim
