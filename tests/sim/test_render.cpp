// The renderer and camera on hand-made visuals: ids are exact, projection lands on the drawn pixels, frames
// are deterministic, bad input is refused.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <stdexcept>

#include <opencv2/core.hpp>

#include "sim/render/camera.h"
#include "sim/render/mesh.h"
#include "sim/render/renderer.h"
#include "sim/visual.h"

namespace h2rat::sim::render {
namespace {

VisualShape box(float sx, float sy, float sz, Eigen::Vector3f color = {0.6f, 0.3f, 0.2f}) {
  VisualShape s;
  s.kind = VisualShape::Kind::box;
  s.size = {sx, sy, sz};
  s.color = color;
  return s;
}

VisualInstance instance(const VisualShape& s, const Eigen::Vector3f& at, int id) {
  VisualInstance v;
  v.shape = &s;
  v.pose = Eigen::Translation3f(at) * Eigen::Isometry3f::Identity();
  v.entity_id = id;
  return v;
}

Camera test_camera(int w, int h) {
  return Camera::looking_at(w, h, 0.9, Eigen::Vector3d(-1.0, -0.3, 1.2), Eigen::Vector3d(0.5, 0.1, 0.2));
}

TEST(Camera, IntrinsicsFollowFieldOfViewAndSize) {
  const Camera c = test_camera(1280, 720);
  const Intrinsics& in = c.intrinsics();
  EXPECT_NEAR(in.fy, 360.0 / std::tan(0.45), 1e-9);
  EXPECT_DOUBLE_EQ(in.fx, in.fy);
  EXPECT_DOUBLE_EQ(in.cx, 640.0);
  EXPECT_DOUBLE_EQ(in.cy, 360.0);
  const Camera small = c.resized(448, 448);
  EXPECT_NEAR(small.intrinsics().fy, 224.0 / std::tan(0.45), 1e-9);
  EXPECT_TRUE(small.pose().isApprox(c.pose()));
}

TEST(Camera, ProjectsTheTargetToTheImageCentreAndRejectsPointsBehind) {
  const Eigen::Vector3d eye(-1.0, -0.3, 1.2), target(0.5, 0.1, 0.2);
  const Camera c = Camera::looking_at(640, 480, 0.9, eye, target);
  const auto p = c.project(target);
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->pixel.x(), 320.0, 1e-9);
  EXPECT_NEAR(p->pixel.y(), 240.0, 1e-9);
  EXPECT_NEAR(p->depth, (target - eye).norm(), 1e-9);
  EXPECT_TRUE(p->inside);
  // Up in the world is up in the image: a point above the target projects above the centre.
  EXPECT_LT(c.project(target + Eigen::Vector3d(0, 0, 0.1))->pixel.y(), 240.0);
  EXPECT_FALSE(c.project(eye - (target - eye)).has_value());
  EXPECT_THROW(Camera(0, 10, 0.9, Eigen::Isometry3d::Identity()), std::invalid_argument);
  EXPECT_THROW(Camera(10, 10, 3.5, Eigen::Isometry3d::Identity()), std::invalid_argument);
}

TEST(Renderer, IdBufferHoldsExactIdsAndTheNearestSurface) {
  OffscreenRenderer r;
  const VisualShape big = box(0.6f, 0.6f, 0.05f), small = box(0.1f, 0.1f, 0.1f);
  // id 300 (needs both bytes) in front of id 7; 65535 off to the side.
  const std::vector<VisualInstance> visuals = {instance(big, {0.5f, 0.1f, 0.2f}, 7),
                                               instance(small, {0.5f, 0.1f, 0.3f}, 300),
                                               instance(small, {0.5f, 0.6f, 0.2f}, 65535)};
  const Camera cam = test_camera(320, 240);
  const cv::Mat ids = r.render_ids(visuals, cam);
  ASSERT_EQ(ids.type(), CV_16UC1);
  ASSERT_EQ(ids.size(), cv::Size(320, 240));
  std::map<int, long> counts;
  for (int y = 0; y < ids.rows; ++y) {
    for (int x = 0; x < ids.cols; ++x) ++counts[ids.at<unsigned short>(y, x)];
  }
  // Only the ids drawn, never a blend of two.
  for (const auto& [id, n] : counts) EXPECT_TRUE(id == 0 || id == 7 || id == 300 || id == 65535) << id;
  EXPECT_GT(counts[7], 500);
  EXPECT_GT(counts[300], 100);
  EXPECT_GT(counts[65535], 50);
  // The small box sits on top of the big one: at the top face's centre the id buffer shows the small box.
  const auto centre = cam.project({0.5, 0.1, 0.35});
  ASSERT_TRUE(centre && centre->inside);
  EXPECT_EQ(ids.at<unsigned short>(static_cast<int>(centre->pixel.y()), static_cast<int>(centre->pixel.x())), 300);
}

// The projected corners of a box bound exactly the pixels the box covers in the id buffer (to a pixel):
// intrinsics, pose, the pixel-centre convention and the image's row order all agree with the rasteriser.
TEST(Renderer, ProjectionMatchesRenderedPixels) {
  OffscreenRenderer r;
  const VisualShape b = box(0.12f, 0.2f, 0.08f);
  const Eigen::Vector3f at(0.7f, -0.15f, 0.35f);
  const Camera cam = test_camera(448, 448);
  const cv::Mat ids = r.render_ids({instance(b, at, 5)}, cam);
  double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d corner = at.cast<double>() + Eigen::Vector3d((k & 1 ? 0.5 : -0.5) * 0.12,
                                                                       (k & 2 ? 0.5 : -0.5) * 0.2,
                                                                       (k & 4 ? 0.5 : -0.5) * 0.08);
    const auto p = cam.project(corner);
    ASSERT_TRUE(p && p->inside);
    u0 = std::min(u0, p->pixel.x()), u1 = std::max(u1, p->pixel.x());
    v0 = std::min(v0, p->pixel.y()), v1 = std::max(v1, p->pixel.y());
  }
  int x0 = ids.cols, y0 = ids.rows, x1 = -1, y1 = -1;
  for (int y = 0; y < ids.rows; ++y) {
    for (int x = 0; x < ids.cols; ++x) {
      if (ids.at<unsigned short>(y, x) != 5) continue;
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
  }
  // A pixel is covered when its centre (x + 0.5) is inside the shape.
  EXPECT_NEAR(x0 + 0.5, u0, 1.0);
  EXPECT_NEAR(x1 + 0.5, u1, 1.0);
  EXPECT_NEAR(y0 + 0.5, v0, 1.0);
  EXPECT_NEAR(y1 + 0.5, v1, 1.0);
}

TEST(Renderer, ColourFrameIsLitDeterministicAndTranslucentShapesBlend) {
  const VisualShape floor = box(2.0f, 2.0f, 0.02f, {0.5f, 0.5f, 0.5f});
  VisualShape glass = box(0.3f, 0.3f, 0.3f, {0.0f, 0.0f, 1.0f});
  glass.alpha = 0.5f;
  const std::vector<VisualInstance> visuals = {instance(floor, {0.5f, 0.1f, 0.0f}, 1),
                                               instance(glass, {0.5f, 0.1f, 0.3f}, 2)};
  const Camera cam = test_camera(200, 150);
  Lighting light;
  OffscreenRenderer a, b;
  const cv::Mat fa = a.render_color(visuals, cam, light), fb = b.render_color(visuals, cam, light);
  ASSERT_EQ(fa.type(), CV_8UC3);
  ASSERT_EQ(fa.size(), cv::Size(200, 150));
  EXPECT_EQ(cv::norm(fa, fb, cv::NORM_INF), 0.0) << "same input, different bits";
  // Through the half-transparent blue box the grey floor shows: blue dominates but red is not zero.
  const auto p = cam.project({0.5, 0.1, 0.3});
  const cv::Vec3b px = fa.at<cv::Vec3b>(static_cast<int>(p->pixel.y()), static_cast<int>(p->pixel.x()));
  EXPECT_GT(px[0], px[2] + 30);  // BGR: more blue than red
  EXPECT_GT(px[2], 20);          // the floor seen through it
  // The opaque floor away from the box is grey and lit (not black, not saturated).
  const auto q = cam.project({0.0, -0.5, 0.01});
  const cv::Vec3b g = fa.at<cv::Vec3b>(static_cast<int>(q->pixel.y()), static_cast<int>(q->pixel.x()));
  EXPECT_GT(g[1], 60);
  EXPECT_LT(g[1], 250);
  EXPECT_NEAR(g[0], g[2], 25);
}

// A cube above a floor casts its shadow where the key light says, onto the floor only inside the plane's
// rectangle, and leaves the rest of the frame (and the id buffer) as it was.
TEST(Renderer, ShadowsFallAlongTheKeyLightInsideTheirPlane) {
  const VisualShape floor = box(3.0f, 3.0f, 0.02f, {0.6f, 0.6f, 0.6f}), cube = box(0.1f, 0.1f, 0.1f);
  const std::vector<VisualInstance> visuals = {instance(floor, {0.5f, 0.1f, -0.01f}, 1),
                                               instance(cube, {0.5f, 0.1f, 0.3f}, 2)};
  Lighting light;
  light.key_direction = Eigen::Vector3f(0.0f, 1.0f, 1.0f).normalized();  // towards the light: +y, 45 deg up
  Shadows shadows;
  shadows.planes.push_back({0.0, Eigen::Vector2d(-1.0, -1.0), Eigen::Vector2d(1.0, 0.0)});  // y <= 0 only
  shadows.caster_ids = {2};
  const Camera cam = Camera::looking_at(320, 240, 1.0, Eigen::Vector3d(0.5, -1.5, 2.0), Eigen::Vector3d(0.5, 0.0, 0.0));
  OffscreenRenderer r;
  const cv::Mat plain = r.render_color(visuals, cam, light), shaded = r.render_color(visuals, cam, light, &shadows);
  auto grey_at = [&](const cv::Mat& img, const Eigen::Vector3d& p) {
    const auto q = cam.project(p);
    const cv::Vec3b c = img.at<cv::Vec3b>(static_cast<int>(q->pixel.y()), static_cast<int>(q->pixel.x()));
    return (c[0] + c[1] + c[2]) / 3.0;
  };
  // Shadows fall away from the light: the cube's centre (z 0.3) lands on z = 0 at y = 0.1 - 0.3 = -0.2.
  // 45 % of the light removed in linear RGB is about 24 % in the sRGB frame.
  EXPECT_LT(grey_at(shaded, {0.5, -0.2, 0.0}), 0.85 * grey_at(plain, {0.5, -0.2, 0.0}));
  EXPECT_EQ(grey_at(shaded, {0.0, -0.6, 0.0}), grey_at(plain, {0.0, -0.6, 0.0}));  // lit floor elsewhere
  // Light from -y puts the shadow at y = +0.4, outside the plane's rectangle: no shadow drawn at all.
  light.key_direction = Eigen::Vector3f(0.0f, -1.0f, 1.0f).normalized();
  const cv::Mat plain2 = r.render_color(visuals, cam, light), outside = r.render_color(visuals, cam, light, &shadows);
  EXPECT_EQ(cv::norm(plain2, outside, cv::NORM_INF), 0.0);
}

TEST(Renderer, RefusesBadInput) {
  OffscreenRenderer r;
  const VisualShape b = box(0.1f, 0.1f, 0.1f);
  EXPECT_THROW(r.render_ids({instance(b, {0.5f, 0, 0.2f}, 70000)}, test_camera(64, 64)), std::invalid_argument);
  VisualShape missing;
  missing.kind = VisualShape::Kind::mesh;
  missing.mesh_path = "/nonexistent/mesh.obj";
  try {
    r.render_ids({instance(missing, {0.5f, 0, 0.2f}, 1)}, test_camera(64, 64));
    FAIL() << "a missing mesh must throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/mesh.obj"), std::string::npos) << e.what();
  }
  EXPECT_THROW(OffscreenRenderer(RenderOptions{0}), std::invalid_argument);
}

