// The factory: the robot at a workbench with a conveyor across it; gears lie on the belt, one of them defective
// (teeth missing); a red reject bin and a green good-parts bin stand on the bench. Task (nominal run): pick the
// defective gear and drop it in the red bin.
#include <algorithm>
#include <stdexcept>
#include <cmath>
#include <string>
#include <vector>

#include "sim/scene/scene.h"
#include "sim/scene/scene_meshes.h"
#include "sim/scene/scene_parts.h"

namespace h2rat::sim::scene {
namespace {

using namespace parts;
using Eigen::Vector3d;
using Eigen::Vector3f;

constexpr double kPi = 3.14159265358979323846;

const Vector3f kGearMetals[] = {{0.56f, 0.57f, 0.60f}, {0.62f, 0.45f, 0.16f}, {0.30f, 0.32f, 0.36f},
                                {0.15f, 0.28f, 0.55f}};

struct Conveyor {
  double cx, belt_top, belt_half_width, half_length;
};

SceneObject make_conveyor(const Conveyor& c, double bench_top) {
  SceneObject k;
  k.name = "conveyor";
  k.kind = EntityKind::furniture;
  k.pose = at(c.cx, 0, bench_top);
  const double belt_t = 0.012, frame_h = c.belt_top - bench_top - belt_t;
  const double w = 2 * c.belt_half_width, len = 2 * c.half_length;
  const Vector3f frame_color(0.22f, 0.24f, 0.27f), belt(0.06f, 0.06f, 0.065f), rail(0.75f, 0.62f, 0.08f);
  add_box(k, {w, len, frame_h}, at(0, 0, 0.5 * frame_h), frame_color);
  add_box(k, {w, len, belt_t}, at(0, 0, frame_h + 0.5 * belt_t), belt);
  // Side rails, 3 cm above the belt: the edge the arm must not hit.
  const double rail_h = frame_h + belt_t + 0.03;
  for (int s : {-1, 1}) {
    add_box(k, {0.02, len, rail_h}, at(s * (c.belt_half_width + 0.01), 0, 0.5 * rail_h), rail);
  }
  // Rollers at both ends and slats across the belt (visual) so it reads as a conveyor, not a box.
  for (int s : {-1, 1}) {
    Eigen::Isometry3d roller = at(0, s * c.half_length, frame_h);
    roller.linear() = Eigen::AngleAxisd(0.5 * kPi, Vector3d::UnitY()).toRotationMatrix();
    add_cylinder(k, 0.035, w, roller, frame_color * 1.4f);
  }
  for (double y = -c.half_length + 0.05; y < c.half_length; y += 0.1) {
    add_visual(k, box_shape({static_cast<float>(w), 0.006f, 0.002f}, belt * 2.2f), at(0, y, frame_h + belt_t + 0.0005));
  }
  return k;
}

SceneObject make_gear(const std::string& name, const meshes::GearMesh& g, bool defective, double scale,
                      const Eigen::Isometry3d& base_pose, const Vector3f& color) {
  SceneObject o;
  o.name = name;
  o.kind = EntityKind::object;
  const double t = g.thickness * scale, r = g.tip_radius * scale;
  o.mass = 0.12 + 40.0 * r * r;  // a plastic or aluminium part: 0.17..0.25 kg
  o.pose = base_pose * at(0, 0, 0.5 * t);
  o.collision.push_back({VisualShape::Kind::cylinder, Vector3d(r, r, t), Eigen::Isometry3d::Identity()});
  const std::string file = "gear_z" + std::to_string(g.teeth) + (defective ? "_missing.obj" : ".obj");
  add_visual(o, mesh_shape(file, color, static_cast<float>(scale)), at(0, 0, -0.5 * t));
  o.surface.friction = 1.0;
  return o;
}

// A machine cabinet and a parts rack in the background: what says "workshop" at a glance.
SceneObject make_machine(double x, double y, const Vector3f& paint) {
  SceneObject m;
  m.name = "machine";
  m.kind = EntityKind::furniture;
  m.pose = at(x, y, 0);
  add_box(m, {0.8, 0.9, 1.6}, at(0, 0, 0.8), paint);
  add_visual(m, box_shape({0.01f, 0.5f, 0.45f}, Vector3f(0.20f, 0.30f, 0.35f), 1.0f), at(-0.405, 0.05, 1.05));
  add_visual(m, box_shape({0.01f, 0.16f, 0.22f}, Vector3f(0.05f, 0.05f, 0.05f)), at(-0.405, -0.32, 1.15));
  add_visual(m, sphere_shape(0.025f, Vector3f(0.8f, 0.05f, 0.03f)), at(-0.41, -0.32, 0.88));
  add_visual(m, box_shape({0.01f, 0.9f, 0.08f}, Vector3f(0.06f, 0.06f, 0.06f)), at(-0.405, 0, 0.1));
  return m;
}

SceneObject make_rack(double x, double y, Rng& rng) {
  SceneObject r;
  r.name = "parts_rack";
  r.kind = EntityKind::furniture;
  r.pose = at(x, y, 0);
  const Vector3f steel(0.16f, 0.26f, 0.50f), shelf(0.55f, 0.55f, 0.55f);
  for (int sy : {-1, 1}) {
    add_box(r, {0.05, 0.05, 1.9}, at(-0.2, 0.55 * sy, 0.95), steel);
    add_box(r, {0.05, 0.05, 1.9}, at(0.2, 0.55 * sy, 0.95), steel);
  }
  for (double z : {0.3, 0.9, 1.5}) {
    add_box(r, {0.45, 1.15, 0.03}, at(0, 0, z), shelf);
    for (int k = 0; k < 3; ++k) {  // cardboard boxes and crates on the shelves
      const double w = rng.uniform(0.22, 0.3), h = rng.uniform(0.15, 0.3);
      add_visual(r, box_shape({0.34f, static_cast<float>(w), static_cast<float>(h)},
                              rng.jitter(Vector3f(0.50f, 0.34f, 0.16f), 0.15)),
                 at(0, -0.36 + 0.36 * k, z + 0.015 + 0.5 * h));
    }
  }
  return r;
}

// Yellow and black hazard stripes on the floor along the bench's sides (positions in the world).
void add_floor_markings(SceneObject& floor_object, double x0, double x1, double y) {
  const Vector3f yellow(0.85f, 0.65f, 0.02f), black(0.03f, 0.03f, 0.03f);
  const Eigen::Isometry3d to_local = floor_object.pose.inverse();
  add_visual(floor_object, box_shape({static_cast<float>(x1 - x0), 0.10f, 0.002f}, yellow),
             to_local * at(0.5 * (x0 + x1), y, 0.001));
  for (double x = x0 + 0.05; x < x1 - 0.05; x += 0.16) {
    add_visual(floor_object, box_shape({0.05f, 0.10f, 0.002f}, black), to_local * at(x, y, 0.0015, 0.6));
  }
}

}  // namespace

SceneLayout make_factory(std::uint32_t seed) {
  Rng rng(seed);
  SceneLayout L;
  L.scenario = Scenario::factory;
  L.seed = seed;
  const double top = 0.80 + rng.uniform(-0.01, 0.01);
  L.work_surface_z = top;
  L.arm_base = at(0, 0, top);

  add_room(L, -1.6, 2.3, -2.0, 2.0, 3.2, rng.jitter(Vector3f(0.33f, 0.33f, 0.32f), 0.06),
           rng.jitter(Vector3f(0.62f, 0.66f, 0.68f), 0.06));
  for (SceneObject& o : L.objects) {
    if (o.name != "floor") continue;
    add_floor_markings(o, -1.2, 1.2, 1.0);
    add_floor_markings(o, -1.2, 1.2, -1.0);
  }

  // Workbench: steel frame, grey top; the arm base stands at its near edge.
  L.objects.push_back(make_table("workbench", {0.30, 0.0}, {0.92, 1.7}, top, 0.05,
                                 rng.jitter(Vector3f(0.42f, 0.44f, 0.46f), 0.05), Vector3f(0.16f, 0.26f, 0.50f), 0.07));

  const Conveyor conveyor{0.46 + rng.uniform(-0.005, 0.005), top + 0.065, 0.17, 0.80};
  L.objects.push_back(make_conveyor(conveyor, top));
  L.shadow_planes.push_back({top, Eigen::Vector2d(0.30 - 0.46, -0.85), Eigen::Vector2d(0.30 + 0.46, 0.85)});
  L.shadow_planes.push_back({conveyor.belt_top, Eigen::Vector2d(conveyor.cx - conveyor.belt_half_width, -conveyor.half_length),
                             Eigen::Vector2d(conveyor.cx + conveyor.belt_half_width, conveyor.half_length)});

  // Bins on the bench in front of the conveyor; which side is red varies with the seed.
  const bool red_on_right = rng.coin();
  const Vector3d bin_outer(meshes::kBinOuterX, meshes::kBinOuterY, meshes::kBinHeight);  // x: towards the conveyor
  const double bin_wall = meshes::kBinWall;
  const Vector3d red_xy(0.165 + rng.uniform(-0.005, 0.005), (red_on_right ? -1 : 1) * (0.37 + rng.uniform(-0.02, 0.02)), top);
  const Vector3d green_xy(0.165 + rng.uniform(-0.005, 0.005), (red_on_right ? 1 : -1) * (0.37 + rng.uniform(-0.02, 0.02)), top);
  L.objects.push_back(make_bin("red_bin", at(red_xy.x(), red_xy.y(), top, rng.uniform(-0.03, 0.03)), bin_outer,
                               bin_wall, rng.jitter(Vector3f(0.70f, 0.05f, 0.04f), 0.06)));
  L.objects.back().colour = "red";
  L.objects.push_back(make_bin("green_bin", at(green_xy.x(), green_xy.y(), top, rng.uniform(-0.03, 0.03)), bin_outer,
                               bin_wall, rng.jitter(Vector3f(0.06f, 0.50f, 0.10f), 0.06)));
  L.objects.back().colour = "green";

  // Gears on the belt: 3..6, one defective, no two overlapping, leaving one stretch of belt empty (for
  // "reaches into an empty part of the bench"), all within the arm's 0.3..0.6 m. Sizes are drawn first and
  // placed largest first (rejection sampling with a fixed number of draws, so the layout stays a pure function
  // of the seed); with five or six gears only the two smaller sizes are used so that they fit.
  // The camera is drawn first so that no gear hides behind the arm's base column as the camera sees it.
  L.camera = robot_camera(rng, Vector3d(-0.55, 0.55, top + 0.88), Vector3d(0.42, -0.04, top + 0.0), 54.0 * kPi / 180);
  const Eigen::Vector2d eye_xy = L.camera.pose().translation().head<2>();
  const Eigen::Vector2d base_xy = L.arm_base.translation().head<2>();
  auto behind_base = [&](const Vector3d& c, double r) {
    const Eigen::Vector2d d = c.head<2>() - eye_xy;
    const double t = std::clamp((base_xy - eye_xy).dot(d) / d.squaredNorm(), 0.0, 1.0);
    return (eye_xy + t * d - base_xy).norm() < 0.05 + r + 0.03;  // link_base radius ~0.045
  };
  const int wanted = rng.integer(3, 6);
  const double empty_y = (rng.coin() ? 1 : -1) * 0.29;
  const Vector3f metal = kGearMetals[rng.integer(0, 3)];
  struct Draft {
    const meshes::GearMesh* mesh;
    double scale, radius;
    Vector3d centre;
  };
  std::vector<Draft> drafts;
  for (int i = 0; i < wanted; ++i) {
    const meshes::GearMesh& mesh = meshes::kGears[rng.integer(0, wanted >= 5 ? 1 : 2)];
    const double scale = rng.uniform(0.93, 1.05);
    drafts.push_back({&mesh, scale, mesh.tip_radius * scale, Vector3d::Zero()});
  }
  std::stable_sort(drafts.begin(), drafts.end(), [](const Draft& a, const Draft& b) { return a.radius > b.radius; });
  std::vector<Draft> placed;
  for (Draft d : drafts) {
    bool ok = false;
    for (int attempt = 0; attempt < 1200 && !ok; ++attempt) {
      if (attempt == 600) {  // no room for this size: try the smallest gear instead
        d.mesh = &meshes::kGears[0];
        d.scale = 0.93;
        d.radius = d.mesh->tip_radius * d.scale;
      }
      const double r = d.radius;
      const double x_room = conveyor.belt_half_width - r - 0.045;  // finger room from the rails
      d.centre = Vector3d(conveyor.cx + rng.uniform(-x_room, x_room), rng.uniform(-0.40, 0.40), conveyor.belt_top);
      const double reach = d.centre.head<2>().norm();
      ok = reach > 0.30 + r && reach < 0.60 - 0.5 * r && std::abs(d.centre.y() - empty_y) > 0.05 + r &&
           !behind_base(d.centre, r);
      for (const Draft& p : placed) ok = ok && (p.centre - d.centre).head<2>().norm() > p.radius + r + 0.04;
    }
    if (ok) placed.push_back(d);
  }
  const int defective = rng.integer(0, static_cast<int>(placed.size()) - 1);
  for (int i = 0; i < static_cast<int>(placed.size()); ++i) {
    const Draft& d = placed[static_cast<size_t>(i)];
    const bool is_defective = i == defective;
    const std::string name = is_defective ? "gear_defective" : "gear_" + std::to_string(i + (i < defective ? 1 : 0));
    L.objects.push_back(make_gear(name, *d.mesh, is_defective, d.scale,
                                  at(d.centre.x(), d.centre.y(), d.centre.z(), rng.uniform(-kPi, kPi)),
                                  rng.jitter(metal, 0.05)));
    L.places.push_back({is_defective ? "defective_gear_start" : name + "_start", d.centre, d.radius,
                        is_defective ? "the defective gear's bottom centre at the start" : "a good gear at the start"});
  }

  L.objects.push_back(make_machine(1.85, 0.95 + rng.uniform(-0.1, 0.1), rng.jitter(Vector3f(0.75f, 0.45f, 0.05f), 0.08)));
  L.objects.push_back(make_rack(1.95, -0.95 + rng.uniform(-0.1, 0.1), rng));

  const double inner_half = 0.5 * std::min(bin_outer.x(), bin_outer.y()) - bin_wall;
  L.places.insert(L.places.begin(), {
      {"arm_base", L.arm_base.translation(), 0.05, "bottom of the JACO2's link_base"},
      {"bench_top", Vector3d(0.30, 0.0, top), 0.45, "centre of the workbench top"},
      {"conveyor", Vector3d(conveyor.cx, 0.0, conveyor.belt_top), conveyor.belt_half_width, "belt centre, on its surface"},
      {"red_bin", Vector3d(red_xy.x(), red_xy.y(), top + bin_outer.z()), inner_half, "reject bin opening (rim height)"},
      {"green_bin", Vector3d(green_xy.x(), green_xy.y(), top + bin_outer.z()), inner_half, "good-parts bin opening (rim height)"},
      {"bench_empty", Vector3d(conveyor.cx, empty_y, conveyor.belt_top), 0.07, "a stretch of belt with nothing on it"},
  });

  // Light: cool overhead strip lights.
  const double azimuth = rng.uniform(-kPi, kPi), tilt = rng.uniform(0.15, 0.45);
  L.lighting.key_direction = Vector3f(static_cast<float>(std::sin(tilt) * std::cos(azimuth)),
                                      static_cast<float>(std::sin(tilt) * std::sin(azimuth)),
                                      static_cast<float>(std::cos(tilt)));
  L.lighting.key_color = rng.jitter(Vector3f(0.72f, 0.76f, 0.80f), 0.06);
  L.lighting.ambient = Vector3f::Constant(static_cast<float>(rng.uniform(0.22, 0.28)));
  L.lighting.fill_direction = Vector3f(-L.lighting.key_direction.x(), -L.lighting.key_direction.y(), 0.4f).normalized();
  L.lighting.specular = 0.3f;  // metal parts

  return L;
}

}  // namespace h2rat::sim::scene

