#include "sim/scene/scene.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <btBulletDynamicsCommon.h>

#include "sim/physics/robot_description.h"
#include "sim/scene/scene_parts.h"

namespace h2rat::sim::scene {

const char* scenario_name(Scenario s) { return s == Scenario::kitchen ? "kitchen" : "factory"; }

Scenario parse_scenario(const std::string& name) {
  if (name == "kitchen") return Scenario::kitchen;
  if (name == "factory") return Scenario::factory;
  throw std::invalid_argument("unknown scenario '" + name + "' (expected kitchen or factory)");
}

const SceneObject& SceneLayout::object(const std::string& name) const {
  for (const SceneObject& o : objects) {
    if (o.name == name) return o;
  }
  throw std::out_of_range("the " + std::string(scenario_name(scenario)) + " scene has no object '" + name + "'");
}

bool SceneLayout::has_object(const std::string& name) const {
  return std::any_of(objects.begin(), objects.end(), [&](const SceneObject& o) { return o.name == name; });
}

const Place& SceneLayout::place(const std::string& name) const {
  for (const Place& p : places) {
    if (p.name == name) return p;
  }
  throw std::out_of_range("the " + std::string(scenario_name(scenario)) + " scene has no place '" + name + "'");
}

SceneLayout make_scene(Scenario scenario, std::uint32_t seed, Props props) {
  SceneLayout L = scenario == Scenario::kitchen ? make_kitchen(seed) : make_factory(seed);
  if (props == Props::none) return L;
  if (scenario == Scenario::kitchen) add_kitchen_props(L, props);
  else add_factory_props(L, props);
  return L;
}

std::string scene_mesh(const std::string& file_name) { return sim_assets_dir() + "/scene/" + file_name; }

namespace {

btTransform to_bt(const Eigen::Isometry3d& pose) {
  const Eigen::Matrix3d& r = pose.linear();
  btMatrix3x3 basis(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2));
  const Eigen::Vector3d& t = pose.translation();
  return btTransform(basis, btVector3(t.x(), t.y(), t.z()));
}

std::unique_ptr<btCollisionShape> make_shape(const CollisionPart& part) {
  const Eigen::Vector3d& s = part.size;
  switch (part.kind) {
    case VisualShape::Kind::box:
      return std::make_unique<btBoxShape>(btVector3(0.5 * s.x(), 0.5 * s.y(), 0.5 * s.z()));
    case VisualShape::Kind::cylinder:
      return std::make_unique<btCylinderShapeZ>(btVector3(s.x(), s.x(), 0.5 * s.z()));
    case VisualShape::Kind::sphere:
      return std::make_unique<btSphereShape>(s.x());
    case VisualShape::Kind::capsule:
      return std::make_unique<btCapsuleShapeZ>(s.x(), s.z());
    case VisualShape::Kind::mesh:
      break;
  }
  throw std::invalid_argument("scene collision parts must be primitives, not meshes");
}

}  // namespace

void add_to_world(const SceneLayout& layout, World& world) {
  for (const SceneObject& o : layout.objects) {
    if (o.collision.empty()) throw std::invalid_argument("scene object '" + o.name + "' has no collision shape");
    RigidBodySpec spec;
    spec.name = o.name;
    spec.kind = o.kind;
    spec.mass = o.mass;
    spec.pose = o.pose;
    spec.surface = o.surface;
    spec.visuals = o.visuals;
    const bool single = o.collision.size() == 1 && o.collision[0].local.isApprox(Eigen::Isometry3d::Identity());
    if (single) {
      spec.shape = make_shape(o.collision[0]);
    } else {
      auto compound = std::make_unique<btCompoundShape>(/*enableDynamicAabbTree=*/true,
                                                        static_cast<int>(o.collision.size()));
      for (const CollisionPart& part : o.collision) {
        spec.child_shapes.push_back(make_shape(part));
        compound->addChildShape(to_bt(part.local), spec.child_shapes.back().get());
      }
      spec.shape = std::move(compound);
    }
    world.add_body(std::move(spec));
  }
}

void layout_visuals(const SceneLayout& layout, std::vector<VisualInstance>& out, std::vector<Entity>& entities) {
  int id = 0;
  for (const SceneObject& o : layout.objects) {
    ++id;
    entities.push_back(Entity{id, o.name, o.kind});
    const Eigen::Isometry3f body = o.pose.cast<float>();
    for (const BodyVisual& v : o.visuals) {
      VisualInstance inst;
      inst.shape = &v.shape;
      inst.pose = body * v.local;
      inst.entity_id = id;
      out.push_back(inst);
    }
  }
}

