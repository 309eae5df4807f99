// The two scenes the arm works in (kitchen, factory): seeded layouts as plain data, and the step that turns a
// layout into Bullet bodies in a World.
//
// World frame (metres, z up): the origin is on the floor; the JACO2 base stands on the table (kitchen) or the
// workbench (factory) at (0, 0, top height), near the robot's edge; +x points from the robot across the table
// (towards the seated person or the conveyor), +y to the robot's left. Every object the arm may touch lies
// 0.3..0.6 m from the base (the arm reaches about 0.7 m).
//
// Seeds: layout, colours, lighting and camera pose are drawn from std::mt19937(seed) through our own
// uniform() (not std::uniform_real_distribution, whose output differs between standard libraries), so the
// same seed gives the same scene everywhere.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "sim/physics/world.h"
#include "sim/render/camera.h"
#include "sim/render/renderer.h"
#include "sim/visual.h"

namespace h2rat::sim::scene {

// A collision primitive in the body frame, in VisualShape's size conventions (box: full extents; cylinder:
// radius, radius, length along z; sphere: radius; capsule: radius, radius, length of the straight part).
struct CollisionPart {
  VisualShape::Kind kind = VisualShape::Kind::box;
  Eigen::Vector3d size = Eigen::Vector3d::Ones();
  Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
};

// One physics body of a scene and how it looks.
struct SceneObject {
  std::string name;  // unique in the scene: "water_cup", "table", "gear_2", ...
  EntityKind kind = EntityKind::object;
  double mass = 0.0;  // kg; 0 = static
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // body frame in the world at the start
  std::vector<CollisionPart> collision;                     // one part: that shape; several: a compound
  std::vector<BodyVisual> visuals;                          // in the body frame
  SurfaceProperties surface;
  std::string colour;  // the plain colour word a person would use for it ("blue"), "" where none is set
};

// A named spot for scripted executions and for judging them: a point and a radius around it.
struct Place {
  std::string name;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double radius = 0.0;
  std::string meaning;  // one line for people reading a dump of the layout
};

enum class Scenario { kitchen, factory };

// Extra props of the intent cases' scenes, drawn after the standard layout of the seed from a random stream of
// their own, so that the standard cases' scenes (and frames) never change:
//   drinks:  kitchen, two more drinks ("mug", "glass") beside the two cups, every one a different colour;
//   tray:    kitchen, a coloured tray on the table (place "tray_top") and a spot beside the bottle
//            (place "bottle_side"): with cup_target, three places to put the cup down;
//   defects: factory, every gear a different colour and three of them defective (teeth missing):
//            "gear_defective" and two more, listed by the place "defective_<name>" of each;
//   bins:    factory, a third bin ("blue_bin" or "yellow_bin", place of the same name) in front of the arm.
enum class Props { none, drinks, tray, defects, bins };
const char* scenario_name(Scenario s);
// Parses "kitchen" / "factory"; throws std::invalid_argument naming the accepted values otherwise.
Scenario parse_scenario(const std::string& name);

struct SceneLayout {
  Scenario scenario = Scenario::kitchen;
  std::uint32_t seed = 0;
  std::vector<SceneObject> objects;
  std::vector<Place> places;
  Props props = Props::none;
  Eigen::Isometry3d arm_base = Eigen::Isometry3d::Identity();  // bottom of link_base in the world
  double work_surface_z = 0.0;  // height of the table / bench top the objects stand on
  render::Lighting lighting;
  std::vector<render::ShadowPlane> shadow_planes;  // flat supports that receive shadows (table, belt)
  // The robot's HD camera at 1280x720; use camera.resized(448, 448) for the model's frame (same vertical
  // field of view and pose; the square frame is the centre of the wide one).
  render::Camera camera = render::Camera(1280, 720, 1.0, Eigen::Isometry3d::Identity());

  const SceneObject& object(const std::string& name) const;  // throws std::out_of_range if absent
  const Place& place(const std::string& name) const;         // throws std::out_of_range if absent
  bool has_object(const std::string& name) const;
};

// Kitchen: table, water cup (water visible), empty cup, bottle, plate, a seated person across the table,
// a counter with a sink, walls, floor and carpet.
// Places: arm_base, table_top, plate, cup_target (in front of the person, within both reaches, to the right of
// the plate as the person sees it, i.e. +y of it), person_reach, person_head, person_chest, sink, water_cup_start,
// empty_cup_start, bottle_start, far_end (the table's far-left corner, away from the person).
SceneLayout make_kitchen(std::uint32_t seed);

// Factory: a workbench with a conveyor, 3..6 gears on the belt of which exactly one ("gear_defective") has
// teeth missing, a red reject bin and a green good-parts bin on the bench, walls and a floor.
// Places: arm_base, bench_top, conveyor, red_bin, green_bin (centre of the opening at rim height, radius = the
// inner half-width), defective_gear_start, gear_<i>_start for the good gears, bench_empty (a free part of the
// bench within reach).
SceneLayout make_factory(std::uint32_t seed);

SceneLayout make_scene(Scenario scenario, std::uint32_t seed, Props props = Props::none);

// The props of an intent scene added to a standard layout (make_scene does this); `props` must suit its scenario
// (std::invalid_argument otherwise).
void add_kitchen_props(SceneLayout& layout, Props props);
void add_factory_props(SceneLayout& layout, Props props);

// Adds every object of the layout to the world as a rigid body (entity ids assigned by the world, in layout
// order). Does not add the arm: call world.add_arm with layout.arm_base as its base pose.
void add_to_world(const SceneLayout& layout, World& world);

// Without physics: the layout's visuals at their start poses with entity ids 1, 2, ... in layout order, and
// the matching entity list. For rendering a layout on its own (tools, tests).
void layout_visuals(const SceneLayout& layout, std::vector<VisualInstance>& out, std::vector<Entity>& entities);

// Full path of one of the scene meshes in src/sim/assets/scene/.
std::string scene_mesh(const std::string& file_name);

}  // namespace h2rat::sim::scene
