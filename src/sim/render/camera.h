// A pinhole camera: intrinsics from a vertical field of view and the image size, and a pose in the world.
// Camera frame (the computer-vision convention): x right, y down, z forward along the optical axis; pixel
// (0, 0) is the top-left corner of the top-left pixel, so the centre of pixel (u, v) is at (u + 0.5, v + 0.5).
// The renderer draws with exactly these intrinsics and pose, so project() lands on the rendered pixels.
#pragma once

#include <optional>

#include <Eigen/Geometry>

namespace h2rat::sim::render {

struct Intrinsics {
  double fx = 0, fy = 0;  // focal lengths in pixels
  double cx = 0, cy = 0;  // principal point in pixels (continuous coordinates, see above)
  int width = 0, height = 0;
};

struct Projection {
  Eigen::Vector2d pixel;  // continuous pixel coordinates (u right, v down)
  double depth = 0;       // distance along the optical axis, metres
  bool inside = false;    // within the image and in front of the camera
};

class Camera {
 public:
  // vertical_fov in radians; square pixels (fx == fy), principal point at the image centre.
  Camera(int width, int height, double vertical_fov, const Eigen::Isometry3d& camera_to_world);

  // A camera at `eye` looking at `target`, with the world's +z as up in the image.
  static Camera looking_at(int width, int height, double vertical_fov, const Eigen::Vector3d& eye,
                           const Eigen::Vector3d& target);

  const Intrinsics& intrinsics() const { return intrinsics_; }
  double vertical_fov() const { return vertical_fov_; }
  const Eigen::Isometry3d& pose() const { return camera_to_world_; }  // camera frame -> world
  Eigen::Isometry3d world_to_camera() const { return camera_to_world_.inverse(); }
  Eigen::Matrix3d K() const;

  // The pixel a world point lands on; nullopt when it is behind the camera (depth <= near plane).
  std::optional<Projection> project(const Eigen::Vector3d& world_point) const;

  // The same camera rendering at another size (same field of view and pose); for 448x448 and 1280x720 views.
  Camera resized(int width, int height) const;

  // OpenGL matrices (column-major 4x4) that reproduce this camera: GL's eye frame has y up and looks down -z.
  Eigen::Matrix4d gl_view() const;
  Eigen::Matrix4d gl_projection(double near_plane, double far_plane) const;

  static constexpr double kNear = 0.05, kFar = 20.0;

 private:
  Intrinsics intrinsics_;
  double vertical_fov_;
  Eigen::Isometry3d camera_to_world_;
};

}  // namespace h2rat::sim::render
