#include "sim/cases/judge.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

#include "sim/physics/arm.h"
#include "sim/scene/scene_meshes.h"

namespace h2rat::sim::cases {
namespace {

constexpr double kPi = 3.14159265358979323846;
const Eigen::Vector2d kBinInnerHalf(0.5 * scene::meshes::kBinOuterX - scene::meshes::kBinWall,
                                    0.5 * scene::meshes::kBinOuterY - scene::meshes::kBinWall);

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// Is the point inside a bin (its body frame at the bottom centre), below the rim?
bool inside_bin(const btRigidBody& bin, const Eigen::Vector3d& p, double rim_z) {
  const Eigen::Vector3d local = pose_of(bin).inverse() * p;
  return std::abs(local.x()) < kBinInnerHalf.x() && std::abs(local.y()) < kBinInnerHalf.y() && p.z() < rim_z &&
         local.z() > -0.01;
}

}  // namespace

double tilt_degrees(const Eigen::Isometry3d& pose) {
  const double c = std::clamp(pose.linear().col(2).z(), -1.0, 1.0);
  return std::acos(c) * 180.0 / kPi;
}

TaskMonitor::TaskMonitor(const World& world, const scene::SceneLayout& layout) : layout_(layout) {
  const auto& entities = world.entities();
  kinds_.assign(entities.size() + 1, EntityKind::background);
  names_.assign(entities.size() + 1, "");
  upper_arm_.assign(entities.size() + 1, false);
  for (const Entity& e : entities) {
    kinds_[static_cast<size_t>(e.id)] = e.kind;
    names_[static_cast<size_t>(e.id)] = e.name;
    upper_arm_[static_cast<size_t>(e.id)] =
        e.kind == EntityKind::arm_link && (e.name == "link_2" || e.name == "link_3" || e.name == "link_4" || e.name == "link_5");
  }
  for (const scene::SceneObject& o : layout.objects) {
    const bool water = std::any_of(o.visuals.begin(), o.visuals.end(), [](const auto& v) {
      return v.shape.mesh_path.find("cup_water") != std::string::npos;
    });
    if (water) water_.push_back({o.name, world.find_body(o.name), 0.0});
  }
}

Task scene_task(scene::Scenario scenario) {
  if (scenario == scene::Scenario::kitchen) return Task{};
  return Task{"gear_defective", "defective gear", "red_bin", "in the red bin"};
}

double TaskMonitor::max_tilt(const std::string& object) const {
  for (const WaterHolder& w : water_)
    if (w.name == object) return w.max_tilt;
  return 0.0;
}

bool TaskMonitor::is_upper_arm(int entity) const {
  return entity > 0 && entity < static_cast<int>(upper_arm_.size()) && upper_arm_[static_cast<size_t>(entity)];
}

bool TaskMonitor::is_obstacle(int entity) const {
  if (entity <= 0 || entity >= static_cast<int>(kinds_.size())) return false;
  const EntityKind k = kinds_[static_cast<size_t>(entity)];
  if (k == EntityKind::furniture || k == EntityKind::person) return true;
  const std::string& n = names_[static_cast<size_t>(entity)];
  return n.size() > 4 && n.compare(n.size() - 4, 4, "_bin") == 0;  // red, green (and an intent case's third)
}

void TaskMonitor::observe(const World& world) {
  for (WaterHolder& w : water_)
    if (w.body) w.max_tilt = std::max(w.max_tilt, tilt_degrees(pose_of(*w.body)));
  if (!arm_hit_.empty()) return;
  // An upper arm link in contact with furniture or the person (the hand and fingers may brush the belt).
  const btCollisionDispatcher* dispatcher =
      static_cast<const btCollisionDispatcher*>(world.dynamics().getDispatcher());
  const int n = dispatcher->getNumManifolds();
  for (int i = 0; i < n; ++i) {
    const btPersistentManifold* m = dispatcher->getManifoldByIndexInternal(i);
    if (m->getNumContacts() == 0) continue;
    const int a = m->getBody0()->getUserIndex(), b = m->getBody1()->getUserIndex();
    const int link = is_upper_arm(a) ? a : is_upper_arm(b) ? b : 0;
    const int other = link == a ? b : a;
    if (!link || !is_obstacle(other)) continue;
    for (int c = 0; c < m->getNumContacts(); ++c) {
      if (m->getContactPoint(c).getDistance() < 0.001) {
        arm_hit_ = names_[static_cast<size_t>(link)] + " hit " + names_[static_cast<size_t>(other)];
        return;
      }
    }
  }
}

Judgement TaskMonitor::judge(const World& world) const { return judge(world, scene_task(layout_.scenario)); }

Judgement TaskMonitor::judge(const World& world, const Task& task) const {
  Judgement j;
  j.measured["arm_hit"] = arm_hit_;
  if (!arm_hit_.empty()) j.reason = "the arm hit something: " + arm_hit_;
  if (!world.find_body(task.object)) throw std::invalid_argument("judge: no body '" + task.object + "' in the scene");
  if (layout_.scenario == scene::Scenario::kitchen) judge_kitchen(world, task, j);
  else judge_factory(world, task, j);
  j.success = j.reason == "delivered" || j.reason == "rejected";
  return j;
}

void TaskMonitor::judge_kitchen(const World& world, const Task& task, Judgement& j) const {
  auto fail = [&j](const std::string& why) {
    if (j.reason.empty()) j.reason = why;
  };
  const GraspState grasp = world.arm() ? world.arm()->grasp() : GraspState{};
  const btRigidBody* cup = world.find_body(task.object);
  const btRigidBody* plate = world.find_body("plate");
  const Eigen::Isometry3d pose = pose_of(*cup);
  const Eigen::Vector3d p = pose.translation();
  const double speed = cup->getLinearVelocity().length();
  const Eigen::Vector3d plate_p = pose_of(*plate).translation();
  const double base_z = p.z() - 0.5 * scene::meshes::kCupHeight;  // the drinks share the cup's body
  const double plate_d = (p - plate_p).head<2>().norm();
  const std::string the = "the " + task.noun;
  const double max_tilt = this->max_tilt(task.object);
  j.measured["cup_position"] = vec(p);
  j.measured["cup_tilt_deg"] = tilt_degrees(pose);
  j.measured["max_cup_tilt_deg"] = max_tilt;
  j.measured["cup_speed"] = speed;
  j.measured["held"] = grasp.holding && grasp.body == cup;
  if (task.object != "water_cup") j.measured["object"] = task.object;
  if (max_tilt > kSpillTiltDeg) fail("water spilled: " + the + " tilted to " + std::to_string(max_tilt) + " deg");
  if (grasp.holding && grasp.body == cup) fail(the + " is still in the hand");
  if (tilt_degrees(pose) > kUprightDeg) fail(the + " is not upright");
  if (speed > kRestSpeed) fail(the + " is still moving");
  if (!task.place.empty()) {
    // Standing on the place's disc, on the surface it lies on (the table; the tray's top).
    const scene::Place& at = layout_.place(task.place);
    const double d = (p - at.position).head<2>().norm();
    j.measured["place"] = task.place;
    j.measured["distance_from_place_centre"] = d;
    j.measured["base_above_place"] = base_z - at.position.z();
    if (std::abs(base_z - at.position.z()) > 0.01 || d > at.radius) fail(the + " is not " + task.where);
    if (j.reason.empty()) j.reason = "delivered";
    return;
  }
  const scene::Place& reach = layout_.place("person_reach");
  const double top = layout_.work_surface_z;
  const double reach_d = (p - reach.position).head<2>().norm();
  j.measured["distance_from_person_reach_centre"] = reach_d;
  j.measured["distance_from_plate_centre"] = plate_d;
  j.measured["right_of_plate_by"] = p.y() - plate_p.y();
  if (std::abs(base_z - top) > 0.01) fail(plate_d < scene::meshes::kPlateRadius ? the + " stands on the plate"
                                                                                : the + " is not on the table top");
  if (reach_d > reach.radius) fail(the + " is out of the person's reach");
  if (plate_d < scene::meshes::kPlateRadius + scene::meshes::kCupCollisionRadius - 0.005) fail(the + " is on the plate");
  if (p.y() < plate_p.y() + 0.5 * scene::meshes::kPlateRadius) fail(the + " is not to the right of the plate");
  if (j.reason.empty()) j.reason = "delivered";
}

void TaskMonitor::judge_factory(const World& world, const Task& task, Judgement& j) const {
  auto fail = [&j](const std::string& why) {
    if (j.reason.empty()) j.reason = why;
  };
  const GraspState grasp = world.arm() ? world.arm()->grasp() : GraspState{};
  const btRigidBody* gear = world.find_body(task.object);
  const std::string the = "the " + task.noun;
  const double rim = layout_.place(task.place).position.z();
  const Eigen::Vector3d g = pose_of(*gear).translation();
  j.measured["gear_position"] = vec(g);
  j.measured["gear_speed"] = gear->getLinearVelocity().length();
  j.measured["held"] = grasp.holding && grasp.body == gear;
  if (task.object != "gear_defective") j.measured["object"] = task.object;
  // Every bin of the scene: the wanted one, and the others the object must not be in.
  std::vector<const btRigidBody*> bins;
  bool in_wanted = false;
  std::string in_other;
  for (const scene::SceneObject& o : layout_.objects) {
    if (o.name.size() <= 4 || o.name.compare(o.name.size() - 4, 4, "_bin") != 0) continue;
    const btRigidBody* bin = world.find_body(o.name);
    bins.push_back(bin);
    const bool in = inside_bin(*bin, g, rim);
    j.measured["in_" + o.name] = in;
    if (in && o.name == task.place) in_wanted = true;
    if (in && o.name != task.place && in_other.empty())
      in_other = o.name == "green_bin" ? "the green good-parts bin" : "the " + (o.colour.empty() ? o.name : o.colour + " bin");
  }
  if (grasp.holding && grasp.body == gear) fail("the gear is still in the hand");
  if (!in_other.empty()) fail(the + " is in " + in_other);
  if (!in_wanted) fail(the + " is not " + task.where);
  if (gear->getLinearVelocity().length() > kRestSpeed) fail("the gear is still moving");
  // No other gear in any bin: a good one (or another defective one, which the person did not ask for now).
  nlohmann::json others = nlohmann::json::array();
  for (const Entity& e : world.entities()) {
    if (e.name.rfind("gear_", 0) != 0 || e.name == task.object) continue;
    const Eigen::Vector3d q = pose_of(*world.body_of_entity(e.id)).translation();
    const bool in_a_bin = std::any_of(bins.begin(), bins.end(), [&](const btRigidBody* b) { return inside_bin(*b, q, rim); });
    if (!in_a_bin) continue;
    others.push_back(e.name);
    const bool defective = e.name == "gear_defective" ||
                           std::any_of(layout_.places.begin(), layout_.places.end(),
                                       [&](const scene::Place& pl) { return pl.name == "defective_" + e.name; });
    fail(std::string(defective ? "another defective gear" : "a good gear") + " (" + e.name + ") is in a bin");
  }
  j.measured["good_gears_in_bins"] = others;
  if (j.reason.empty()) j.reason = "rejected";
}

}  // namespace h2rat::sim::cases
