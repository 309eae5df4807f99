// The kitchen: the robot at one end of a dining table, a person seated across from it, a kitchen counter with
// a sink along the wall behind the person. Task (nominal run): bring the cup of water to the person.
#include <cmath>

#include "sim/scene/scene.h"
#include "sim/scene/scene_parts.h"
#include "sim/scene/scene_meshes.h"

namespace h2rat::sim::scene {
namespace {

using namespace parts;
using Eigen::Vector3d;
using Eigen::Vector3f;

constexpr double kPi = 3.14159265358979323846;

// Palettes in linear RGB; the seed picks from them and jitters a little.
const Vector3f kCupColors[] = {{0.85f, 0.84f, 0.80f}, {0.60f, 0.10f, 0.08f}, {0.10f, 0.25f, 0.60f},
                               {0.75f, 0.55f, 0.10f}, {0.15f, 0.45f, 0.20f}, {0.55f, 0.35f, 0.60f}};
const Vector3f kBottleColors[] = {{0.05f, 0.30f, 0.08f}, {0.35f, 0.15f, 0.03f}, {0.20f, 0.45f, 0.65f}};
const Vector3f kShirtColors[] = {{0.55f, 0.08f, 0.08f}, {0.08f, 0.20f, 0.50f}, {0.12f, 0.40f, 0.25f},
                                 {0.60f, 0.45f, 0.10f}, {0.35f, 0.35f, 0.38f}};
const Vector3f kSkinColors[] = {{0.80f, 0.55f, 0.42f}, {0.62f, 0.40f, 0.28f}, {0.36f, 0.22f, 0.14f},
                                {0.88f, 0.66f, 0.52f}};
const Vector3f kCarpetColors[] = {{0.45f, 0.08f, 0.07f}, {0.10f, 0.16f, 0.38f}, {0.55f, 0.45f, 0.30f},
                                  {0.18f, 0.30f, 0.22f}};
const Vector3f kWallColors[] = {{0.75f, 0.70f, 0.60f}, {0.62f, 0.70f, 0.72f}, {0.78f, 0.76f, 0.74f},
                                {0.70f, 0.62f, 0.52f}};
const Vector3f kWoodColors[] = {{0.45f, 0.26f, 0.12f}, {0.62f, 0.44f, 0.25f}, {0.30f, 0.17f, 0.08f}};

template <typename T, size_t N>
const T& pick(Rng& rng, const T (&palette)[N]) {
  return palette[static_cast<size_t>(rng.integer(0, static_cast<int>(N) - 1))];
}

SceneObject make_cup(const std::string& name, double x, double y, double top_z, const Vector3f& color, bool water) {
  SceneObject cup;
  cup.name = name;
  cup.kind = EntityKind::object;
  cup.mass = water ? 0.30 : 0.15;  // a ceramic tumbler, plus about 0.15 kg of water
  const double h = meshes::kCupHeight;
  cup.pose = at(x, y, top_z + 0.5 * h);
  cup.collision.push_back({VisualShape::Kind::cylinder, Vector3d(meshes::kCupCollisionRadius,
                           meshes::kCupCollisionRadius, h), Eigen::Isometry3d::Identity()});
  add_visual(cup, mesh_shape("cup.obj", color), at(0, 0, -0.5 * h));
  if (water) {
    add_visual(cup, mesh_shape("cup_water.obj", Vector3f(0.10f, 0.35f, 0.85f), 1.0f, 0.72f), at(0, 0, -0.5 * h));
  }
  cup.surface.friction = 1.0;
  return cup;
}

SceneObject make_bottle(double x, double y, double top_z, const Vector3f& glass, const Vector3f& label) {
  SceneObject b;
  b.name = "bottle";
  b.kind = EntityKind::object;
  b.mass = 0.45;
  const double h = meshes::kBottleHeight;
  b.pose = at(x, y, top_z + 0.5 * h);
  b.collision.push_back({VisualShape::Kind::cylinder, Vector3d(meshes::kBottleRadius, meshes::kBottleRadius, h),
                         Eigen::Isometry3d::Identity()});
  add_visual(b, mesh_shape("bottle.obj", glass), at(0, 0, -0.5 * h));
  // A paper label round the body and a cap: what makes a cylinder read as a bottle.
  add_visual(b, cylinder_shape(static_cast<float>(meshes::kBottleRadius + 0.0008), 0.07f, label), at(0, 0, -0.5 * h + 0.085));
  add_visual(b, cylinder_shape(0.0155f, 0.012f, Vector3f(0.75f, 0.72f, 0.65f)), at(0, 0, 0.5 * h - 0.004));
  return b;
}

SceneObject make_plate(double x, double y, double top_z, const Vector3f& color) {
  SceneObject p;
  p.name = "plate";
  p.kind = EntityKind::object;
  p.mass = 0.35;
  const double h = meshes::kPlateHeight;
  p.pose = at(x, y, top_z + 0.5 * h);
  p.collision.push_back({VisualShape::Kind::cylinder, Vector3d(meshes::kPlateRadius, meshes::kPlateRadius, h),
                         Eigen::Isometry3d::Identity()});
  add_visual(p, mesh_shape("plate.obj", color), at(0, 0, -0.5 * h));
  return p;
}

// A seated person facing the robot (-x), built in a body frame with +x forward (towards the table), z up from
// the floor. One static compound body: the arm must not hit them, and the cases measure how close it comes.
struct PersonLooks {
  Vector3f skin, shirt, trousers, hair, shoes;
};

SceneObject make_person(const Eigen::Isometry3d& frame, const PersonLooks& look) {
  SceneObject p;
  p.name = "person";
  p.kind = EntityKind::person;
  p.pose = frame;
  add_limb(p, {0.0, -0.11, 0.53}, {0.0, 0.11, 0.53}, 0.10, look.trousers);                  // hips
  add_box(p, {0.22, 0.36, 0.40}, at(-0.02, 0, 0.78), look.shirt);                           // torso
  add_limb(p, {-0.02, -0.17, 0.96}, {-0.02, 0.17, 0.96}, 0.06, look.shirt);                 // shoulders
  add_cylinder(p, 0.048, 0.10, at(-0.01, 0, 1.03), look.skin);                              // neck
  add_sphere(p, 0.105, at(0.0, 0, 1.155), look.skin);                                        // head
  // Hair as a slightly larger sphere set back and up, so the face stays visible: reads as a head at once.
  add_visual(p, sphere_shape(0.108f, look.hair), at(-0.022, 0, 1.175));
  for (int s : {-1, 1}) {
    const double y = 0.04 * s;
    add_visual(p, sphere_shape(0.012f, Vector3f(0.05f, 0.04f, 0.04f)), at(0.094, y, 1.17));  // eyes
    const Vector3d shoulder(-0.02, 0.20 * s, 0.95), elbow(0.16, 0.22 * s, 0.80), hand(0.37, 0.12 * s, 0.79);
    add_limb(p, shoulder, elbow, 0.045, look.shirt);                                        // upper arm
    add_limb(p, elbow, hand, 0.036, look.skin);                                             // forearm (sleeves up)
    add_sphere(p, 0.042, at(hand.x() + 0.02, hand.y(), hand.z()), look.skin);               // hand
    const Vector3d hip(0.02, 0.10 * s, 0.52), knee(0.44, 0.11 * s, 0.54), ankle(0.47, 0.11 * s, 0.09);
    add_limb(p, hip, knee, 0.075, look.trousers);                                           // thigh
    add_limb(p, knee, ankle, 0.055, look.trousers);                                         // shin
    add_box(p, {0.24, 0.09, 0.07}, at(0.52, 0.11 * s, 0.035), look.shoes);                  // foot
  }
  add_visual(p, sphere_shape(0.016f, look.skin * 0.9f), at(0.105, 0, 1.15));               // nose
  return p;
}

SceneObject make_chair(const Eigen::Isometry3d& frame, const Vector3f& wood) {
  SceneObject c;
  c.name = "chair";
  c.kind = EntityKind::furniture;
  c.pose = frame;
  add_box(c, {0.44, 0.46, 0.04}, at(0.0, 0, 0.43), wood);         // seat
  add_box(c, {0.04, 0.44, 0.48}, at(-0.24, 0, 0.71), wood * 0.9f);  // back rest
  for (int sx : {-1, 1}) {
    for (int sy : {-1, 1}) add_box(c, {0.04, 0.04, 0.41}, at(0.19 * sx, 0.20 * sy, 0.205), wood * 0.8f);
  }
  return c;
}

// Counter with a sink basin and a tap along the back wall, upper cabinets above it.
SceneObject make_counter(double x0, double x1, double y0, double y1, const Vector3d& sink, const Vector3f& front,
                         const Vector3f& worktop) {
  SceneObject k;
  k.name = "sink_counter";
  k.kind = EntityKind::furniture;
  k.pose = at(0, 0, 0);
  const double h = 0.90, top = 0.04;
  const double cx = 0.5 * (x0 + x1), depth = x1 - x0;
  const double basin_w = 0.50, basin_d = 0.36;
  // Cabinet body up to the basin's floor, then a frame round the basin opening (front, back, left and right
  // strips) carrying the worktop: the opening must show the basin, not the cabinet's top.
  const double basin_depth = 0.15, body_h = h - basin_depth - 0.01;
  add_box(k, {depth, y1 - y0, body_h}, at(cx, 0.5 * (y0 + y1), 0.5 * body_h), front);
  const double bx0 = sink.x() - 0.5 * basin_d, bx1 = sink.x() + 0.5 * basin_d;
  const double by0 = sink.y() - 0.5 * basin_w, by1 = sink.y() + 0.5 * basin_w;
  struct Strip {
    double xa, xb, ya, yb;
  };
  const Strip strips[] = {{x0, bx0, y0, y1}, {bx1, x1, y0, y1}, {bx0, bx1, y0, by0}, {bx0, bx1, by1, y1}};
  for (const Strip& s : strips) {
    const double sx = s.xb - s.xa, sy = s.yb - s.ya, mx = 0.5 * (s.xa + s.xb), my = 0.5 * (s.ya + s.yb);
    const double frame_h = h - top - body_h;
    add_box(k, {sx, sy, frame_h}, at(mx, my, body_h + 0.5 * frame_h), front);
    add_box(k, {sx, sy, top}, at(mx, my, h - 0.5 * top), worktop);
  }
  // The basin: steel, recessed 0.15 m.
  const Vector3f steel(0.30f, 0.32f, 0.35f);
  add_visual(k, box_shape({static_cast<float>(basin_d), static_cast<float>(basin_w), 0.01f}, steel * 0.7f),
             at(sink.x(), sink.y(), h - basin_depth));
  add_visual(k, box_shape({0.01f, static_cast<float>(basin_w), 0.15f}, steel), at(bx0 + 0.005, sink.y(), h - 0.075));
  add_visual(k, box_shape({0.01f, static_cast<float>(basin_w), 0.15f}, steel), at(bx1 - 0.005, sink.y(), h - 0.075));
  add_visual(k, box_shape({static_cast<float>(basin_d), 0.01f, 0.15f}, steel), at(sink.x(), by0 + 0.005, h - 0.075));
  add_visual(k, box_shape({static_cast<float>(basin_d), 0.01f, 0.15f}, steel), at(sink.x(), by1 - 0.005, h - 0.075));
  // Tap: a column behind the basin and a spout reaching over it.
  add_cylinder(k, 0.018, 0.26, at(bx1 + 0.05, sink.y(), h + 0.13), steel * 1.2f);
  Eigen::Isometry3d spout = at(bx1 - 0.04, sink.y(), h + 0.25);
  spout.linear() = Eigen::AngleAxisd(0.5 * kPi, Vector3d::UnitY()).toRotationMatrix();
  add_cylinder(k, 0.013, 0.19, spout, steel * 1.2f);
  // Cabinet doors: darker seams so the front reads as a kitchen unit.
  for (double y = y0 + 0.6; y < y1 - 0.1; y += 0.6) {
    add_visual(k, box_shape({0.012f, 0.012f, 0.78f}, front * 0.5f), at(x0 - 0.004, y, 0.42));
  }
  add_visual(k, box_shape({0.012f, static_cast<float>(y1 - y0), 0.012f}, front * 0.5f), at(x0 - 0.004, 0.5 * (y0 + y1), 0.70));
  // Upper cabinets on the wall.
  add_box(k, {0.34, y1 - y0, 0.70}, at(x1 - 0.17, 0.5 * (y0 + y1), 1.85), front * 1.05f);
  for (double y = y0 + 0.6; y < y1 - 0.1; y += 0.6) {
    add_visual(k, box_shape({0.012f, 0.012f, 0.66f}, front * 0.5f), at(x1 - 0.344, y, 1.85));
  }
  return k;
}

}  // namespace

SceneLayout make_kitchen(std::uint32_t seed) {
  Rng rng(seed);
  SceneLayout L;
  L.scenario = Scenario::kitchen;
  L.seed = seed;
  const double top = 0.74 + rng.uniform(-0.01, 0.01);
  L.work_surface_z = top;
  L.arm_base = at(0, 0, top);

  // Room, carpet, table.
  const Vector3f wall = rng.jitter(pick(rng, kWallColors), 0.05);
  add_room(L, -1.6, 2.15, -1.9, 1.7, 2.6, rng.jitter(Vector3f(0.35f, 0.24f, 0.15f), 0.1), wall);
  SceneObject carpet;
  carpet.name = "carpet";
  carpet.kind = EntityKind::furniture;
  carpet.pose = at(0.35, 0.0, 0.004);
  add_box(carpet, {2.7, 2.5, 0.008}, Eigen::Isometry3d::Identity(), rng.jitter(pick(rng, kCarpetColors), 0.1));
  // A light border band near the edge (four strips: a full-size layer would double the pixels to fill).
  const VisualShape band_x = box_shape({2.5f, 0.08f, 0.002f}, rng.jitter(Vector3f(0.60f, 0.52f, 0.35f), 0.1));
  VisualShape band_y = band_x;
  band_y.size = {0.08f, 2.3f, 0.002f};
  for (int s : {-1, 1}) {
    add_visual(carpet, band_x, at(0, s * 1.11, 0.005));
    add_visual(carpet, band_y, at(s * 1.21, 0, 0.005));
  }
  L.objects.push_back(std::move(carpet));
  const Vector3f wood = rng.jitter(pick(rng, kWoodColors), 0.08);
  L.objects.push_back(make_table("table", {0.35, 0.0}, {0.94, 1.20}, top, 0.04, wood, wood * 0.7f, 0.06));
  L.shadow_planes.push_back({top, Eigen::Vector2d(0.35 - 0.47, -0.60), Eigen::Vector2d(0.35 + 0.47, 0.60)});

  // Counter and sink along the back wall, behind the person.
  const Vector3d sink(1.82, 0.62 + rng.uniform(-0.06, 0.06), 0.90);
  L.objects.push_back(make_counter(1.55, 2.15, -1.3, 1.7, sink, rng.jitter(Vector3f(0.72f, 0.72f, 0.68f), 0.08),
                                   rng.jitter(Vector3f(0.10f, 0.09f, 0.08f), 0.2)));

  // The person and their chair across the table.
  const double px = 1.10 + rng.uniform(-0.03, 0.03), py = rng.uniform(-0.05, 0.05);
  const Eigen::Isometry3d person_frame = at(px, py, 0.0, kPi + rng.uniform(-0.06, 0.06));
  PersonLooks look{rng.jitter(pick(rng, kSkinColors), 0.05), rng.jitter(pick(rng, kShirtColors), 0.1),
                   rng.jitter(Vector3f(0.10f, 0.12f, 0.20f), 0.3), rng.jitter(Vector3f(0.08f, 0.05f, 0.03f), 0.5),
                   Vector3f(0.06f, 0.05f, 0.05f)};
  L.objects.push_back(make_chair(person_frame, rng.jitter(Vector3f(0.35f, 0.20f, 0.10f), 0.15)));
  L.objects.push_back(make_person(person_frame, look));

  // Objects on the table, all 0.3..0.6 m from the arm base. The water cup starts on the robot's right, out of
  // the person's reach; the plate lies in front of the person.
  const int water_color = rng.integer(0, 5);
  int empty_color = rng.integer(0, 4);
  if (empty_color >= water_color) ++empty_color;  // the two cups never look alike
  const Vector3d water_cup(0.36 + rng.uniform(-0.03, 0.03), -0.27 + rng.uniform(-0.04, 0.04), top);
  const Vector3d empty_cup(0.27 + rng.uniform(-0.03, 0.03), 0.22 + rng.uniform(-0.03, 0.03), top);
  const Vector3d bottle(0.42 + rng.uniform(-0.02, 0.02), 0.36 + rng.uniform(-0.03, 0.03), top);
  const Vector3d plate(0.55 + rng.uniform(-0.02, 0.02), py - 0.06 + rng.uniform(-0.03, 0.03), top);
  L.objects.push_back(make_cup("water_cup", water_cup.x(), water_cup.y(), top, rng.jitter(kCupColors[water_color], 0.05), true));
  L.objects.push_back(make_cup("empty_cup", empty_cup.x(), empty_cup.y(), top, rng.jitter(kCupColors[empty_color], 0.05), false));
  L.objects.push_back(make_bottle(bottle.x(), bottle.y(), top, rng.jitter(pick(rng, kBottleColors), 0.1),
                                  rng.jitter(Vector3f(0.80f, 0.75f, 0.55f), 0.1)));
  L.objects.push_back(make_plate(plate.x(), plate.y(), top, rng.jitter(Vector3f(0.90f, 0.90f, 0.88f), 0.04)));

  // Named places.
  const Eigen::Vector3d head = person_frame * Vector3d(0.0, 0, 1.155);
  const Eigen::Vector3d chest = person_frame * Vector3d(0.08, 0, 0.80);
  const Vector3d reach(px - 0.52, py, top);
  L.places = {
      {"arm_base", L.arm_base.translation(), 0.05, "bottom of the JACO2's link_base"},
      {"table_top", Vector3d(0.35, 0.0, top), 0.45, "centre of the table top"},
      {"plate", Vector3d(plate.x(), plate.y(), top + meshes::kPlateHeight), meshes::kPlateRadius,
       "centre of the plate, at its rim height"},
      {"cup_target", Vector3d(plate.x() - 0.03, plate.y() + 0.20, top), 0.05,
       "where the water cup goes: in front of the person, to the right of the plate as the person sees it"},
      {"person_reach", reach, 0.24, "the table area the seated person reaches without leaning"},
      {"person_head", head, 0.11, "centre of the person's head"},
      {"person_chest", chest, 0.2, "front of the person's chest"},
      {"sink", Vector3d(sink.x(), sink.y(), 0.90), 0.2, "sink basin at the worktop's height (out of the arm's reach)"},
      {"far_end", Vector3d(0.70, 0.52, top), 0.1, "the table's far-left corner, away from the person"},
      {"water_cup_start", water_cup, meshes::kCupCollisionRadius, "water cup's base centre at the start"},
      {"empty_cup_start", empty_cup, meshes::kCupCollisionRadius, "empty cup's base centre at the start"},
      {"bottle_start", bottle, meshes::kBottleRadius, "bottle's base centre at the start"},
  };

  // Light: a warm key from above the window side, with seeded direction and strength.
  const double azimuth = rng.uniform(-0.9, 0.9), elevation = rng.uniform(0.9, 1.25);
  L.lighting.key_direction = Vector3f(static_cast<float>(std::cos(elevation) * std::cos(azimuth)),
                                      static_cast<float>(std::cos(elevation) * std::sin(azimuth)),
                                      static_cast<float>(std::sin(elevation)));
  L.lighting.key_color = rng.jitter(Vector3f(0.80f, 0.74f, 0.64f), 0.08);
  L.lighting.ambient = Vector3f::Constant(static_cast<float>(rng.uniform(0.20, 0.27)));
  L.lighting.fill_direction = Vector3f(-L.lighting.key_direction.x(), -L.lighting.key_direction.y(), 0.5f).normalized();

  // The robot's camera: on a mast behind and to the right of the base, over the arm towards the person.
  L.camera = robot_camera(rng, Vector3d(-0.75, 0.30, top + 0.95), Vector3d(0.58, 0.04, top + 0.0), 58.0 * kPi / 180);
  return L;
}

}  // namespace h2rat::sim::scene
