#include "sim/render/camera.h"

#include <cmath>
#include <stdexcept>

namespace h2rat::sim::render {

Camera::Camera(int width, int height, double vertical_fov, const Eigen::Isometry3d& camera_to_world)
    : vertical_fov_(vertical_fov), camera_to_world_(camera_to_world) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("camera image size must be positive");
  if (!(vertical_fov > 0.01 && vertical_fov < 3.0)) {
    throw std::invalid_argument("camera vertical field of view must be in (0.01, 3.0) rad");
  }
  intrinsics_.width = width;
  intrinsics_.height = height;
  intrinsics_.fy = 0.5 * height / std::tan(0.5 * vertical_fov);
  intrinsics_.fx = intrinsics_.fy;
  intrinsics_.cx = 0.5 * width;
  intrinsics_.cy = 0.5 * height;
}

Camera Camera::looking_at(int width, int height, double vertical_fov, const Eigen::Vector3d& eye,
                          const Eigen::Vector3d& target) {
  const Eigen::Vector3d forward = (target - eye).normalized();
  Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ());
  if (right.norm() < 1e-6) throw std::invalid_argument("camera cannot look straight up or down");
  right.normalize();
  const Eigen::Vector3d down = forward.cross(right);  // image y points down
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = right;
  pose.linear().col(1) = down;
  pose.linear().col(2) = forward;
  pose.translation() = eye;
  return Camera(width, height, vertical_fov, pose);
}

Eigen::Matrix3d Camera::K() const {
  Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
  k(0, 0) = intrinsics_.fx, k(1, 1) = intrinsics_.fy, k(0, 2) = intrinsics_.cx, k(1, 2) = intrinsics_.cy;
  return k;
}

std::optional<Projection> Camera::project(const Eigen::Vector3d& world_point) const {
  const Eigen::Vector3d p = camera_to_world_.inverse() * world_point;
  if (p.z() <= kNear) return std::nullopt;
  Projection out;
  out.depth = p.z();
  out.pixel = {intrinsics_.fx * p.x() / p.z() + intrinsics_.cx, intrinsics_.fy * p.y() / p.z() + intrinsics_.cy};
  out.inside = out.pixel.x() >= 0 && out.pixel.y() >= 0 && out.pixel.x() < intrinsics_.width &&
               out.pixel.y() < intrinsics_.height && p.z() < kFar;
  return out;
}

Camera Camera::resized(int width, int height) const { return Camera(width, height, vertical_fov_, camera_to_world_); }

Eigen::Matrix4d Camera::gl_view() const {
  // camera (x right, y down, z forward) -> GL eye (x right, y up, z backward): flip y and z.
  Eigen::Matrix4d flip = Eigen::Matrix4d::Identity();
  flip(1, 1) = -1, flip(2, 2) = -1;
  return flip * camera_to_world_.inverse().matrix();
}

Eigen::Matrix4d Camera::gl_projection(double n, double f) const {
  // The frustum whose pixel grid matches K: GL maps x_ndc = -1 to the left edge (u = 0) and y_ndc = +1 to the
  // top edge (v = 0); OSMesa is told to store rows top-first, so row 0 of the image is the top.
  const double w = intrinsics_.width, h = intrinsics_.height;
  const double l = -intrinsics_.cx / intrinsics_.fx * n, r = (w - intrinsics_.cx) / intrinsics_.fx * n;
  const double t = intrinsics_.cy / intrinsics_.fy * n, b = -(h - intrinsics_.cy) / intrinsics_.fy * n;
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = 2 * n / (r - l), m(0, 2) = (r + l) / (r - l);
  m(1, 1) = 2 * n / (t - b), m(1, 2) = (t + b) / (t - b);
  m(2, 2) = -(f + n) / (f - n), m(2, 3) = -2 * f * n / (f - n);
  m(3, 2) = -1;
  return m;
}

}  // namespace h2rat::sim::render