// Extents of a mesh's vertices; every normal must be unit length.
Eigen::Vector3f extents(const TriangleMesh& m) {
  EXPECT_EQ(m.positions.size(), m.normals.size());
  EXPECT_EQ(m.positions.size() % 9, 0u);
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e9f), hi = -lo;
  for (size_t i = 0; i + 2 < m.positions.size(); i += 3) {
    const Eigen::Vector3f p(m.positions[i], m.positions[i + 1], m.positions[i + 2]);
    const Eigen::Vector3f n(m.normals[i], m.normals[i + 1], m.normals[i + 2]);
    lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    EXPECT_NEAR(n.norm(), 1.0f, 1e-4f);
  }
  return hi - lo;
}

TEST(Meshes, PrimitivesFollowTheVisualShapeConventions) {
  EXPECT_TRUE(extents(make_unit_box()).isApprox(Eigen::Vector3f(1, 1, 1), 1e-5f));
  EXPECT_TRUE(extents(make_unit_cylinder(16)).isApprox(Eigen::Vector3f(2, 2, 1), 1e-5f));
  EXPECT_TRUE(extents(make_unit_sphere(12, 8)).isApprox(Eigen::Vector3f(2, 2, 2), 1e-3f));
  // Capsule: radius 0.1, straight part 0.3 (Bullet's convention): 0.5 long in all.
  EXPECT_TRUE(extents(make_capsule(0.1f, 0.3f, 12, 4)).isApprox(Eigen::Vector3f(0.2f, 0.2f, 0.5f), 1e-3f));
}

TEST(Meshes, SceneMeshFilesLoad) {
  const TriangleMesh gear = load_mesh_file(std::string(H2RAT_SIM_ASSETS) + "/scene/gear_z16.obj");
  const TriangleMesh broken = load_mesh_file(std::string(H2RAT_SIM_ASSETS) + "/scene/gear_z16_missing.obj");
  const Eigen::Vector3f e = extents(gear);
  EXPECT_NEAR(e.x(), 0.104f, 0.002f);  // tip diameter
  EXPECT_NEAR(e.z(), 0.020f, 1e-4f);   // thickness
  EXPECT_EQ(gear.vertex_count(), broken.vertex_count());  // same outline sampling, three teeth ground off
  EXPECT_FALSE(gear.positions == broken.positions);
}

}  // namespace
}  // namespace h2rat::sim::render
