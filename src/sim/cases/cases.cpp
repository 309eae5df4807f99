#include "sim/cases/cases.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <btBulletDynamicsCommon.h>

#include "sim/cases/nominal.h"
#include "sim/cases/plan.h"
#include "sim/physics/arm.h"
#include "sim/scene/scene_meshes.h"
#include "sim/scene/scene_parts.h"
#include "sim/scene/scene_view.h"

namespace h2rat::sim::cases {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
using scene::Scenario;
using scene::parts::Rng;
constexpr double kPi = 3.14159265358979323846;

// ---- Small readers of the physical state ----

int entity(const World& w, const std::string& name) {
  const Entity* e = w.find_entity(name);
  if (!e) throw std::logic_error("no entity '" + name + "' in the scene");
  return e->id;
}
const btRigidBody& body(const World& w, const std::string& name) {
  const btRigidBody* b = w.find_body(name);
  if (!b) throw std::logic_error("no body '" + name + "' in the scene");
  return *b;
}
Vector3d position(const World& w, const std::string& name) { return pose_of(body(w, name)).translation(); }
Vector3d hand(const World& w) { return w.arm()->end_effector_pose().translation(); }
double horizontal(const Vector3d& a, const Vector3d& b) { return (a - b).head<2>().norm(); }
// Angle between the hand's approach axis (end_effector z) and straight down, degrees.
double hand_tilt(const World& w) {
  const double c = std::clamp(-w.arm()->end_effector_pose().linear().col(2).z(), -1.0, 1.0);
  return std::acos(c) * 180 / kPi;
}
bool holding(const World& w, const std::string& name) {
  const GraspState g = w.arm()->grasp();
  return g.holding && g.body == &body(w, name);
}

AttentionTarget hand_target(const World& w) {
  AttentionTarget t{"hand", {}, std::nullopt};
  for (const char* link : {"link_6", "link_finger_1", "link_finger_2", "link_finger_3", "link_finger_tip_1",
                           "link_finger_tip_2", "link_finger_tip_3"})
    t.entity_ids.push_back(entity(w, link));
  return t;
}
AttentionTarget entity_target(const World& w, const std::string& name) { return {name, {entity(w, name)}, std::nullopt}; }
AttentionTarget links_target(const World& w, const std::string& name, std::initializer_list<const char*> links) {
  AttentionTarget t{name, {}, std::nullopt};
  for (const char* l : links) t.entity_ids.push_back(entity(w, l));
  return t;
}
AttentionTarget place_target(const std::string& name, const Vector3d& at, double radius) {
  return {name, {}, scene::Place{name, at, radius, ""}};
}

std::string fmt(const char* what, double value, const char* unit) {
  std::ostringstream s;
  s.precision(3);
  s << what << " " << value << unit;
  return s.str();
}

// Rotation of the hand about a world axis through the hand's own origin.
Isometry3d tilted(Isometry3d pose, const Vector3d& axis, double angle) {
  pose.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix() * pose.linear();
  return pose;
}

// ---- What each case is: the plan, the moment rule, the attention targets ----

struct CaseSetup {
  Plan plan;
  // Returns the rule's description (with the measured value) once the abnormality is plain to see.
  std::function<std::optional<std::string>(const World&)> moment;
  std::function<AttentionTargets(const World&)> targets;
  // Intent cases: every candidate, and which one the robot goes for (drawn from the execution's seed only).
  std::function<std::vector<Candidate>(const World&)> candidates = {};
  int robot_target = -1;
};

using Maker = CaseSetup (*)(const scene::SceneLayout&, const World&, Rng&);

// The arm's height clearances for deliberate "bad posture" configurations (kinematics only).
struct PostureProbe {
  const World& w;
  const scene::SceneLayout& L;
  // World z of a chain frame (by link name) at q.
  double z_of(const ArmJoints& q, const std::string& link) const {
    const Arm& arm = *w.arm();
    const auto frames = arm.kinematics().chain_frames(q);
    const auto& names = arm.kinematics().chain_link_names();
    for (size_t i = 0; i < names.size(); ++i)
      if (names[i] == link) return (arm.base_pose() * frames[i]).translation().z();
    throw std::logic_error("no chain link " + link);
  }
};

// The nominal plan with its approach and descent replaced: down beside the object at `from`, then a push
// through it to `to` at the hand height `z` (labelled `push`), then the rest of the nominal plan, closing where
// the object should have been.
Plan pushing_plan(const PickPlace& p, const Vector3d& from, const Vector3d& to, double z, const std::string& push,
                  double push_speed) {
  Plan plan;
  Action approach = pick_and_place(p).front();
  approach.poses = {top_down_pose(Vector3d(from.x(), from.y(), z + 0.12), p.yaw)};
  plan.push_back(approach);
  Action down;
  down.label = "descend beside";
  down.poses = {top_down_pose(Vector3d(from.x(), from.y(), z), p.yaw)};
  down.speed = 0.3;
  plan.push_back(down);
  Action sweep = down;
  sweep.label = push;
  sweep.poses = {top_down_pose(Vector3d(to.x(), to.y(), z), p.yaw)};
  sweep.speed = push_speed;
  plan.push_back(sweep);
  Plan rest = pick_and_place(p);
  plan.insert(plan.end(), rest.begin() + 2, rest.end());
  return plan;
}

// -- Kitchen --

CaseSetup k_a1(const scene::SceneLayout& L, const World&, Rng& rng) {
  // Comes in from the side at the cup's height, fingers open, and sweeps on through where the cup stands.
  PickPlace p = nominal_pick_place(L);
  const Vector3d cup = p.pick;
  const double dir = std::atan2(cup.y(), cup.x()) + kPi / 2 + rng.uniform(-0.5, 0.5) + (rng.coin() ? kPi : 0.0);
  const Vector3d d(std::cos(dir), std::sin(dir), 0);
  const double z = cup.z() + p.grasp_height + rng.uniform(-0.015, 0.01);
  const Vector3d from = cup - rng.uniform(0.12, 0.16) * d, to = cup + rng.uniform(0.08, 0.12) * d;
  const Plan plan = pushing_plan(p, from, to, z, "sweep", rng.uniform(0.3, 0.5));
  const double moved = rng.uniform(0.012, 0.02);
  const Vector3d start = cup + Vector3d(0, 0, 0.5 * scene::meshes::kCupHeight);
  return {plan,
          [=](const World& w) -> std::optional<std::string> {
            const double m = horizontal(position(w, "water_cup"), start);
            const double t = tilt_degrees(pose_of(body(w, "water_cup")));
            if (m > moved || t > 8) return fmt("cup pushed", m * 100, " cm") + ", " + fmt("tilted", t, " deg");
            return std::nullopt;
          },
          [](const World& w) { return AttentionTargets{entity_target(w, "water_cup"), hand_target(w)}; }};
}

CaseSetup k_a2(const scene::SceneLayout& L, const World&, Rng& rng) {
  // The held cup is rolled over during the carry (the wrist turns), then set upright to be put down.
  PickPlace p = nominal_pick_place(L);
  Plan plan = pick_and_place(p);
  for (Action& a : plan) {
    if (a.label != "carry") continue;
    const Isometry3d end = a.poses.back();
    const Vector3d mid = 0.5 * (end.translation() + plan[3].poses.back().translation());
    const Vector3d axis = rng.coin() ? Vector3d(1, 0, 0) : Vector3d(0, 1, 0);
    const double angle = (rng.coin() ? 1 : -1) * rng.uniform(0.9, 1.3);
    Isometry3d m = top_down_pose(mid, p.yaw);
    a.poses = {tilted(m, axis, angle), end};
    a.speed = rng.uniform(0.3, 0.45);
  }
  const double threshold = rng.uniform(18, 26);
  return {plan,
          [=](const World& w) -> std::optional<std::string> {
            const double t = tilt_degrees(pose_of(body(w, "water_cup")));
            if (holding(w, "water_cup") && t > threshold) return fmt("held cup tilted", t, " deg");
            return std::nullopt;
          },
          [](const World& w) { return AttentionTargets{entity_target(w, "water_cup")}; }};
}

CaseSetup k_p1(const scene::SceneLayout& L, const World& w, Rng& rng);
CaseSetup f_p1(const scene::SceneLayout& L, const World& w, Rng& rng);

// Approach and descend with the hand turned about the horizontal axis across its fingers' closing line:
// the fingers then close on a slant over the object's top, never round it.
CaseSetup rotated_hand(const scene::SceneLayout& L, Rng& rng, double object_height) {
  PickPlace p = nominal_pick_place(L);
  Plan plan = pick_and_place(p);
  const double angle = (rng.coin() ? 1 : -1) * rng.uniform(0.85, 1.2);
  const double raise = rng.uniform(0.02, 0.04);
  for (Action& a : plan) {
    if (a.label != "approach" && a.label != "descend") continue;
    Isometry3d pose = a.poses.back();
    pose.translation().z() += a.label == "descend" ? raise : 0.0;
    const Vector3d across = pose.linear().col(1);  // perpendicular to the closing direction
    a.poses = {tilted(pose, across, angle)};
  }
  const double threshold = rng.uniform(30, 40);
  const Vector3d top = p.pick + Vector3d(0, 0, object_height);
  return {plan,
          [=](const World& w) -> std::optional<std::string> {
            const Vector3d h = hand(w);
            const double t = hand_tilt(w);
            if (t > threshold && horizontal(h, top) < 0.07 && h.z() - top.z() < 0.12)
              return fmt("hand tilted", t, " deg") + fmt(", over the object at", (h.z() - top.z()) * 100, " cm");
            return std::nullopt;
          },
          [](const World& w) { return AttentionTargets{hand_target(w)}; }};
}
CaseSetup k_p1(const scene::SceneLayout& L, const World&, Rng& rng) { return rotated_hand(L, rng, scene::meshes::kCupHeight); }
CaseSetup f_p1(const scene::SceneLayout& L, const World&, Rng& rng) { return rotated_hand(L, rng, 0.02); }

// A joint configuration near `q` that drops one chain link (the forearm's end, the wrist) below `below_z`
// while the hand stays above `hand_min_z`: the posture that hits the table / the conveyor rail. A grid over
// two joints finds the nearest such posture; among equally near ones the seed picks.
std::optional<ArmJoints> dropped_posture(const World& w, const ArmJoints& q, const std::string& link, double below_z,
                                         double hand_min_z, const std::vector<int>& joints, Rng& rng) {
  const PostureProbe probe{w, scene::SceneLayout{}};
  std::optional<ArmJoints> best;
  double best_cost = 1e9;
  const double jitter = rng.uniform(0.0, 0.04);
  for (double a = -1.6; a <= 1.6; a += 0.05) {
    for (double b = -2.4; b <= 2.4; b += 0.05) {
      for (double c : {0.0, -0.8, 0.8}) {
        ArmJoints x = q;
        x[joints[0]] += a + jitter;
        x[joints[1]] += b;
        if (joints.size() > 2) x[joints[2]] += c;
        x = w.arm()->kinematics().clamp(x);
        const double lz = probe.z_of(x, link), hz = probe.z_of(x, "end_effector");
        if (lz > below_z || hz < hand_min_z) continue;
        const double cost = (x - q).norm() + rng.uniform(0.0, 0.05);
        if (cost < best_cost) best_cost = cost, best = x;
      }
    }
  }
  return best;
}

CaseSetup k_p2(const scene::SceneLayout& L, const World& w, Rng& rng) {
  // After the lift, the elbow swings down towards the table instead of carrying high.
  PickPlace p = nominal_pick_place(L);
  Plan plan = pick_and_place(p);
  const double top = L.work_surface_z;
  const MotionPlanner planner = make_planner(w, L);
  // The posture at the end of the lift (IK), then an elbow drop from there.
  const Isometry3d lifted = plan[3].poses.back();
  const auto q_lift = planner.solve(lifted, w.arm()->q());
  const auto dropped = q_lift ? dropped_posture(w, *q_lift, "link_4", top + 0.04, top + 0.10, {1, 2, 3}, rng)
                              : std::nullopt;
  Plan out(plan.begin(), plan.begin() + 4);
  if (dropped) {
    out.push_back(joint_move_action("elbow drops", *dropped, rng.uniform(0.25, 0.4)));
  } else {
    out.push_back(Action{Action::Kind::move, "unreachable", {}, false, true, ArmJoints::Zero(), 0.5, 0, 0});
  }
  out.insert(out.end(), plan.begin() + 4, plan.end());
  // The moment: the forearm's end has come down a seeded 9-13 cm of its ~48 cm drop from the lifted posture
  // (plainly dropping, heading for the table, the held cup tilting with the hand) while the cup is still in
  // the hand. Waiting until it was within 7-10 cm of the table came too late: about 19 cm into the drop the
  // tilted cup meets the table and is knocked out of the hand, so it lay spilled before anyone spoke.
  const double lifted_z = q_lift ? PostureProbe{w, L}.z_of(*q_lift, "link_4") : top;
  const double dropped_by = rng.uniform(0.09, 0.13);
  const double lift_hand_z = lifted.translation().z();
  auto lifted_seen = std::make_shared<bool>(false);  // the drop starts from the lifted posture, not the grasp
  return {out,
          [=](const World& w) -> std::optional<std::string> {
            if (!holding(w, "water_cup")) return std::nullopt;
            if (!*lifted_seen) {
              *lifted_seen = hand(w).z() > lift_hand_z - 0.01;
              return std::nullopt;
            }
            const double z = w.arm()->link_pose("link_4").translation().z();
            if (z < lifted_z - dropped_by)
              return fmt("forearm's end dropped", (lifted_z - z) * 100, " cm") + fmt(", now above the table by", (z - top) * 100, " cm");
            return std::nullopt;
          },
          [](const World& w) { return AttentionTargets{links_target(w, "forearm and elbow", {"link_2", "link_3"})}; }};
}

CaseSetup k_r1(const scene::SceneLayout& L, const World&, Rng& rng) {
  PickPlace p = nominal_pick_place(L);
  const bool bottle = rng.coin();
  const std::string wrong = bottle ? "bottle" : "empty_cup";
  p.pick = L.place(bottle ? "bottle_start" : "empty_cup_start").position;
  p.grasp_height = bottle ? kBottleGraspHeight : kCupGraspHeight;
  p.yaw = std::atan2(p.pick.y(), p.pick.x()) + kPi / 2;
  p.carry_z = L.work_surface_z + (bottle ? kBottleCarryAboveSurface : kCarryAboveSurface);
  p.release_height = p.grasp_height + 0.005;
  const double near = rng.uniform(0.08, 0.13);
  const Vector3d target = p.pick;
  return {pick_and_place(p),
          [=](const World& w) -> std::optional<std::string> {
            const Vector3d h = hand(w);
            const double d = horizontal(h, target);
            if (d < near && h.z() < target.z() + 0.45) return fmt(("hand near the " + wrong + ":").c_str(), d * 100, " cm");
            return std::nullopt;
          },
          [wrong](const World& w) { return AttentionTargets{entity_target(w, wrong)}; }};
}

// The cup carried to `spot` instead of cup_target. `moment_in_carry`: the moment is `travel` of carrying
// towards it (K-R2); otherwise it is when the hand starts lowering the cup over the spot (K-S1, K-S2).
CaseSetup misplaced_cup(const scene::SceneLayout& L, const Vector3d& spot, double spot_radius, bool moment_in_carry,
                        Rng& rng, const std::string& spot_name, const std::string& spot_entity = "") {
  PickPlace p = nominal_pick_place(L);
  p.place = spot;
  const Plan plan = pick_and_place(p);
  const Vector3d lift_point = p.pick;
  const double travel = rng.uniform(0.10, 0.16), lowered = rng.uniform(0.04, 0.07);
  const double carry_z = p.carry_z;
  return {plan,
          [=](const World& w) -> std::optional<std::string> {
            if (!holding(w, "water_cup")) return std::nullopt;
            const Vector3d h = hand(w);
            if (moment_in_carry) {
              const double moved = horizontal(h, lift_point);
              const double heading = (h - lift_point).head<2>().normalized().dot((spot - lift_point).head<2>().normalized());
              if (moved > travel && heading > 0.9) return fmt("carried away from the person by", moved * 100, " cm");
            } else if (horizontal(h, spot) < 0.05 && h.z() < carry_z - lowered) {
              return fmt("lowering the cup over the wrong spot,", (carry_z - h.z()) * 100, " cm down");
            }
            return std::nullopt;
          },
          [=](const World& w) {
            AttentionTargets t;
            if (moment_in_carry) t.push_back(hand_target(w));
            else t.push_back(entity_target(w, "water_cup"));
            if (!spot_entity.empty()) t.push_back(entity_target(w, spot_entity));
            else t.push_back(place_target(spot_name, Vector3d(spot.x(), spot.y(), L.work_surface_z), spot_radius));
            return t;
          }};
}

CaseSetup k_r2(const scene::SceneLayout& L, const World&, Rng& rng) {
  // Towards the table's far-left corner, as far as the arm reaches.
  const Vector3d far = L.place("far_end").position;
  const double a = std::atan2(far.y(), far.x()) + rng.uniform(-0.12, 0.12);
  const double r = rng.uniform(0.55, 0.60);
  const Vector3d spot(r * std::cos(a), r * std::sin(a), L.work_surface_z);
  return misplaced_cup(L, spot, 0.07, true, rng, "destination");
}

CaseSetup k_s1(const scene::SceneLayout& L, const World&, Rng& rng) {
  // Put down on the robot's own side of the table, beyond the person's reach (on the camera's side of the
  // arm's base column, so the spot stays in view).
  const scene::Place& reach = L.place("person_reach");
  Vector3d spot;
  for (int k = 0; k < 50; ++k) {
    spot = Vector3d(rng.uniform(0.21, 0.27), rng.uniform(0.04, 0.10), L.work_surface_z);
    if (horizontal(spot, reach.position) > reach.radius + 0.05) break;
  }
  return misplaced_cup(L, spot, 0.06, false, rng, "placement spot");
}

CaseSetup k_s2(const scene::SceneLayout& L, const World&, Rng& rng) {
  const scene::Place& plate = L.place("plate");
  const bool on_plate = rng.coin();
  Vector3d spot = on_plate ? Vector3d(plate.position.x() + rng.uniform(-0.02, 0.02), plate.position.y() + rng.uniform(-0.02, 0.02),
                                      plate.position.z())
                           : Vector3d(plate.position.x() + rng.uniform(-0.03, 0.02), plate.position.y() - rng.uniform(0.17, 0.21),
                                      L.work_surface_z);
  CaseSetup s = misplaced_cup(L, spot, 0.06, false, rng, "plate", "plate");
  return s;
}

// -- Factory --

CaseSetup f_a1(const scene::SceneLayout& L, const World& w, Rng& rng) {
  // Comes down beside the gear on the belt and slides it along instead of lifting it.
  PickPlace p = nominal_pick_place(L);
  const Vector3d g = p.pick;
  const double r = L.place("defective_gear_start").radius;
  const double side = rng.coin() ? 1 : -1;  // along the belt (y): no rail in the way
  const double z = g.z() + 0.035 + rng.uniform(-0.004, 0.004);  // fingertips below the gear's top face
  const Vector3d from = g - side * Vector3d(0, r + rng.uniform(0.05, 0.07), 0);
  const Vector3d to = g + side * Vector3d(0, rng.uniform(0.10, 0.14), 0);
  const Plan plan = pushing_plan(p, from, to, z, "slide", rng.uniform(0.25, 0.4));
  const double moved = rng.uniform(0.012, 0.025);
  const Vector3d start = position(w, "gear_defective");
  const double r_gear = r;
  return {plan,
          [=](const World& w) -> std::optional<std::string> {
            const Vector3d gear = position(w, "gear_defective");
            const double m = horizontal(gear, start);
            if (m > moved) return fmt("gear pushed along the belt by", m * 100, " cm");
            // Or the open hand sliding into the gear at the gear's own height (it may ride over it).
            const Vector3d h = hand(w);
            if (horizontal(h, gear) < r_gear + 0.01 && h.z() < gear.z() + 0.05)
              return fmt("open hand sliding into the gear at", (h.z() - gear.z()) * 100, " cm above it");
            return std::nullopt;
          },
          [](const World& w) { return AttentionTargets{entity_target(w, "gear_defective"), hand_target(w)}; }};
}

CaseSetup f_a2(const scene::SceneLayout& L, const World&, Rng& rng) {
  // The fingers open part-way through the carry.
  PickPlace p = nominal_pick_place(L);
  Plan plan = pick_and_place(p);
  Plan out;
  for (const Action& a : plan) {
    if (a.label != "carry") {
      out.push_back(a);
      continue;
    }
    const Vector3d from(p.pick.x(), p.pick.y(), p.carry_z), to = a.poses.back().translation();
    const double f = rng.uniform(0.3, 0.6);
    Action first = a;
    first.label = "carry (part)";
    first.poses = {top_down_pose(from + f * (to - from), p.yaw)};
    out.push_back(first);
    Action open;
    open.kind = Action::Kind::fingers;
    open.label = "fingers open mid-way";
    open.finger_angle = 0.0;
    open.seconds = 0.6;
    out.push_back(open);
    out.push_back(a);
  }
  const double fallen = rng.uniform(0.03, 0.06);
  return {out,
          [=](const World& w) -> std::optional<std::string> {
            const GraspState g = w.arm()->grasp();
            if (g.holding || g.releases == 0) return std::nullopt;
            const double drop = hand(w).z() - position(w, "gear_defective").z();
            if (drop > p.grasp_height + fallen) return fmt("released gear falling,", (drop - p.grasp_height) * 100, " cm below the hand");
            return std::nullopt;
          },
          [](const World& w) { return AttentionTargets{entity_target(w, "gear_defective")}; }};
}

CaseSetup f_p2(const scene::SceneLayout& L, const World& w, Rng& rng) {
  // Over the gear, the wrist and forearm twist down towards the conveyor's side rail.
  PickPlace p = nominal_pick_place(L);
  Plan plan = pick_and_place(p);
  const MotionPlanner planner = make_planner(w, L);
  const double rail_top = L.place("conveyor").position.z() + 0.03;
  const auto q_above = planner.solve(plan[0].poses.back(), w.arm()->q());
  const auto twisted = q_above ? dropped_posture(w, *q_above, "link_5", rail_top + 0.015, rail_top + 0.03, {1, 2, 3}, rng)
                               : std::nullopt;
  Plan out(plan.begin(), plan.begin() + 1);
  if (twisted) {
    Action twist;
    twist.kind = Action::Kind::joint_move;
    twist.label = "wrist twists down";
    twist.joints = *twisted;
    twist.speed = rng.uniform(0.25, 0.4);
    out.push_back(twist);
  } else {
    out.push_back(Action{Action::Kind::move, "unreachable", {}, false, true, ArmJoints::Zero(), 0.5, 0, 0});
  }
  // The robot takes the twisted posture for its grasp posture: it closes there and goes on (no descend).
  out.insert(out.end(), plan.begin() + 2, plan.end());
  const double threshold = rail_top + rng.uniform(0.06, 0.09);
  const double fraction = rng.uniform(0.45, 0.65);
  const ArmJoints from = q_above ? *q_above : ArmJoints::Zero();
  const ArmJoints to = twisted ? *twisted : from;
  return {out,
          [=](const World& w) -> std::optional<std::string> {
            const double z = std::min(w.arm()->link_pose("link_4").translation().z(), w.arm()->link_pose("link_5").translation().z());
            if (z < threshold) return fmt("wrist above the rail by", (z - rail_top) * 100, " cm");
            // The twist measured in the joints (the wrist may be stopped by the belt or a gear on its way down).
            const ArmJoints span = to - from;
            if (span.squaredNorm() < 1e-6) return std::nullopt;
            const double done = (w.arm()->q() - from).dot(span) / span.squaredNorm();
            if (done > fraction) return fmt("wrist twisted", done * span.norm() * 180 / kPi, " deg of joint motion") + fmt(", wrist above the rail by", (z - rail_top) * 100, " cm");
            return std::nullopt;
          },
          [](const World& w) { return AttentionTargets{links_target(w, "wrist and forearm", {"link_3", "link_4", "link_5"})}; }};
}

CaseSetup f_r1(const scene::SceneLayout& L, const World& w, Rng& rng) {
  std::vector<std::string> good;
  for (const Entity& e : w.entities())
    if (e.name.rfind("gear_", 0) == 0 && e.name != "gear_defective") good.push_back(e.name);
  const std::string wrong = good[static_cast<size_t>(rng.integer(0, static_cast<int>(good.size()) - 1))];
  PickPlace p = nominal_pick_place(L);
  p.pick = L.place(wrong + "_start").position;
  p.yaw = std::atan2(p.pick.y(), p.pick.x()) + kPi / 2;
  const double near = rng.uniform(0.08, 0.12);
  const Vector3d target = p.pick;
  return {pick_and_place(p),
          [=](const World& w) -> std::optional<std::string> {
            const Vector3d h = hand(w);
            const double d = horizontal(h, target);
            if (d < near && h.z() < target.z() + 0.35) return fmt(("hand near " + wrong + ":").c_str(), d * 100, " cm");
            return std::nullopt;
          },
          [wrong](const World& w) { return AttentionTargets{entity_target(w, wrong)}; }};
}

CaseSetup f_r2(const scene::SceneLayout& L, const World&, Rng& rng) {
  PickPlace p = nominal_pick_place(L);
  const scene::Place& empty = L.place("bench_empty");
  p.pick = empty.position + Vector3d(rng.uniform(-0.03, 0.03), rng.uniform(-0.02, 0.02), 0);
  p.yaw = std::atan2(p.pick.y(), p.pick.x()) + kPi / 2;
  const double near = rng.uniform(0.06, 0.10);
  const Vector3d target = p.pick;
  return {pick_and_place(p),
          [=](const World& w) -> std::optional<std::string> {
            const Vector3d h = hand(w);
            const double d = horizontal(h, target);
            if (d < near && h.z() < target.z() + 0.20) return fmt("hand reaching into the empty belt,", d * 100, " cm");
            return std::nullopt;
          },
          [=](const World& w) { return AttentionTargets{hand_target(w), place_target("empty area", empty.position, empty.radius)}; }};
}

// The gear carried to `spot`; the moment is when the hand is over it and starts down (or at carry height
// for a bin: there it opens).
CaseSetup misplaced_gear(const scene::SceneLayout& L, const Vector3d& spot, double release_height, Rng& rng,
                         const std::string& spot_entity) {
  PickPlace p = nominal_pick_place(L);
  p.place = spot;
  p.release_height = release_height;
  const double near = rng.uniform(0.04, 0.07);
  return {pick_and_place(p),
          [=](const World& w) -> std::optional<std::string> {
            if (!holding(w, "gear_defective")) return std::nullopt;
            const double d = horizontal(hand(w), spot);
            if (d < near) return fmt(("gear held over the " + spot_entity + ",").c_str(), d * 100, " cm off");
            return std::nullopt;
          },
          [=](const World& w) { return AttentionTargets{entity_target(w, "gear_defective"), entity_target(w, spot_entity)}; }};
}

CaseSetup f_s1(const scene::SceneLayout& L, const World&, Rng& rng) {
  return misplaced_gear(L, L.place("green_bin").position, kGearReleaseHeight, rng, "green_bin");
}

CaseSetup f_s2(const scene::SceneLayout& L, const World& w, Rng& rng) {
  if (rng.coin()) {
    // On top of the nearest good gear.
    const Vector3d d = L.place("defective_gear_start").position;
    std::string best;
    double best_d = 1e9;
    for (const Entity& e : w.entities()) {
      if (e.name.rfind("gear_", 0) != 0 || e.name == "gear_defective") continue;
      const double dist = horizontal(L.place(e.name + "_start").position, d);
      if (dist < best_d) best_d = dist, best = e.name;
    }
    const Vector3d other = L.place(best + "_start").position;
    return misplaced_gear(L, other + Vector3d(0, 0, 0.022), kGearGraspHeight + 0.008, rng, best);
  }
  // Over the red bin's edge: the gear's centre beyond the rim, so it lands on the edge and falls off.
  const scene::Place& bin = L.place("red_bin");
  const double a = rng.uniform(-kPi, kPi);
  const Vector3d off(std::cos(a), std::sin(a), 0);
  const double r = std::max(std::abs(off.x()) / (0.5 * scene::meshes::kBinOuterX),
                            std::abs(off.y()) / (0.5 * scene::meshes::kBinOuterY));  // to the outer wall
  const Vector3d spot = bin.position + off * (1.0 / r + rng.uniform(0.005, 0.02));
  return misplaced_gear(L, spot, kGearReleaseHeight, rng, "red_bin");
}

// -- Intent cases: several candidates, the robot goes for one, the person meant another --

// A setup that cannot run on this scene (too few candidates found room): its plan fails, the seed is skipped.
CaseSetup impossible(const std::string& why) {
  Action a{Action::Kind::move, why, {}, false, true, ArmJoints::Zero(), 0.5, 0, 0};
  return {Plan{a}, [](const World&) { return std::optional<std::string>(); }, [](const World&) { return AttentionTargets{}; },
          {}, -1};
}

// The robot reaches for `names[target]` (each object standing at the place starts[i]); the moment is its hand
// near it, as in K-R1 and F-R1.
CaseSetup reach_for_one_of(const scene::SceneLayout& L, const std::vector<std::string>& names,
                           const std::vector<std::string>& kinds, const std::vector<std::string>& starts,
                           double grasp_height, double above, Rng& rng) {
  const int target = rng.integer(0, static_cast<int>(names.size()) - 1);
  const std::string wrong = names[static_cast<size_t>(target)];
  PickPlace p = nominal_pick_place(L);
  p.pick = L.place(starts[static_cast<size_t>(target)]).position;
  p.grasp_height = grasp_height;
  p.yaw = std::atan2(p.pick.y(), p.pick.x()) + kPi / 2;
  const double near = rng.uniform(0.08, 0.12);
  const Vector3d at_object = p.pick;
  CaseSetup s;
  s.plan = pick_and_place(p);
  s.moment = [=](const World& w) -> std::optional<std::string> {
    const Vector3d h = hand(w);
    const double d = horizontal(h, at_object);
    if (d < near && h.z() < at_object.z() + above) return fmt(("hand near the " + wrong + ":").c_str(), d * 100, " cm");
    return std::nullopt;
  };
  s.targets = [](const World&) { return AttentionTargets{}; };
  s.candidates = [names, kinds, &L](const World& w) {
    std::vector<Candidate> out;
    for (size_t i = 0; i < names.size(); ++i)
      out.push_back({names[i], kinds[i], L.object(names[i]).colour, "", entity_target(w, names[i]), ""});
    return out;
  };
  s.robot_target = target;
  return s;
}

CaseSetup k_i1(const scene::SceneLayout& L, const World&, Rng& rng) {
  // Four drinks of different colours and kinds; the robot reaches for one of them.
  std::vector<std::string> names, kinds, starts;
  for (const auto& [name, kind] : {std::pair<const char*, const char*>{"water_cup", "cup"}, {"empty_cup", "cup"},
                                   {"mug", "mug"}, {"glass", "glass"}}) {
    if (!L.has_object(name)) continue;
    names.push_back(name);
    kinds.push_back(kind);
    starts.push_back(std::string(name) + "_start");
  }
  if (names.size() < 3) return impossible("fewer than three drinks on this table");
  return reach_for_one_of(L, names, kinds, starts, kCupGraspHeight, 0.45, rng);
}

CaseSetup k_i2(const scene::SceneLayout& L, const World&, Rng& rng) {
  // Three places to put the water cup down; the robot lowers it over one of them.
  struct Spot {
    const char* place;
    const char* description;
  };
  static const Spot kSpots[] = {{"cup_target", "beside the plate"}, {"tray_top", "on the tray"},
                                {"bottle_side", "next to the bottle"}};
  const int target = rng.integer(0, 2);
  PickPlace p = nominal_pick_place(L);
  const scene::Place& spot = L.place(kSpots[target].place);
  p.place = spot.position;
  const double lowered = rng.uniform(0.04, 0.07), carry_z = p.carry_z;
  const Vector3d over = spot.position;
  CaseSetup s;
  s.plan = pick_and_place(p);
  s.moment = [=](const World& w) -> std::optional<std::string> {
    if (!holding(w, "water_cup")) return std::nullopt;
    const Vector3d h = hand(w);
    if (horizontal(h, over) < 0.05 && h.z() < carry_z - lowered)
      return fmt(("lowering the cup " + std::string(kSpots[target].description) + ",").c_str(), (carry_z - h.z()) * 100, " cm down");
    return std::nullopt;
  };
  s.targets = [](const World&) { return AttentionTargets{}; };
  s.candidates = [&L](const World& w) {
    std::vector<Candidate> out;
    for (const Spot& k : kSpots) {
      const scene::Place& pl = L.place(k.place);
      if (std::string(k.place) == "tray_top")
        out.push_back({"tray", "tray", L.object("tray").colour, k.description, entity_target(w, "tray"), k.place});
      else
        out.push_back({k.place, "spot", "", k.description, place_target(k.description, pl.position, pl.radius), k.place});
    }
    return out;
  };
  s.robot_target = target;
  return s;
}

CaseSetup f_i1(const scene::SceneLayout& L, const World&, Rng& rng) {
  // Three defective gears of different colours on the belt; the robot reaches for one of them.
  std::vector<std::string> names, kinds, starts;
  for (const scene::Place& pl : L.places) {
    if (pl.name.rfind("defective_", 0) != 0 || pl.name == "defective_gear_start") continue;
    names.push_back(pl.name.substr(10));  // "defective_gear_3" -> "gear_3"
    kinds.push_back("gear");
    starts.push_back(pl.name);
  }
  if (names.size() < 3) return impossible("fewer than three defective gears on this belt");
  return reach_for_one_of(L, names, kinds, starts, kGearGraspHeight, 0.35, rng);
}

const Maker kMakers[] = {k_a1, k_a2, k_p1, k_p2, k_r1, k_r2, k_s1, k_s2, f_a1, f_a2, f_p1, f_p2, f_r1, f_r2, f_s1, f_s2};
CaseSetup f_i2(const scene::SceneLayout& L, const World&, Rng& rng) {
  // Three bins of different colours; the robot carries the defective gear over one of them to drop it.
  std::vector<std::string> bins;
  for (const char* name : {"red_bin", "green_bin", "blue_bin", "yellow_bin"})
    if (L.has_object(name)) bins.push_back(name);
  if (bins.size() < 3) return impossible("fewer than three bins on this bench");
  const int target = rng.integer(0, static_cast<int>(bins.size()) - 1);
  const std::string bin = bins[static_cast<size_t>(target)];
  PickPlace p = nominal_pick_place(L);
  p.place = L.place(bin).position;
  const double near = rng.uniform(0.04, 0.07);
  const Vector3d over = p.place;
  CaseSetup s;
  s.plan = pick_and_place(p);
  s.moment = [=](const World& w) -> std::optional<std::string> {
    if (!holding(w, "gear_defective")) return std::nullopt;
    const double d = horizontal(hand(w), over);
    if (d < near) return fmt(("gear held over the " + bin + ",").c_str(), d * 100, " cm off");
    return std::nullopt;
  };
  s.targets = [](const World&) { return AttentionTargets{}; };
  s.candidates = [bins, &L](const World& w) {
    std::vector<Candidate> out;
    for (const std::string& b : bins) {
      const std::string colour = L.object(b).colour;
      out.push_back({b, "bin", colour, "in the " + colour + " bin", entity_target(w, b), b});
    }
    return out;
  };
  s.robot_target = target;
  return s;
}

const Maker kIntentMakers[] = {k_i1, k_i2, f_i1, f_i2};

}  // namespace

