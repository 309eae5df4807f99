#include "sim/physics/robot_description.h"

#include <filesystem>
#include <functional>
#include <stdexcept>

#include <urdf_parser/urdf_parser.h>

namespace h2rat::sim {
namespace {

Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  t.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  return t;
}

Primitive to_primitive(const urdf::Geometry& geometry, const urdf::Pose& origin, const std::string& urdf_dir,
                       const std::string& where) {
  Primitive p;
  p.origin = to_isometry(origin);
  switch (geometry.type) {
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(geometry);
      p.kind = Primitive::Kind::box;
      p.size = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(geometry);
      p.kind = Primitive::Kind::cylinder;
      p.size = Eigen::Vector3d(c.radius, c.radius, c.length);
      break;
    }
    case urdf::Geometry::SPHERE: {
      const auto& s = static_cast<const urdf::Sphere&>(geometry);
      p.kind = Primitive::Kind::sphere;
      p.size = Eigen::Vector3d::Constant(s.radius);
      break;
    }
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(geometry);
      p.kind = Primitive::Kind::mesh;
      std::filesystem::path path(m.filename);
      if (path.is_relative()) path = std::filesystem::path(urdf_dir) / path;
      p.mesh_path = path.lexically_normal().string();
      p.size = Eigen::Vector3d(m.scale.x, m.scale.y, m.scale.z);
      break;
    }
    default:
      throw std::runtime_error(where + ": unsupported geometry type");
  }
  return p;
}

}  // namespace

RobotDescription RobotDescription::load(const std::string& urdf_path) {
  if (!std::filesystem::is_regular_file(urdf_path)) {
    throw std::runtime_error("robot description: no such file: " + urdf_path);
  }
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(urdf_path);
  if (!model) throw std::runtime_error("robot description: cannot parse URDF " + urdf_path);
  const std::string dir = std::filesystem::path(urdf_path).parent_path().string();

  RobotDescription robot;
  robot.name = model->getName();
  // Depth-first from the root: a joint is appended right after its parent link exists.
  std::function<void(const urdf::Link&, int)> visit = [&](const urdf::Link& link, int parent_joint) {
    LinkDescription out;
    out.name = link.name;
    out.parent_joint = parent_joint;
    const std::string where = urdf_path + ": link " + link.name;
    if (link.inertial) {
      out.mass = link.inertial->mass;
      const urdf::Pose& o = link.inertial->origin;
      out.com = Eigen::Vector3d(o.position.x, o.position.y, o.position.z);
      // Bullet wants principal moments along the link axes: keep the diagonal (our URDF has no products).
      out.inertia = Eigen::Vector3d(link.inertial->ixx, link.inertial->iyy, link.inertial->izz);
      if (out.mass < 0 || out.inertia.minCoeff() < 0) throw std::runtime_error(where + ": negative mass/inertia");
    }
    for (const auto& c : link.collision_array) out.collisions.push_back(to_primitive(*c->geometry, c->origin, dir, where));
    for (const auto& v : link.visual_array) {
      Primitive p = to_primitive(*v->geometry, v->origin, dir, where);
      if (v->material) p.color = Eigen::Vector3f(v->material->color.r, v->material->color.g, v->material->color.b);
      out.visuals.push_back(p);
    }
    const int link_index = static_cast<int>(robot.links.size());
    robot.links.push_back(out);
    for (const auto& j : link.child_joints) {
      JointDescription joint;
      joint.name = j->name;
      joint.parent_link = link_index;
      joint.origin = to_isometry(j->parent_to_joint_origin_transform);
      joint.axis = Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z);
      switch (j->type) {
        case urdf::Joint::FIXED: joint.type = JointDescription::Type::fixed; break;
        case urdf::Joint::REVOLUTE: joint.type = JointDescription::Type::revolute; break;
        case urdf::Joint::CONTINUOUS: joint.type = JointDescription::Type::continuous; break;
        default: throw std::runtime_error(urdf_path + ": joint " + j->name + ": only fixed/revolute/continuous");
      }
      if (joint.movable()) {
        if (joint.axis.norm() < 1e-9) throw std::runtime_error(urdf_path + ": joint " + j->name + ": zero axis");
        joint.axis.normalize();
        if (!j->limits) throw std::runtime_error(urdf_path + ": joint " + j->name + ": no <limit>");
        joint.velocity = j->limits->velocity;
        joint.effort = j->limits->effort;
        if (joint.type == JointDescription::Type::revolute) {
          joint.lower = j->limits->lower;
          joint.upper = j->limits->upper;
          if (joint.lower > joint.upper) throw std::runtime_error(urdf_path + ": joint " + j->name + ": lower > upper");
        }
      }
      const int joint_index = static_cast<int>(robot.joints.size());
      robot.joints.push_back(joint);
      const urdf::LinkConstSharedPtr child = model->getLink(j->child_link_name);
      if (!child) throw std::runtime_error(urdf_path + ": joint " + j->name + ": missing child link");
      robot.joints[joint_index].child_link = static_cast<int>(robot.links.size());
      visit(*child, joint_index);
    }
  };
  if (!model->getRoot()) throw std::runtime_error(urdf_path + ": no root link");
  visit(*model->getRoot(), -1);
  return robot;
}

int RobotDescription::link_index(const std::string& name) const {
  for (size_t i = 0; i < links.size(); ++i)
    if (links[i].name == name) return static_cast<int>(i);
  return -1;
}

int RobotDescription::joint_index(const std::string& name) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return static_cast<int>(i);
  return -1;
}

std::string sim_assets_dir() {
#ifdef H2RAT_SIM_ASSETS_INSTALLED
  std::error_code ec;
  if (!std::filesystem::is_directory(H2RAT_SIM_ASSETS, ec)) return H2RAT_SIM_ASSETS_INSTALLED;
#endif
  return H2RAT_SIM_ASSETS;
}

std::string default_jaco_urdf_path() { return sim_assets_dir() + "/jaco2/j2n6s300.urdf"; }

}  // namespace h2rat::sim
