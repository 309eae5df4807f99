// Building blocks shared by the kitchen and factory layouts (internal to src/sim/scene).
#pragma once

#include <cstdint>
#include <random>
#include <string>

#include <Eigen/Geometry>

#include "sim/scene/scene.h"

namespace h2rat::sim::scene::parts {

// Uniform numbers from std::mt19937 computed by us, so a seed means the same layout on every standard library.
class Rng {
 public:
  explicit Rng(std::uint32_t seed) : engine_(seed) {}
  double uniform() { return (engine_() >> 8) * (1.0 / 16777216.0); }  // [0, 1), 24 bits
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  int integer(int lo, int hi) {  // inclusive
    return lo + static_cast<int>(uniform() * (hi - lo + 1));
  }
  bool coin() { return uniform() < 0.5; }
  // A colour near `base` (linear RGB): each channel scaled by 1 +- spread, clamped.
  Eigen::Vector3f jitter(const Eigen::Vector3f& base, double spread);

 private:
  std::mt19937 engine_;
};

// The intent props' own random stream (Props): a function of the scene seed only, never of the standard
// layout's draws.
inline std::uint32_t props_seed(std::uint32_t seed, Props props) {
  return seed * 0x2545F491u ^ (static_cast<std::uint32_t>(props) + 1) * 0x9E3779B9u ^ 0x5bd1e995u;
}

Eigen::Isometry3d at(double x, double y, double z, double yaw = 0.0);
Eigen::Isometry3f atf(double x, double y, double z, double yaw = 0.0);
Eigen::Isometry3f rotated_x(const Eigen::Isometry3f& pose, double angle);
Eigen::Isometry3f rotated_y(const Eigen::Isometry3f& pose, double angle);

VisualShape box_shape(const Eigen::Vector3f& extents, const Eigen::Vector3f& color, float alpha = 1.0f);
VisualShape cylinder_shape(float radius, float length, const Eigen::Vector3f& color, float alpha = 1.0f);
VisualShape sphere_shape(float radius, const Eigen::Vector3f& color);
VisualShape capsule_shape(float radius, float length, const Eigen::Vector3f& color);
VisualShape mesh_shape(const std::string& file_name, const Eigen::Vector3f& color, float scale = 1.0f,
                       float alpha = 1.0f);

// Adds a box that both collides and shows (centre `local` in the body frame).
void add_box(SceneObject& o, const Eigen::Vector3d& extents, const Eigen::Isometry3d& local,
             const Eigen::Vector3f& color);
void add_cylinder(SceneObject& o, double radius, double length, const Eigen::Isometry3d& local,
                  const Eigen::Vector3f& color);
void add_sphere(SceneObject& o, double radius, const Eigen::Isometry3d& local, const Eigen::Vector3f& color);
// A capsule between two points of the body frame.
void add_limb(SceneObject& o, const Eigen::Vector3d& from, const Eigen::Vector3d& to, double radius,
              const Eigen::Vector3f& color);
// A visual only (no collision), e.g. trim, a picture on a wall.
void add_visual(SceneObject& o, const VisualShape& shape, const Eigen::Isometry3d& local);

// A table or bench: top of extents (dx, dy, thickness) whose upper face is at height top_z, four legs.
SceneObject make_table(const std::string& name, const Eigen::Vector2d& centre, const Eigen::Vector2d& size,
                       double top_z, double thickness, const Eigen::Vector3f& top_color,
                       const Eigen::Vector3f& leg_color, double leg_size);

// An open box (floor and four walls), the body frame at the centre of its floor's underside.
SceneObject make_bin(const std::string& name, const Eigen::Isometry3d& pose, const Eigen::Vector3d& outer,
                     double wall, const Eigen::Vector3f& color);

// Floor and walls of a room spanning [x0, x1] x [y0, y1], walls of `height`; kind furniture. The wall behind
// the camera (x = x0) is left out so that it never blocks the view.
void add_room(SceneLayout& layout, double x0, double x1, double y0, double y1, double height,
              const Eigen::Vector3f& floor_color, const Eigen::Vector3f& wall_color);

// Camera placed behind and above the arm base, looking at `target`, with seeded offsets.
render::Camera robot_camera(Rng& rng, const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                            double vertical_fov);

}  // namespace h2rat::sim::scene::parts
