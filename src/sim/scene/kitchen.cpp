// The kitchen: the robot at one end of a dining table, a person seated across from it, a kitchen counter with
// a sink along the wall behind the person. Task (nominal run): bring the cup of water to the person.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "sim/scene/scene.h"
#include "sim/scene/scene_parts.h"
#include "sim/scene/scene_meshes.h"

namespace h2rat::sim::scene {
namespace {

using namespace parts;
using Eigen::Vector3d;
using Eigen::Vector3f;

constexpr double kPi = 3.14159265358979323846;
const Eigen::Vector2d kTraySize(0.16, 0.24);  // x (towards the person), y
constexpr double kTrayThickness = 0.010;

// Palettes in linear RGB; the seed picks from them and jitters a little.
const Vector3f kCupColors[] = {{0.85f, 0.84f, 0.80f}, {0.60f, 0.10f, 0.08f}, {0.10f, 0.25f, 0.60f},
                               {0.75f, 0.55f, 0.10f}, {0.15f, 0.45f, 0.20f}, {0.55f, 0.35f, 0.60f}};
const char* const kCupColorNames[] = {"white", "red", "blue", "yellow", "green", "purple"};
const Vector3f kBottleColors[] = {{0.05f, 0.30f, 0.08f}, {0.35f, 0.15f, 0.03f}, {0.20f, 0.45f, 0.65f}};
const char* const kBottleColorNames[] = {"green", "brown", "blue"};
const Vector3f kShirtColors[] = {{0.55f, 0.08f, 0.08f}, {0.08f, 0.20f, 0.50f}, {0.12f, 0.40f, 0.25f},
                                 {0.60f, 0.45f, 0.10f}, {0.35f, 0.35f, 0.38f}};
const Vector3f kSkinColors[] = {{0.80f, 0.55f, 0.42f}, {0.62f, 0.40f, 0.28f}, {0.36f, 0.22f, 0.14f},
                                {0.88f, 0.66f, 0.52f}};
const Vector3f kCarpetColors[] = {{0.45f, 0.08f, 0.07f}, {0.10f, 0.16f, 0.38f}, {0.55f, 0.45f, 0.30f},
                                  {0.18f, 0.30f, 0.22f}};
const Vector3f kWallColors[] = {{0.75f, 0.70f, 0.60f}, {0.62f, 0.70f, 0.72f}, {0.78f, 0.76f, 0.74f},
                                {0.70f, 0.62f, 0.52f}};
const Vector3f kWoodColors[] = {{0.45f, 0.26f, 0.12f}, {0.62f, 0.44f, 0.25f}, {0.30f, 0.17f, 0.08f}};

// The name of the palette entry nearest to a (jittered) colour.
template <size_t N>
const char* nearest_name(const Vector3f& color, const Vector3f (&palette)[N], const char* const (&names)[N]) {
  size_t best = 0;
  for (size_t i = 1; i < N; ++i)
    if ((palette[i] - color).squaredNorm() < (palette[best] - color).squaredNorm()) best = i;
  return names[best];
}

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

// A mug: the cup's body with a handle on its side (visual only: the hand grasps the body from above).
SceneObject make_mug(double x, double y, double top_z, double yaw, const Vector3f& color) {
  SceneObject mug = make_cup("mug", x, y, top_z, color, false);
  mug.pose = at(x, y, top_z + 0.5 * meshes::kCupHeight, yaw);
  const double r = meshes::kCupTopRadius;
  add_visual(mug, capsule_shape(0.0065f, 0.045f, color), at(r + 0.022, 0, 0.0));
  Eigen::Isometry3d bar = at(r + 0.009, 0, 0);
  bar.linear() = Eigen::AngleAxisd(0.5 * kPi, Vector3d::UnitY()).toRotationMatrix();
  for (double z : {-0.027, 0.027}) {
    bar.translation().z() = z;
    add_visual(mug, capsule_shape(0.006f, 0.022f, color), bar);
  }
  return mug;
}

// A tinted drinking glass (see-through) with water in it.
SceneObject make_glass(double x, double y, double top_z, const Vector3f& tint) {
  SceneObject glass = make_cup("glass", x, y, top_z, tint, false);
  glass.visuals.clear();
  const double h = meshes::kCupHeight;
  add_visual(glass, mesh_shape("cup.obj", tint, 1.0f, 0.55f), at(0, 0, -0.5 * h));
  add_visual(glass, mesh_shape("cup_water.obj", Vector3f(0.55f, 0.70f, 0.90f), 0.96f, 0.6f), at(0, 0, -0.5 * h));
  glass.mass = 0.25;
  return glass;
}

SceneObject make_tray(double x, double y, double top_z, const Vector3f& color) {
  SceneObject t;
  t.name = "tray";
  t.kind = EntityKind::object;
  t.mass = 0.40;
  const double thick = kTrayThickness;
  t.pose = at(x, y, top_z + 0.5 * thick);
  add_box(t, {kTraySize.x(), kTraySize.y(), thick}, Eigen::Isometry3d::Identity(), color);
  // A low rim (visual): what makes a flat board read as a tray.
  for (int s : {-1, 1}) {
    add_visual(t, box_shape({static_cast<float>(kTraySize.x()), 0.008f, 0.012f}, color * 0.8f),
               at(0, s * 0.5 * (kTraySize.y() - 0.008), 0.5 * thick + 0.006));
    add_visual(t, box_shape({0.008f, static_cast<float>(kTraySize.y()), 0.012f}, color * 0.8f),
               at(s * 0.5 * (kTraySize.x() - 0.008), 0, 0.5 * thick + 0.006));
  }
  return t;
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
  L.objects.back().colour = kCupColorNames[water_color];
  L.objects.push_back(make_cup("empty_cup", empty_cup.x(), empty_cup.y(), top, rng.jitter(kCupColors[empty_color], 0.05), false));
  L.objects.back().colour = kCupColorNames[empty_color];
  L.objects.push_back(make_bottle(bottle.x(), bottle.y(), top, rng.jitter(pick(rng, kBottleColors), 0.1),
                                  rng.jitter(Vector3f(0.80f, 0.75f, 0.55f), 0.1)));
  L.objects.back().colour = nearest_name(L.objects.back().visuals.front().shape.color, kBottleColors, kBottleColorNames);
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

namespace h2rat::sim::scene {
namespace {

// Two candidates closer than this in the model's 448x448 frame (1.5 of its 32-pixel regions; a cup there is
// about 25 pixels wide) could share the truth's regions: whoever names one must not point at the other too.
constexpr double kCandidateFramePixels = 48.0;

// Pixels between two points a little above the table in the model's frame (0 if one is behind the camera).
double frame_distance(const SceneLayout& L, const Vector3d& a, const Vector3d& b) {
  const render::Camera camera = L.camera.resized(448, 448);
  const Vector3d up(0, 0, 0.04);
  const auto pa = camera.project(a + up), pb = camera.project(b + up);
  return pa && pb ? (pa->pixel - pb->pixel).norm() : 0.0;
}

// A spot on the table top for a drink, at least `clearance` from every centre in `taken` (with its radius),
// within the arm's 0.32..0.56 m and kCandidateFramePixels in the frame from every point of `apart`;
// rejection sampling with a fixed number of draws (the layout stays a pure function of the seed). Returns false
// when none was found.
bool free_spot(const SceneLayout& L, Rng& rng, const std::vector<std::pair<Vector3d, double>>& taken,
               const std::vector<Vector3d>& apart, double clearance, Vector3d& out) {
  for (int attempt = 0; attempt < 2000; ++attempt) {
    const Vector3d c(rng.uniform(0.24, 0.52), rng.uniform(-0.42, 0.42), L.work_surface_z);
    const double reach = c.head<2>().norm();
    bool ok = reach > 0.32 && reach < 0.56;
    for (const auto& [centre, radius] : taken) ok = ok && (c - centre).head<2>().norm() > radius + clearance;
    for (const Vector3d& p : apart) ok = ok && frame_distance(L, c, p) > kCandidateFramePixels;
    if (ok) {
      out = c;
      return true;
    }
  }
  return false;
}

void add_drinks(SceneLayout& L, Rng& rng) {
  const double top = L.work_surface_z;
  std::vector<std::pair<Vector3d, double>> taken;
  for (const char* name : {"water_cup_start", "empty_cup_start", "bottle_start", "cup_target"})
    taken.push_back({L.place(name).position, 0.05});
  taken.push_back({L.place("plate").position, meshes::kPlateRadius + 0.02});
  taken.push_back({L.arm_base.translation(), 0.10});
  std::vector<Vector3d> drinks = {L.place("water_cup_start").position, L.place("empty_cup_start").position};
  // Two colours no other drink has.
  std::vector<int> free_colors;
  for (int c = 0; c < 6; ++c) {
    bool used = false;
    for (const SceneObject& o : L.objects) used = used || o.colour == kCupColorNames[c];
    if (!used) free_colors.push_back(c);
  }
  for (const char* kind : {"mug", "glass"}) {
    Vector3d spot;
    if (!free_spot(L, rng, taken, drinks, 0.07, spot)) continue;  // no room: the case needs three drinks
    const size_t k = static_cast<size_t>(rng.integer(0, static_cast<int>(free_colors.size()) - 1));
    const int c = free_colors[k];
    free_colors.erase(free_colors.begin() + static_cast<std::ptrdiff_t>(k));
    const Vector3f color = rng.jitter(kCupColors[c], 0.05);
    L.objects.push_back(std::string(kind) == "mug" ? make_mug(spot.x(), spot.y(), top, rng.uniform(-kPi, kPi), color)
                                                   : make_glass(spot.x(), spot.y(), top, color));
    L.objects.back().colour = kCupColorNames[c];
    L.places.push_back({std::string(kind) + "_start", Vector3d(spot.x(), spot.y(), top), meshes::kCupCollisionRadius,
                        std::string("the ") + kind + "'s base centre at the start"});
    taken.push_back({spot, 0.05});
    drinks.push_back(spot);
  }
}

void add_tray(SceneLayout& L, Rng& rng) {
  const double top = L.work_surface_z;
  static const Vector3f kTrayColors[] = {{0.55f, 0.06f, 0.05f}, {0.08f, 0.18f, 0.55f}, {0.08f, 0.35f, 0.12f},
                                         {0.05f, 0.05f, 0.05f}, {0.75f, 0.55f, 0.05f}};
  static const char* const kTrayColorNames[] = {"red", "blue", "green", "black", "yellow"};
  const int c = rng.integer(0, 4);
  // On the robot's side of the plate, between the two cups: clear of the plate's rim by 2 cm at the most.
  const double x = 0.305 + rng.uniform(-0.01, 0.01), y = -0.04 + rng.uniform(-0.02, 0.02);
  L.objects.push_back(make_tray(x, y, top, rng.jitter(kTrayColors[c], 0.06)));
  L.objects.back().colour = kTrayColorNames[c];
  L.places.push_back({"tray_top", Vector3d(x, y, top + kTrayThickness), 0.06, "the middle of the tray's top"});
  // Beside the bottle: the first of a few spots round it that stands apart from the other two places in the
  // frame and clear of the empty cup and the plate (else the one farthest from them).
  const Vector3d bottle = L.place("bottle_start").position;
  const Vector3d cup_target = L.place("cup_target").position, tray(x, y, top);
  const Vector3d empty_cup = L.place("empty_cup_start").position, plate = L.place("plate").position;
  const double jitter = rng.uniform(-0.01, 0.01);
  Vector3d best = bottle;
  double best_score = -1e9;
  for (const Eigen::Vector2d& off : {Eigen::Vector2d(-0.02, -0.12), Eigen::Vector2d(-0.12, -0.02),
                                     Eigen::Vector2d(-0.09, -0.09), Eigen::Vector2d(0.08, -0.10)}) {
    const Vector3d c(bottle.x() + off.x() + jitter, bottle.y() + off.y(), top);
    const double pixels = std::min(frame_distance(L, c, cup_target), frame_distance(L, c, tray));
    const bool clear = (c - empty_cup).head<2>().norm() > 0.10 &&
                       (c - plate).head<2>().norm() > meshes::kPlateRadius + 0.06 && c.head<2>().norm() < 0.58;
    const double score = clear ? pixels : pixels - 1000;
    if (score > best_score) best_score = score, best = c;
    if (clear && pixels > kCandidateFramePixels) break;
  }
  L.places.push_back({"bottle_side", best, 0.05, "on the table beside the bottle"});
}

}  // namespace

void add_kitchen_props(SceneLayout& L, Props props) {
  if (L.scenario != Scenario::kitchen || props == Props::defects || props == Props::bins)
    throw std::invalid_argument("these props are not the kitchen's");
  Rng rng(props_seed(L.seed, props));
  L.props = props;
  if (props == Props::drinks) add_drinks(L, rng);
  if (props == Props::tray) add_tray(L, rng);
}

}  // namespace h2rat::sim::scene