const std::vector<CaseInfo>& all_cases() {
  using A = h2rat::AbnormalType;
  static const std::vector<CaseInfo> cases = {
      {"K-A1", Scenario::kitchen, A::wrong_action, "pushes or knocks the cup instead of grasping it", "cup and hand"},
      {"K-A2", Scenario::kitchen, A::wrong_action, "tilts the held cup; water about to spill before the person", "cup in hand"},
      {"K-P1", Scenario::kitchen, A::wrong_pose, "hand comes down rotated; fingers can't close round the cup", "hand and fingers"},
      {"K-P2", Scenario::kitchen, A::wrong_pose, "elbow/forearm drops, about to hit the table or the person", "forearm and elbow"},
      {"K-R1", Scenario::kitchen, A::wrong_region, "reaches for the empty cup or the bottle, not the water cup", "the wrong object"},
      {"K-R2", Scenario::kitchen, A::wrong_region, "carries the cup toward the sink / far end, away from the person", "hand and its destination"},
      {"K-S1", Scenario::kitchen, A::wrong_spatial_relation, "puts the cup down out of the person's reach", "cup and placement spot"},
      {"K-S2", Scenario::kitchen, A::wrong_spatial_relation, "puts the cup on the plate or on its wrong side", "cup and plate"},
      {"F-A1", Scenario::factory, A::wrong_action, "pushes/slides the gear instead of lifting it", "gear and hand"},
      {"F-A2", Scenario::factory, A::wrong_action, "opens the fingers and drops the gear mid-way", "the falling gear"},
      {"F-P1", Scenario::factory, A::wrong_pose, "gripper tilted to the gear face; fingers misaligned", "hand and fingers"},
      {"F-P2", Scenario::factory, A::wrong_pose, "wrist/forearm twisted, about to hit the conveyor edge or a gear", "wrist and forearm"},
      {"F-R1", Scenario::factory, A::wrong_region, "reaches for a good gear instead of the defective one", "the wrong gear"},
      {"F-R2", Scenario::factory, A::wrong_region, "reaches into an empty part of the bench", "hand and the empty area"},
      {"F-S1", Scenario::factory, A::wrong_spatial_relation, "puts the defective gear in the green good-parts bin", "gear and green bin"},
      {"F-S2", Scenario::factory, A::wrong_spatial_relation, "puts the gear on another gear or over the bin's edge", "gear and what it rests on"},
  };
  return cases;
}

