// The contract between the simulator's physics (arm, scene bodies) and its renderer: what to draw, where, and
// which entity owns it (the id buffer). Physics code produces VisualInstances each frame; the renderer draws
// them. Poses are in the world frame (metres, z up).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace h2rat::sim {

// What a thing is, for the id buffer and for attention truth. Entity ids are small positive integers, unique in
// a scene; 0 is the background (nothing drawn).
enum class EntityKind : std::uint8_t { background, arm_link, object, furniture, person };

struct Entity {
  int id = 0;
  std::string name;  // e.g. "link_6", "water_cup", "red_bin", "gear_defective"
  EntityKind kind = EntityKind::object;
};

struct VisualShape {
  enum class Kind : std::uint8_t { box, cylinder, sphere, capsule, mesh };
  Kind kind = Kind::box;
  // box: full extents x, y, z; cylinder/capsule: radius, radius, length along local z; sphere: radius.
  Eigen::Vector3f size = Eigen::Vector3f::Ones();
  std::string mesh_path;  // for Kind::mesh: a file assimp reads (our own OBJ files)
  Eigen::Vector3f mesh_scale = Eigen::Vector3f::Ones();
  Eigen::Vector3f color = Eigen::Vector3f(0.7f, 0.7f, 0.7f);  // linear RGB in 0..1
  float alpha = 1.0f;                                          // < 1 for water, glass
};

struct VisualInstance {
  const VisualShape* shape = nullptr;
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();  // shape frame -> world
  int entity_id = 0;
};

}  // namespace h2rat::sim