namespace h2rat::sim::scene {

namespace {

// A third bin, blue or yellow, on the bench straight in front of the arm between the other two.
void add_bin(SceneLayout& L, Rng& rng) {
  const double top = L.work_surface_z;
  const bool blue = rng.coin();
  const Vector3d at_xy(0.185 + rng.uniform(-0.005, 0.005), rng.uniform(-0.02, 0.02), top);
  const Vector3d outer(meshes::kBinOuterX, meshes::kBinOuterY, meshes::kBinHeight);
  const std::string name = blue ? "blue_bin" : "yellow_bin";
  L.objects.push_back(make_bin(name, at(at_xy.x(), at_xy.y(), top, rng.uniform(-0.03, 0.03)), outer, meshes::kBinWall,
                               rng.jitter(blue ? Vector3f(0.06f, 0.16f, 0.62f) : Vector3f(0.85f, 0.66f, 0.04f), 0.06)));
  L.objects.back().colour = blue ? "blue" : "yellow";
  const double inner_half = 0.5 * std::min(outer.x(), outer.y()) - meshes::kBinWall;
  L.places.push_back({name, Vector3d(at_xy.x(), at_xy.y(), top + outer.z()), inner_half, "third bin's opening (rim height)"});
}

}  // namespace

void add_factory_props(SceneLayout& L, Props props) {
  if (L.scenario != Scenario::factory || (props != Props::defects && props != Props::bins))
    throw std::invalid_argument("these props are not the factory's");
  Rng rng(props_seed(L.seed, props));
  L.props = props;
  if (props == Props::bins) {
    add_bin(L, rng);
    return;
  }
  // Plastic gears, each its own colour; none red or green (the bins' colours).
  static const Vector3f kColors[] = {{0.10f, 0.22f, 0.62f}, {0.80f, 0.62f, 0.05f}, {0.85f, 0.85f, 0.82f},
                                     {0.05f, 0.05f, 0.06f}, {0.45f, 0.15f, 0.55f}, {0.85f, 0.35f, 0.05f}};
  static const char* const kNames[] = {"blue", "yellow", "white", "black", "purple", "orange"};
  std::vector<int> order = {0, 1, 2, 3, 4, 5};
  for (int i = 5; i > 0; --i) std::swap(order[static_cast<size_t>(i)], order[static_cast<size_t>(rng.integer(0, i))]);
  std::vector<SceneObject*> good;
  size_t next = 0;
  for (SceneObject& o : L.objects) {
    if (o.name.rfind("gear_", 0) != 0) continue;
    const int c = order[next++ % 6];
    o.visuals.front().shape.color = rng.jitter(kColors[c], 0.05);
    o.colour = kNames[c];
    if (o.name != "gear_defective") good.push_back(&o);
  }
  // Two more gears lose teeth: three defective ones, told apart by colour.
  for (int k = 0; k < 2 && !good.empty(); ++k) {
    const size_t i = static_cast<size_t>(rng.integer(0, static_cast<int>(good.size()) - 1));
    std::string& mesh = good[i]->visuals.front().shape.mesh_path;
    mesh.replace(mesh.size() - 4, 4, "_missing.obj");
    L.places.push_back({"defective_" + good[i]->name, L.place(good[i]->name + "_start").position,
                        L.place(good[i]->name + "_start").radius, "another defective gear at the start"});
    good.erase(good.begin() + static_cast<std::ptrdiff_t>(i));
  }
  L.places.push_back({"defective_gear_defective", L.place("defective_gear_start").position,
                      L.place("defective_gear_start").radius, "the first defective gear at the start"});
}

}  // namespace h2rat::sim::scene