// ---- parts ---------------------------------------------------------------------------------------------
namespace parts {

Eigen::Vector3f Rng::jitter(const Eigen::Vector3f& base, double spread) {
  Eigen::Vector3f c;
  for (int i = 0; i < 3; ++i) c[i] = std::clamp(static_cast<float>(base[i] * uniform(1 - spread, 1 + spread)), 0.f, 1.f);
  return c;
}

Eigen::Isometry3d at(double x, double y, double z, double yaw) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return p;
}

Eigen::Isometry3f atf(double x, double y, double z, double yaw) { return at(x, y, z, yaw).cast<float>(); }

Eigen::Isometry3f rotated_x(const Eigen::Isometry3f& pose, double angle) {
  return pose * Eigen::AngleAxisf(static_cast<float>(angle), Eigen::Vector3f::UnitX());
}
Eigen::Isometry3f rotated_y(const Eigen::Isometry3f& pose, double angle) {
  return pose * Eigen::AngleAxisf(static_cast<float>(angle), Eigen::Vector3f::UnitY());
}

VisualShape box_shape(const Eigen::Vector3f& extents, const Eigen::Vector3f& color, float alpha) {
  VisualShape s;
  s.kind = VisualShape::Kind::box, s.size = extents, s.color = color, s.alpha = alpha;
  return s;
}
VisualShape cylinder_shape(float radius, float length, const Eigen::Vector3f& color, float alpha) {
  VisualShape s;
  s.kind = VisualShape::Kind::cylinder, s.size = {radius, radius, length}, s.color = color, s.alpha = alpha;
  return s;
}
VisualShape sphere_shape(float radius, const Eigen::Vector3f& color) {
  VisualShape s;
  s.kind = VisualShape::Kind::sphere, s.size = Eigen::Vector3f::Constant(radius), s.color = color;
  return s;
}
VisualShape capsule_shape(float radius, float length, const Eigen::Vector3f& color) {
  VisualShape s;
  s.kind = VisualShape::Kind::capsule, s.size = {radius, radius, length}, s.color = color;
  return s;
}
VisualShape mesh_shape(const std::string& file_name, const Eigen::Vector3f& color, float scale, float alpha) {
  VisualShape s;
  s.kind = VisualShape::Kind::mesh, s.mesh_path = scene_mesh(file_name);
  s.mesh_scale = Eigen::Vector3f::Constant(scale), s.color = color, s.alpha = alpha;
  return s;
}

void add_visual(SceneObject& o, const VisualShape& shape, const Eigen::Isometry3d& local) {
  o.visuals.push_back(BodyVisual{shape, local.cast<float>()});
}

void add_box(SceneObject& o, const Eigen::Vector3d& extents, const Eigen::Isometry3d& local,
             const Eigen::Vector3f& color) {
  o.collision.push_back({VisualShape::Kind::box, extents, local});
  add_visual(o, box_shape(extents.cast<float>(), color), local);
}

void add_cylinder(SceneObject& o, double radius, double length, const Eigen::Isometry3d& local,
                  const Eigen::Vector3f& color) {
  o.collision.push_back({VisualShape::Kind::cylinder, Eigen::Vector3d(radius, radius, length), local});
  add_visual(o, cylinder_shape(static_cast<float>(radius), static_cast<float>(length), color), local);
}

void add_sphere(SceneObject& o, double radius, const Eigen::Isometry3d& local, const Eigen::Vector3f& color) {
  o.collision.push_back({VisualShape::Kind::sphere, Eigen::Vector3d::Constant(radius), local});
  add_visual(o, sphere_shape(static_cast<float>(radius), color), local);
}

void add_limb(SceneObject& o, const Eigen::Vector3d& from, const Eigen::Vector3d& to, double radius,
              const Eigen::Vector3f& color) {
  const Eigen::Vector3d axis = to - from;
  Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
  local.translation() = 0.5 * (from + to);
  local.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis.normalized()).toRotationMatrix();
  const double length = axis.norm();
  o.collision.push_back({VisualShape::Kind::capsule, Eigen::Vector3d(radius, radius, length), local});
  add_visual(o, capsule_shape(static_cast<float>(radius), static_cast<float>(length), color), local);
}