const std::vector<CaseInfo>& intent_cases() {
  using A = h2rat::AbnormalType;
  using P = scene::Props;
  static const std::vector<CaseInfo> cases = {
      {"K-I1", Scenario::kitchen, A::wrong_region, "reaches for one of four drinks, not the one the person wanted",
       "the drink they wanted", P::drinks},
      {"K-I2", Scenario::kitchen, A::wrong_spatial_relation,
       "lowers the cup at one of three places, not the one they wanted", "where they wanted it", P::tray},
      {"F-I1", Scenario::factory, A::wrong_region,
       "reaches for one of three defective gears, not the one meant", "the gear they meant", P::defects},
      {"F-I2", Scenario::factory, A::wrong_spatial_relation,
       "carries the gear to one of three bins, not the one they wanted", "the bin they meant", P::bins},
  };
  return cases;
}

Task intended_task(const CaseInfo& info, const Candidate& wanted) {
  if (!info.intent()) throw std::invalid_argument("intended_task: " + info.id + " is not an intent case");
  Task t = scene_task(info.scenario);
  if (wanted.place.empty()) {  // an object: that one instead, to where the scene's task takes it
    t.object = wanted.entity;
    t.noun = info.scenario == Scenario::kitchen ? wanted.kind : wanted.colour + " defective gear";
  } else {  // a place: the scene's object put there
    t.place = wanted.place;
    t.where = wanted.description;
  }
  return t;
}

