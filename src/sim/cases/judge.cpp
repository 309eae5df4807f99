#include "sim/cases/judge.h"

#include <cmath>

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
  if (layout.scenario == scene::Scenario::kitchen) cup_ = world.find_body("water_cup");
}

bool TaskMonitor::is_upper_arm(int entity) const {
  return entity > 0 && entity < static_cast<int>(upper_arm_.size()) && upper_arm_[static_cast<size_t>(entity)];
}

bool TaskMonitor::is_obstacle(int entity) const {
  if (entity <= 0 || entity >= static_cast<int>(kinds_.size())) return false;
  const EntityKind k = kinds_[static_cast<size_t>(entity)];
  if (k == EntityKind::furniture || k == EntityKind::person) return true;
  const std::string& n = names_[static_cast<size_t>(entity)];
  return n == "red_bin" || n == "green_bin";
}

void TaskMonitor::observe(const World& world) {
  if (cup_) max_cup_tilt_ = std::max(max_cup_tilt_, tilt_degrees(pose_of(*cup_)));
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

Judgement TaskMonitor::judge(const World& world) const {
  Judgement j;
  const Arm* arm = world.arm();
  const GraspState grasp = arm ? arm->grasp() : GraspState{};
  j.measured["arm_hit"] = arm_hit_;
  auto fail = [&j](const std::string& why) {
    if (j.reason.empty()) j.reason = why;
  };
  if (!arm_hit_.empty()) fail("the arm hit something: " + arm_hit_);
  if (layout_.scenario == scene::Scenario::kitchen) {
    const btRigidBody* cup = world.find_body("water_cup");
    const btRigidBody* plate = world.find_body("plate");
    const Eigen::Isometry3d pose = pose_of(*cup);
    const Eigen::Vector3d p = pose.translation();
    const double speed = cup->getLinearVelocity().length();
    const Eigen::Vector3d plate_p = pose_of(*plate).translation();
    const scene::Place& reach = layout_.place("person_reach");
    const double top = layout_.work_surface_z;
    const double base_z = p.z() - 0.5 * scene::meshes::kCupHeight;
    const double reach_d = (p - reach.position).head<2>().norm();
    const double plate_d = (p - plate_p).head<2>().norm();
    j.measured["cup_position"] = vec(p);
    j.measured["cup_tilt_deg"] = tilt_degrees(pose);
    j.measured["max_cup_tilt_deg"] = max_cup_tilt_;
    j.measured["cup_speed"] = speed;
    j.measured["held"] = grasp.holding && grasp.body == cup;
    j.measured["distance_from_person_reach_centre"] = reach_d;
    j.measured["distance_from_plate_centre"] = plate_d;
    j.measured["right_of_plate_by"] = p.y() - plate_p.y();
    if (max_cup_tilt_ > kSpillTiltDeg) fail("water spilled: the cup tilted to " + std::to_string(max_cup_tilt_) + " deg");
    if (grasp.holding && grasp.body == cup) fail("the cup is still in the hand");
    if (tilt_degrees(pose) > kUprightDeg) fail("the cup is not upright");
    if (speed > kRestSpeed) fail("the cup is still moving");
    if (std::abs(base_z - top) > 0.01) fail(plate_d < scene::meshes::kPlateRadius ? "the cup stands on the plate"
                                                                                  : "the cup is not on the table top");
    if (reach_d > reach.radius) fail("the cup is out of the person's reach");
    if (plate_d < scene::meshes::kPlateRadius + scene::meshes::kCupCollisionRadius - 0.005) fail("the cup is on the plate");
    if (p.y() < plate_p.y() + 0.5 * scene::meshes::kPlateRadius) fail("the cup is not to the right of the plate");
    if (j.reason.empty()) j.reason = "delivered";
  } else {
    const btRigidBody* gear = world.find_body("gear_defective");
    const btRigidBody* red = world.find_body("red_bin");
    const btRigidBody* green = world.find_body("green_bin");
    const double rim = layout_.place("red_bin").position.z();
    const Eigen::Vector3d g = pose_of(*gear).translation();
    j.measured["gear_position"] = vec(g);
    j.measured["gear_speed"] = gear->getLinearVelocity().length();
    j.measured["held"] = grasp.holding && grasp.body == gear;
    const bool in_red = inside_bin(*red, g, rim), in_green = inside_bin(*green, g, rim);
    j.measured["in_red_bin"] = in_red;
    j.measured["in_green_bin"] = in_green;
    if (grasp.holding && grasp.body == gear) fail("the gear is still in the hand");
    if (in_green) fail("the defective gear is in the green good-parts bin");
    if (!in_red) fail("the defective gear is not in the red bin");
    if (gear->getLinearVelocity().length() > kRestSpeed) fail("the gear is still moving");
    nlohmann::json good = nlohmann::json::array();
    for (const Entity& e : world.entities()) {
      if (e.name.rfind("gear_", 0) != 0 || e.name == "gear_defective") continue;
      const Eigen::Vector3d q = pose_of(*world.body_of_entity(e.id)).translation();
      if (inside_bin(*red, q, rim) || inside_bin(*green, q, rim)) {
        good.push_back(e.name);
        fail("a good gear (" + e.name + ") is in a bin");
      }
    }
    j.measured["good_gears_in_bins"] = good;
    if (j.reason.empty()) j.reason = "rejected";
  }
  j.success = j.reason == "delivered" || j.reason == "rejected";
  return j;
}

}  // namespace h2rat::sim::cases
