#include "sim/scene/scene_view.h"

#include <stdexcept>

#include "sim/physics/arm.h"

namespace h2rat::sim::scene {

SceneWorld make_scene_world(Scenario scenario, std::uint32_t seed, bool with_arm, const World::Options& physics,
                            Props props) {
  SceneWorld s;
  s.layout = make_scene(scenario, seed, props);
  s.world = std::make_unique<World>(physics);
  add_to_world(s.layout, *s.world);
  if (with_arm) {
    ArmOptions options;
    options.base_pose = s.layout.arm_base;
    s.world->add_arm(options);
  }
  return s;
}

render::Shadows scene_shadows(const World& world, const SceneLayout& layout) {
  render::Shadows shadows;
  shadows.planes = layout.shadow_planes;
  for (const Entity& e : world.entities()) {
    if (e.kind == EntityKind::object || e.kind == EntityKind::arm_link) shadows.caster_ids.push_back(e.id);
  }
  return shadows;
}

RenderedView render_view(const World& world, const SceneLayout& layout, render::OffscreenRenderer& renderer,
                         int width, int height) {
  RenderedView view{layout.camera.resized(width, height), {}, {}};
  std::vector<VisualInstance> visuals;
  world.visuals(visuals);
  const render::Shadows shadows = scene_shadows(world, layout);
  view.color = renderer.render_color(visuals, view.camera, layout.lighting, &shadows);
  view.ids = renderer.render_ids(visuals, view.camera);
  return view;
}

std::vector<long> id_pixel_counts(const cv::Mat& ids, int max_id) {
  if (ids.type() != CV_16UC1) throw std::invalid_argument("id buffer must be CV_16UC1");
  std::vector<long> counts(static_cast<size_t>(max_id) + 1, 0);
  for (int y = 0; y < ids.rows; ++y) {
    const auto* row = ids.ptr<unsigned short>(y);
    for (int x = 0; x < ids.cols; ++x) {
      if (row[x] <= max_id) ++counts[row[x]];
    }
  }
  return counts;
}

const char* entity_kind_name(EntityKind kind) {
  switch (kind) {
    case EntityKind::background: return "background";
    case EntityKind::arm_link: return "arm_link";
    case EntityKind::object: return "object";
    case EntityKind::furniture: return "furniture";
    case EntityKind::person: return "person";
  }
  return "unknown";
}

nlohmann::json view_legend(const World& world, const SceneLayout& layout, const RenderedView& view) {
  int max_id = 0;
  for (const Entity& e : world.entities()) max_id = std::max(max_id, e.id);
  const std::vector<long> counts = id_pixel_counts(view.ids, max_id);
  nlohmann::json j;
  j["scenario"] = scenario_name(layout.scenario);
  j["seed"] = layout.seed;
  const render::Intrinsics& in = view.camera.intrinsics();
  j["camera"] = {{"width", in.width}, {"height", in.height}, {"fx", in.fx}, {"fy", in.fy}, {"cx", in.cx},
                 {"cy", in.cy}, {"convention", "x right, y down, z forward; pose = camera to world"}};
  nlohmann::json pose = nlohmann::json::array();
  const Eigen::Matrix4d m = view.camera.pose().matrix();
  for (int r = 0; r < 4; ++r) pose.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  j["camera"]["pose"] = pose;
  j["entities"] = nlohmann::json::array();
  for (const Entity& e : world.entities()) {
    j["entities"].push_back({{"id", e.id}, {"name", e.name}, {"kind", entity_kind_name(e.kind)},
                             {"pixels", counts[static_cast<size_t>(e.id)]}});
  }
  j["places"] = nlohmann::json::array();
  for (const Place& p : layout.places) {
    const Eigen::Vector3d& x = p.position;
    j["places"].push_back({{"name", p.name}, {"position", {x.x(), x.y(), x.z()}}, {"radius", p.radius}});
  }
  return j;
}

}  // namespace h2rat::sim::scene
