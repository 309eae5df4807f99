// A scene set up in a physics World (bodies, and the arm unless asked not to) and one rendered view of it:
// what `h2rat_sim scene` prints, and what tests and benchmarks render.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "sim/physics/world.h"
#include "sim/render/camera.h"
#include "sim/render/renderer.h"
#include "sim/scene/scene.h"

namespace h2rat::sim::scene {

struct SceneWorld {
  SceneLayout layout;
  std::unique_ptr<World> world;
};

// The layout for (scenario, seed) added to a fresh World with `physics`; with_arm adds the JACO2 at
// layout.arm_base in its start pose (Home).
SceneWorld make_scene_world(Scenario scenario, std::uint32_t seed, bool with_arm = true,
                            const World::Options& physics = {}, Props props = Props::none);

struct RenderedView {
  render::Camera camera;
  cv::Mat color;  // CV_8UC3 BGR
  cv::Mat ids;    // CV_16UC1 entity ids, 0 = background
};

// Shadows of the objects and the arm on the layout's flat supports.
render::Shadows scene_shadows(const World& world, const SceneLayout& layout);

// Renders the world as it is now through the layout's camera at width x height.
RenderedView render_view(const World& world, const SceneLayout& layout, render::OffscreenRenderer& renderer,
                         int width, int height);

// Pixel count per entity id in an id buffer (index = id).
std::vector<long> id_pixel_counts(const cv::Mat& ids, int max_id);

// The legend of a view as JSON: camera intrinsics and pose, every entity with its kind and pixel count, and
// the layout's named places.
nlohmann::json view_legend(const World& world, const SceneLayout& layout, const RenderedView& view);

const char* entity_kind_name(EntityKind kind);

}  // namespace h2rat::sim::scene
