// Dimensions of the meshes tools/sim/make_scene_meshes.py writes to src/sim/assets/scene/ (keep the two in
// step): the scene's collision primitives are sized from these.
#pragma once

namespace h2rat::sim::scene::meshes {

constexpr double kCupHeight = 0.100;            // base to rim
constexpr double kCupBottomRadius = 0.034, kCupTopRadius = 0.040;
constexpr double kCupCollisionRadius = 0.037;   // a cylinder between the tapered wall's radii
constexpr double kCupWaterLevel = 0.0816;       // above the base (cup_water.obj, 80 % of the inner height)
constexpr double kBottleHeight = 0.240, kBottleRadius = 0.033;
constexpr double kPlateHeight = 0.024, kPlateRadius = 0.116;

// The factory's two bins (built of boxes by make_bin, no mesh): outer depth towards the conveyor (x), width
// (y), height, and wall thickness. The judge and the cases read where a bin's inside is from these.
constexpr double kBinOuterX = 0.15, kBinOuterY = 0.20, kBinHeight = 0.12, kBinWall = 0.008;

struct GearMesh {
  int teeth;
  double tip_radius, root_radius, thickness;
};
// gear_z<teeth>.obj and gear_z<teeth>_missing.obj (teeth 1..round(0.3 * teeth) ground off); origin at the bottom face centre.
constexpr GearMesh kGears[] = {{12, 0.042, 0.0304, 0.020}, {16, 0.052, 0.0410, 0.020}, {20, 0.062, 0.0513, 0.022}};

}  // namespace h2rat::sim::scene::meshes