SceneObject make_table(const std::string& name, const Eigen::Vector2d& centre, const Eigen::Vector2d& size,
                       double top_z, double thickness, const Eigen::Vector3f& top_color,
                       const Eigen::Vector3f& leg_color, double leg_size) {
  SceneObject t;
  t.name = name;
  t.kind = EntityKind::furniture;
  t.pose = at(centre.x(), centre.y(), top_z - 0.5 * thickness);
  add_box(t, {size.x(), size.y(), thickness}, Eigen::Isometry3d::Identity(), top_color);
  const double leg_h = top_z - thickness;
  for (int sx : {-1, 1}) {
    for (int sy : {-1, 1}) {
      const double x = sx * (0.5 * size.x() - 0.06), y = sy * (0.5 * size.y() - 0.06);
      add_box(t, {leg_size, leg_size, leg_h}, at(x, y, -0.5 * thickness - 0.5 * leg_h), leg_color);
    }
  }
  return t;
}

SceneObject make_bin(const std::string& name, const Eigen::Isometry3d& pose, const Eigen::Vector3d& outer,
                     double wall, const Eigen::Vector3f& color) {
  SceneObject b;
  b.name = name;
  b.kind = EntityKind::object;
  b.pose = pose;
  const double h = outer.z();
  const Eigen::Vector3f inside = color * 0.7f;  // a darker floor reads as the inside of a bin
  b.collision.push_back({VisualShape::Kind::box, {outer.x(), outer.y(), wall}, at(0, 0, 0.5 * wall)});
  add_visual(b, box_shape(Eigen::Vector3f(outer.x(), outer.y(), wall).cast<float>(), inside), at(0, 0, 0.5 * wall));
  for (int s : {-1, 1}) {
    add_box(b, {wall, outer.y(), h}, at(s * 0.5 * (outer.x() - wall), 0, 0.5 * h), color);
    add_box(b, {outer.x() - 2 * wall, wall, h}, at(0, s * 0.5 * (outer.y() - wall), 0.5 * h), color);
  }
  return b;
}

void add_room(SceneLayout& layout, double x0, double x1, double y0, double y1, double height,
              const Eigen::Vector3f& floor_color, const Eigen::Vector3f& wall_color) {
  const double t = 0.1;
  SceneObject floor;
  floor.name = "floor";
  floor.kind = EntityKind::furniture;
  floor.pose = at(0.5 * (x0 + x1), 0.5 * (y0 + y1), -0.5 * t);
  add_box(floor, {x1 - x0, y1 - y0, t}, Eigen::Isometry3d::Identity(), floor_color);
  layout.objects.push_back(std::move(floor));

  SceneObject walls;
  walls.name = "walls";
  walls.kind = EntityKind::furniture;
  walls.pose = at(0, 0, 0);
  add_box(walls, {t, y1 - y0, height}, at(x1 + 0.5 * t, 0.5 * (y0 + y1), 0.5 * height), wall_color);
  add_box(walls, {x1 - x0, t, height}, at(0.5 * (x0 + x1), y1 + 0.5 * t, 0.5 * height), wall_color * 0.93f);
  add_box(walls, {x1 - x0, t, height}, at(0.5 * (x0 + x1), y0 - 0.5 * t, 0.5 * height), wall_color * 0.93f);
  // Skirting boards: a darker strip where walls meet the floor helps the eye read the room's corners.
  const Eigen::Vector3f skirting = wall_color * 0.55f;
  add_visual(walls, box_shape({0.02f, static_cast<float>(y1 - y0), 0.1f}, skirting), at(x1 - 0.01, 0.5 * (y0 + y1), 0.05));
  add_visual(walls, box_shape({static_cast<float>(x1 - x0), 0.02f, 0.1f}, skirting), at(0.5 * (x0 + x1), y1 - 0.01, 0.05));
  add_visual(walls, box_shape({static_cast<float>(x1 - x0), 0.02f, 0.1f}, skirting), at(0.5 * (x0 + x1), y0 + 0.01, 0.05));
  layout.objects.push_back(std::move(walls));
}

render::Camera robot_camera(Rng& rng, const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                            double vertical_fov) {
  const Eigen::Vector3d jitter_eye(rng.uniform(-0.03, 0.03), rng.uniform(-0.04, 0.04), rng.uniform(-0.03, 0.03));
  const Eigen::Vector3d jitter_target(rng.uniform(-0.03, 0.03), rng.uniform(-0.04, 0.04), rng.uniform(-0.02, 0.02));
  const double fov = vertical_fov * rng.uniform(0.97, 1.03);
  return render::Camera::looking_at(1280, 720, fov, eye + jitter_eye, target + jitter_target);
}

}  // namespace parts
}  // namespace h2rat::sim::scene