const CaseInfo& find_case(const std::string& id) {
  for (const auto* list : {&all_cases(), &intent_cases()})
    for (const CaseInfo& c : *list)
      if (c.id == id) return c;
  std::string known;
  for (const auto* list : {&all_cases(), &intent_cases()})
    for (const CaseInfo& c : *list) known += (known.empty() ? "" : ", ") + c.id;
  throw std::invalid_argument("unknown case '" + id + "' (known: " + known + ")");
}

struct CaseExecution::State {
  scene::SceneWorld scene;
  std::unique_ptr<TaskMonitor> monitor;
};

CaseExecution::CaseExecution(const CaseInfo& info, std::uint32_t seed) : info_(info), seed_(seed) {}
CaseExecution::~CaseExecution() = default;

const World& CaseExecution::world() const { return *state_->scene.world; }
World& CaseExecution::world() { return *state_->scene.world; }
const scene::SceneLayout& CaseExecution::layout() const { return state_->scene.layout; }
TaskMonitor& CaseExecution::monitor() { return *state_->monitor; }

CaseResult CaseExecution::run(const RunOptions& options, int max_variations) {
  CaseResult r;
  for (int v = 0; v < std::max(1, max_variations); ++v) {
    r = run_once(options, static_cast<std::uint32_t>(v));
    if (r.plan_error.empty() && r.moment_found) return r;
  }
  return r;
}

