// Off-screen rendering of VisualInstances through OSMesa (Mesa's software rasteriser; no display, no X).
//
// Two passes per frame:
//  - colour: fixed-function GL lighting (a directional key light, a weaker fill light, ambient), opaque
//    shapes first, then translucent ones (water) back to front; rendered at `supersample` times the size and
//    averaged down (anti-aliasing), then converted from linear RGB (visual.h's colours) to sRGB;
//  - ids: every shape drawn in a flat colour that encodes its entity id; no lighting, blending, dithering or
//    anti-aliasing, so each pixel holds exactly one id (0 = background).
//
// Determinism: Mesa's llvmpipe rasterises the same commands to the same bits; with LP_NUM_THREADS=0 (what the
// renderer sets when the variable is unset, before the first context is made) it also runs on one core, which
// keeps parallel dataset workers from fighting over cores.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sim/render/camera.h"
#include "sim/render/mesh.h"
#include "sim/visual.h"

namespace h2rat::sim::render {

struct Lighting {
  Eigen::Vector3f key_direction = Eigen::Vector3f(0.3f, 0.4f, 1.0f).normalized();  // towards the light, world
  Eigen::Vector3f key_color = Eigen::Vector3f(0.85f, 0.82f, 0.78f);
  Eigen::Vector3f fill_direction = Eigen::Vector3f(-0.5f, -0.3f, 0.6f).normalized();
  Eigen::Vector3f fill_color = Eigen::Vector3f(0.25f, 0.27f, 0.30f);
  Eigen::Vector3f ambient = Eigen::Vector3f(0.22f, 0.22f, 0.24f);
  Eigen::Vector3f background = Eigen::Vector3f(0.05f, 0.05f, 0.06f);  // linear RGB where nothing is drawn
  float specular = 0.15f;                                               // white highlight strength
};

// Shadows cast by the key light onto horizontal rectangles (a table top, a conveyor belt): the casters'
// geometry flattened onto the plane along the light and drawn darkening, each pixel once (stencil), clipped
// to the rectangle. Cheap and exact for flat supports, which is where shadows tell a person what rests where.
struct ShadowPlane {
  double z = 0.0;                      // height of the surface (world)
  Eigen::Vector2d min_xy, max_xy;      // its extent
};
struct Shadows {
  std::vector<ShadowPlane> planes;
  std::vector<int> caster_ids;  // entity ids whose shapes cast shadows (objects, arm links)
  float darkness = 0.45f;       // fraction of the light taken away in the shadow
};

struct RenderOptions {
  int supersample = 2;  // colour pass rendered at this many times the size per axis (1 = no anti-aliasing)
};

class OffscreenRenderer {
 public:
  explicit OffscreenRenderer(RenderOptions options = {});
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // The lit colour image at the camera's size, CV_8UC3, BGR.
  cv::Mat render_color(const std::vector<VisualInstance>& visuals, const Camera& camera, const Lighting& lighting,
                       const Shadows* shadows = nullptr);

  // The id buffer at the camera's size, CV_16UC1: the entity id of the nearest surface per pixel, 0 where the
  // background shows. Entity ids must be in 0..65535.
  cv::Mat render_ids(const std::vector<VisualInstance>& visuals, const Camera& camera);

 private:
  struct Context;
  unsigned char* make_current(int width, int height, int pass);  // pass 0 colour, 1 ids
  void draw(const VisualInstance& v, const Eigen::Matrix4d& view, bool for_ids);
  void load_camera(const Camera& camera, Eigen::Matrix4d& view);
  void draw_shadows(const std::vector<VisualInstance>& visuals, const Eigen::Matrix4d& view,
                    const Lighting& lighting, const Shadows& shadows);

  RenderOptions options_;
  std::unique_ptr<Context> context_;
  MeshLibrary meshes_;
};

// A colour picture of an id buffer for people (each id a distinct hue, 0 black); CV_8UC3 BGR.
cv::Mat colorize_ids(const cv::Mat& ids);

}  // namespace h2rat::sim::render