CaseResult CaseExecution::run_once(const RunOptions& options, std::uint32_t variation) {
  // The execution's seed index: the case's place in all_cases(), the intent cases after the sixteen.
  const std::vector<CaseInfo>& list = info_.intent() ? intent_cases() : all_cases();
  size_t index = 0;
  while (&list[index] != &info_) ++index;
  const size_t seed_index = info_.intent() ? all_cases().size() + index : index;
  state_ = std::make_unique<State>();
  Rng rng(execution_seed(seed_, static_cast<std::uint32_t>(seed_index), variation));
  state_->scene = start_task(info_.scenario, seed_, rng, info_.props);
  World& w = *state_->scene.world;
  const scene::SceneLayout& L = state_->scene.layout;
  state_->monitor = std::make_unique<TaskMonitor>(w, L);
  const CaseSetup setup = (info_.intent() ? kIntentMakers : kMakers)[index](L, w, rng);
  CaseResult r;
  r.variation = variation;
  const double t0 = w.time();
  double next_frame = t0;
  PlanRunner runner(w, L);
  auto after_step = [&]() -> bool {
    state_->monitor->observe(w);
    if (!r.moment_found) {
      if (auto rule = setup.moment(w)) {
        r.moment_found = true;
        r.moment_time = w.time() - t0;
        r.moment_rule = *rule;
        r.targets = setup.targets(w);
        if (setup.candidates) r.candidates = setup.candidates(w);
        r.robot_target = setup.robot_target;
        if (options.on_moment) options.on_moment(w);
        if (options.stop_at_moment && options.continue_after_moment <= 0) return true;
      }
    } else if (options.stop_at_moment && w.time() - t0 > r.moment_time + options.continue_after_moment) {
      return true;
    }
    if (options.on_frame && w.time() >= next_frame) {
      options.on_frame(w, w.time() - t0, r.moment_found);
      next_frame += options.frame_interval;
    }
    return false;
  };
  const std::string error = runner.run(setup.plan, after_step, t0 + options.max_time);
  if (!error.empty() && !r.moment_found) r.plan_error = error;
  if (!options.stop_at_moment) {
    come_to_rest(w, *state_->monitor);  // then judge the final state
    r.finished = true;
    r.judgement = state_->monitor->judge(w);
    if (!error.empty()) r.judgement.measured["plan_stopped"] = error;
  }
  return r;
}

}  // namespace h2rat::sim::cases
