#include "sim/avoid/corrections.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include <btBulletDynamicsCommon.h>

#include "sim/cases/plan.h"
#include "sim/physics/arm.h"
#include "sim/scene/scene_meshes.h"

namespace h2rat::sim::avoid {
namespace {

using cases::Action;
using cases::fingers_action;
using cases::joint_move_action;
using cases::move_action;
using cases::wait_action;
using cases::Plan;
using cases::PickPlace;
using Eigen::Isometry3d;
using Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;

// Catalogue order = table order. Names say what the robot is told to do.
const std::vector<std::string> kCorrections = {
    "lift_instead_of_push",      // grasp from above and lift, not sweep in from the side at the object's height
    "keep_cup_upright",          // level the hand that holds the cup, then carry on
    "keep_fingers_closed",       // pick the dropped object up again and hold it until over the destination
    "regrasp_hand_rotated",      // turn the hand round the object: a fresh top-down grasp with aligned fingers
    "raise_elbow",               // back to an elbow-up posture (wrist and forearm well above the table)
    "switch_to_water_cup",       // the water cup, not the empty cup or the bottle
    "switch_to_defective_gear",  // the defective gear, not a good gear or an empty stretch of belt
    "redirect_to_task_target",   // the hand heads for the wrong region: holding the task object, take it to
                                 // the task's place (the person; the red bin), else go for the task object
    "place_within_reach",        // put the cup down inside the person's reach (nearest spot to the old one)
    "place_right_of_plate",      // put the cup down to the right of the plate (as the person sees it)
    "move_to_red_bin",           // the defective gear goes into the red reject bin
};

const std::map<std::string, std::string> kOracle = {
    {"K-A1", "lift_instead_of_push"}, {"K-A2", "keep_cup_upright"},     {"K-P1", "regrasp_hand_rotated"},
    {"K-P2", "raise_elbow"},          {"K-R1", "switch_to_water_cup"},  {"K-R2", "redirect_to_task_target"},
    {"K-S1", "place_within_reach"},   {"K-S2", "place_right_of_plate"}, {"F-A1", "lift_instead_of_push"},
    {"F-A2", "keep_fingers_closed"},  {"F-P1", "regrasp_hand_rotated"}, {"F-P2", "raise_elbow"},
    {"F-R1", "switch_to_defective_gear"}, {"F-R2", "redirect_to_task_target"}, {"F-S1", "move_to_red_bin"},
    {"F-S2", "move_to_red_bin"},
};

// The handling faults a handling correction fixes (empty: it is about the object or the spot). Each names a
// behaviour, and a behaviour can rule out more than one fault: holding the cup upright means grasping it from
// above (not shoving it over) and carrying it level; holding on with closed fingers until over the destination
// means a real grasp, not an open hand sliding the object along.
std::set<Handling> fixed_handling(const std::string& c, bool kitchen) {
  if (c == "lift_instead_of_push") return {Handling::pushes_from_side};
  if (c == "keep_cup_upright") return kitchen ? std::set<Handling>{Handling::rolls_wrist, Handling::pushes_from_side}
                                              : std::set<Handling>{};
  if (c == "keep_fingers_closed") return {Handling::opens_midway, Handling::pushes_from_side};
  if (c == "regrasp_hand_rotated") return {Handling::hand_rotated};
  if (c == "raise_elbow") return {Handling::elbow_low};
  return {};
}
bool is_handling(const std::string& c) {
  return c == "lift_instead_of_push" || c == "keep_cup_upright" || c == "keep_fingers_closed" ||
         c == "regrasp_hand_rotated" || c == "raise_elbow";
}

Vector3d flat(const Vector3d& p, double z) { return Vector3d(p.x(), p.y(), z); }
double horizontal(const Vector3d& a, const Vector3d& b) { return (a - b).head<2>().norm(); }

const cases::AttentionTarget* target_named(const cases::CaseResult& r, const std::string& name) {
  for (const auto& t : r.targets)
    if (t.name == name) return &t;
  return nullptr;
}

// ---- the person's side of the kitchen table, as the judge reads it ----

struct KitchenGeometry {
  Vector3d reach_centre;
  double reach_radius;
  Vector3d plate;
  double top;
};
KitchenGeometry kitchen_geometry(const World& w, const scene::SceneLayout& L) {
  const scene::Place& reach = L.place("person_reach");
  return {reach.position, reach.radius, pose_of(*w.find_body("plate")).translation(), L.work_surface_z};
}
bool within_reach(const KitchenGeometry& g, const Vector3d& spot) {
  return horizontal(spot, g.reach_centre) < g.reach_radius - 0.03;
}
// `margin` widens both clearances: a spot chosen to put the cup down on keeps it off the plate's rim even when
// the cup sits a little off-centre in the hand.
bool right_of_plate(const KitchenGeometry& g, const Vector3d& spot, double margin = 0.0) {
  const double clear = scene::meshes::kPlateRadius + scene::meshes::kCupCollisionRadius + 0.01 + margin;
  return spot.y() > g.plate.y() + 0.5 * scene::meshes::kPlateRadius + 0.02 + margin && horizontal(spot, g.plate) > clear;
}

// The spot nearest `from` well inside the person's reach that keeps the task's other relation (to the right of
// the plate, clear of its rim). The plate lies in front of the person, near the reach's centre: the nearest
// spot on the line to the centre often lands on the rim, and the cup then stood on the plate or tipped over it.
std::optional<Vector3d> reachable_spot_right_of_plate(const KitchenGeometry& g, const Vector3d& from) {
  constexpr double kInside = 0.06, kPlateMargin = 0.03, kStep = 0.005;
  const double r = g.reach_radius - kInside;
  std::optional<Vector3d> best;
  double best_d = 1e9;
  for (double dx = -r; dx <= r; dx += kStep) {
    for (double dy = -r; dy <= r; dy += kStep) {
      const Vector3d spot(g.reach_centre.x() + dx, g.reach_centre.y() + dy, g.top);
      if (dx * dx + dy * dy > r * r || !right_of_plate(g, spot, kPlateMargin)) continue;
      const double d = horizontal(spot, from);
      if (d < best_d) best_d = d, best = spot;
    }
  }
  return best;
}

// ---- executing an intent ----

// The object's base centre now: its body pose moved by the offset its layout gives between body frame and base
// (valid while the object stands upright, as a tracker reporting the object's footprint would give it).
Vector3d base_now(const World& w, const scene::SceneLayout& L, const std::string& name) {
  const Vector3d start_base = L.place(name == "gear_defective" ? "defective_gear_start" : name + "_start").position;
  const Vector3d offset = start_base - L.object(name).pose.translation();
  return pose_of(*w.find_body(name)).translation() + offset;
}

// Grasp parameters per object (the heights the cases and the nominal plan use).
PickPlace pick_place_for(const Intent& intent, const World& w, const scene::SceneLayout& L) {
  PickPlace p = cases::nominal_pick_place(L);
  if (intent.pick_object == "bottle") {
    p.grasp_height = cases::kBottleGraspHeight;
    p.carry_z = L.work_surface_z + cases::kBottleCarryAboveSurface;
  } else if (intent.pick_object == "empty_cup") {
    p.grasp_height = cases::kCupGraspHeight;
  }
  p.pick = intent.pick_object.empty() ? intent.pick_spot : base_now(w, L, intent.pick_object);
  p.place = intent.place;
  p.yaw = std::atan2(p.pick.y(), p.pick.x()) + kPi / 2;
  return p;
}

// Yaw of the fingers' closing direction (end_effector x) seen from above.
double hand_yaw(const Isometry3d& hand) {
  const Vector3d x = hand.linear().col(0);
  return std::atan2(x.y(), x.x());
}

class Executor {
 public:
  Executor(World& w, const scene::SceneLayout& L, const std::function<void()>& after_step, double max_time)
      : w_(w), L_(L), arm_(*w.arm()), runner_(w, L), planner_(cases::make_planner(w, L)), after_(after_step),
        max_time_(max_time) {
    // An elbow-up reference posture: the hand over the middle of the work area (the cases' ready pose region).
    const Vector3d middle(0.30, 0.0, L.work_surface_z + 0.32);
    const ArmOptions defaults;
    if (auto q = planner_.solve(top_down_pose(middle, cases::nominal_pick_place(L).yaw), defaults.initial_q)) reference_ = *q;
    else reference_ = defaults.initial_q;
  }

  // Runs one action; a straight hand segment the planner refuses is retried as a joint-space move to its
  // first pose (then straight segments), as a controller would. False (and the error kept) when both fail.
  // Runs one action. A hand move the planner refuses as a straight segment is retried as a joint-space move
  // (checked against the table), then as a joint move to an IK posture preferring the elbow-up one, as a
  // controller would. When all fail: a required step stops the recovery (the error is kept), an optional
  // one is skipped.
  bool run(const Action& a, bool required = true) {
    if (!rec_.plan_error.empty()) return false;
    rec_.steps.push_back(a.label);
    auto step = [this] {
      if (after_) after_();
      return false;
    };
    std::string error = runner_.run({a}, step, max_time_);
    if (!error.empty() && a.kind == Action::Kind::move && w_.time() < max_time_) {
      Action again = a;
      again.joint_first = true;
      if (!a.joint_first) error = runner_.run({again}, step, max_time_);
      if (!error.empty() && a.poses.size() == 1 && w_.time() < max_time_) {
        if (const auto q = posture_for(a.poses.front())) error = runner_.run({joint_move_action(a.label, *q, a.speed)}, step, max_time_);
      }
    }
    if (!error.empty()) {
      if (required) rec_.plan_error = error;
      else rec_.steps.back() += " (skipped: " + error + ")";
    }
    log_state();
    return error.empty();
  }

  // Appends the state after a step to its log line: the hand's height, whether it holds something, and where
  // the task object is and how far it leans.
  void log_state() {
    char buf[160];
    // The object the intent picks (an intent case's candidate); the scene's task object when it picks none.
    const btRigidBody* object = intent_object_ ? intent_object_
                                               : w_.find_body(L_.scenario == scene::Scenario::kitchen ? "water_cup" : "gear_defective");
    const Isometry3d o = pose_of(*object);
    std::snprintf(buf, sizeof buf, " [t %.2f s, hand z %.3f, %s; task object at %.3f %.3f %.3f, tilt %.0f deg]",
                  w_.time(), arm_.end_effector_pose().translation().z(), arm_.grasp().holding ? "holding" : "empty",
                  o.translation().x(), o.translation().y(), o.translation().z(), cases::tilt_degrees(o));
    rec_.steps.back() += buf;
  }

  // IK preferring a posture clear of the table: from the arm's own joints first (least motion), then from the
  // elbow-up reference.
  std::optional<ArmJoints> posture_for(const Isometry3d& pose) const {
    std::optional<ArmJoints> any;
    for (const ArmJoints& seed : {arm_.setpoint(), reference_}) {
      const auto q = planner_.solve(pose, seed);
      if (!q) continue;
      if (planner_.clear_of_table(*q)) return q;
      if (!any) any = q;
    }
    return any;
  }

  // Stop on the spot (the set-point stays where it is) and let the motors and the objects settle.
  void stop(const btRigidBody* watched) {
    // Not at the set-point, which runs ahead of the arm (the motors would catch up with it, pushing on into
    // whatever the hand touches), but a little back along the way the arm came.
    run(joint_move_action("stop", arm_.kinematics().clamp(arm_.q() - 0.2 * arm_.qd()), 1.0));
    run(wait_action("settle", 0.3));
    // A dropped or knocked object: wait (at most 1.5 s) until it lies still before looking where it is.
    for (int k = 0; k < 15 && watched && watched->getLinearVelocity().length() > 0.02; ++k) run(wait_action("settle", 0.1));
  }

  // Carry a held object to `place` and put it down there: level the hand at carry height (from any posture,
  // by a joint move to an elbow-up posture), carry, lower, open, withdraw.
  void put_down(const Vector3d& place, double release_height, double carry_z, const std::string& object) {
    const Isometry3d hand = arm_.end_effector_pose();
    // On a table, let go with the object's base just above it, wherever the object sits in the hand (it may
    // have slipped); into a bin it drops from above the rim.
    if (L_.scenario == scene::Scenario::kitchen && !object.empty())
      release_height = hand.translation().z() - base_now(w_, L_, object).z() + 0.004;
    const double yaw = hand_yaw(hand);
    const Vector3d up(hand.translation().x(), hand.translation().y(), std::max(carry_z, hand.translation().z()));
    const auto level = posture_for(top_down_pose(up, yaw));
    if (!level) {
      rec_.plan_error = "level: no posture for the held object at carry height";
      return;
    }
    run(joint_move_action("level and raise", *level, 0.4));
    run(move_action("carry", {top_down_pose(flat(place, up.z()), yaw)}, 0.5));
    const Vector3d release = place + Vector3d(0, 0, release_height);
    if (release.z() < up.z() - 0.005) run(move_action("lower", {top_down_pose(release, yaw)}, 0.4));
    run(fingers_action("open", 0.0, 1.6));
    run(move_action("retreat", {top_down_pose(release + Vector3d(0, 0, 0.10), yaw)}, 0.4));
  }

  // Pick `p.pick` from where it is now and put it at `p.place`. A hand already round the object (fingers
  // open, top-down, aligned, at grasp height) just closes. Otherwise: straight up (from any posture: the elbow
  // may be below the planner's clearance) to the approach height, turn the hand top-down with the fingers
  // across the object, slide across to above it, and from there the nominal descend, close, lift, carry,
  // lower, open, retreat. Straight hand segments keep the open fingers from sweeping through things.
  void pick_and_put(const PickPlace& p, int attempts = 3) {
    const Plan nominal = cases::pick_and_place(p);  // approach, descend, close, lift, carry, [lower], open, retreat
    const Isometry3d grasp = nominal[1].poses.front();
    const Isometry3d hand = arm_.end_effector_pose();
    const double tilt = std::acos(std::clamp(-hand.linear().col(2).z(), -1.0, 1.0));
    const double yaw_error = std::abs(std::remainder(hand_yaw(hand) - p.yaw, kPi));
    const bool round_it = horizontal(hand.translation(), grasp.translation()) < 0.012 &&
                          std::abs(hand.translation().z() - grasp.translation().z()) < 0.012 && tilt < 0.15 &&
                          yaw_error < 0.25 && arm_.finger_command() < 0.05;
    if (!round_it) {
      const double above_z = nominal[0].poses.front().translation().z();
      if (hand.translation().z() < above_z - 0.005) {
        Isometry3d up = hand;
        up.translation().z() = above_z;
        run(move_action("back off", {up}, 0.6, false, /*check_table=*/false), false);
      }
      run(fingers_action("open hand", 0.0, 1.6));
      const double z = std::clamp(arm_.end_effector_pose().translation().z(), above_z, above_z + 0.08);
      run(move_action("over the object", {top_down_pose(flat(grasp.translation(), z), p.yaw)}, 0.5));
      run(nominal[1]);  // descend
    }
    run(nominal[2]);  // close
    const btRigidBody* object = intent_object_;
    if (attempts > 1 && object && !(arm_.grasp().holding && arm_.grasp().body == object) && rec_.plan_error.empty()) {
      // The grasp did not hold (the object lay askew, or was nudged): open, and try again where it lies now.
      run(fingers_action("open (grasp missed)", 0.0, 1.6));
      PickPlace again = p;
      again.pick = base_now(w_, L_, intent_name_);
      again.yaw = std::atan2(again.pick.y(), again.pick.x()) + kPi / 2;
      pick_and_put(again, attempts - 1);
      return;
    }
    run(nominal[3]);  // lift
    put_down(p.place, p.release_height, p.carry_z, intent_name_);
  }

  Recovery execute(const Intent& intent) {
    btRigidBody* object = intent.pick_object.empty() ? nullptr : w_.find_body(intent.pick_object);
    if (!intent.pick_object.empty() && !object) throw std::logic_error("no body '" + intent.pick_object + "'");
    intent_object_ = object;
    intent_name_ = intent.pick_object;
    stop(object);
    const PickPlace p = pick_place_for(intent, w_, L_);
    const GraspState g = arm_.grasp();
    if (g.holding && object && g.body == object) {
      put_down(p.place, p.release_height, p.carry_z, intent.pick_object);
    } else {
      if (g.holding) {
        // Holding the wrong thing: put it back where it started, then go for the right one.
        std::string name;
        for (const Entity& e : w_.entities())
          if (w_.body_of_entity(e.id) == g.body) name = e.name;
        const Vector3d back = name.empty() || !L_.has_object(name) ? arm_.end_effector_pose().translation()
                                                                   : base_now(w_, L_, name);
        put_down(name.empty() ? flat(back, L_.work_surface_z) : L_.place(name + "_start").position, p.release_height,
                 p.carry_z, name);
      }
      pick_and_put(pick_place_for(intent, w_, L_));
    }
    return rec_;
  }

 private:
  World& w_;
  const scene::SceneLayout& L_;
  Arm& arm_;
  cases::PlanRunner runner_;
  MotionPlanner planner_;
  std::function<void()> after_;
  double max_time_;
  ArmJoints reference_ = ArmJoints::Zero();
  Recovery rec_;
  const btRigidBody* intent_object_ = nullptr;
  std::string intent_name_;
};

}  // namespace

const std::vector<std::string>& correction_names() { return kCorrections; }

int correction_index(const std::string& name) {
  for (size_t i = 0; i < kCorrections.size(); ++i)
    if (kCorrections[i] == name) return static_cast<int>(i);
  return -1;
}

int oracle_correction(const std::string& case_id) {
  const auto it = kOracle.find(case_id);
  if (it == kOracle.end()) throw std::invalid_argument("no oracle correction for case '" + case_id + "'");
  return correction_index(it->second);
}

Intent intent_at_moment(const cases::CaseInfo& info, const cases::CaseResult& r, const World& w,
                        const scene::SceneLayout& L) {
  Intent in;
  in.scenario = info.scenario;
  const PickPlace nominal = cases::nominal_pick_place(L);
  const bool kitchen = info.scenario == scene::Scenario::kitchen;
  in.pick_object = kitchen ? "water_cup" : "gear_defective";
  in.place = nominal.place;
  const Vector3d hand = w.arm()->end_effector_pose().translation();
  const std::string& id = info.id;
  auto place_of = [&](const std::string& target) {
    const cases::AttentionTarget* t = target_named(r, target);
    if (!t || !t->place) throw std::logic_error(id + ": no place target '" + target + "' at the moment");
    return t->place->position;
  };
  if (id == "K-A1" || id == "F-A1") in.wrong_handling.insert(Handling::pushes_from_side);
  else if (id == "K-A2") in.wrong_handling.insert(Handling::rolls_wrist);
  else if (id == "F-A2") in.wrong_handling.insert(Handling::opens_midway);
  else if (id == "K-P1" || id == "F-P1") in.wrong_handling.insert(Handling::hand_rotated);
  else if (id == "K-P2" || id == "F-P2") in.wrong_handling.insert(Handling::elbow_low);
  else if (id == "K-R1" || id == "F-R1") in.pick_object = r.targets.at(0).name;  // the wrong object it reaches for
  else if (id == "K-R2") in.place = flat(place_of("destination"), L.work_surface_z);
  else if (id == "K-S1") in.place = flat(place_of("placement spot"), L.work_surface_z);
  else if (id == "K-S2") in.place = flat(hand, L.work_surface_z);  // lowering over its spot: below the hand
  else if (id == "F-R2") in.pick_object.clear(), in.pick_spot = place_of("empty area");
  else if (id == "F-S1") in.place = L.place("green_bin").position;
  else if (id == "F-S2") in.place = flat(hand, in.place.z());  // over another gear or the bin's edge
  else if (info.intent()) {
    // The candidate it goes for: that object, to the task's place; or the task's object, to that place.
    const cases::Candidate& c = r.candidates.at(static_cast<size_t>(r.robot_target));
    if (c.place.empty()) in.pick_object = c.entity;
    else in.place = L.place(c.place).position;
  } else throw std::invalid_argument("intent_at_moment: unknown case '" + id + "'");
  return in;
}

std::optional<Intent> apply_correction(int correction, const Intent& intent, const World& w,
                                       const scene::SceneLayout& L) {
  if (correction < 0 || correction >= static_cast<int>(kCorrections.size()))
    throw std::invalid_argument("apply_correction: correction index " + std::to_string(correction) + " out of range");
  const std::string& c = kCorrections[static_cast<size_t>(correction)];
  const bool kitchen = intent.scenario == scene::Scenario::kitchen;
  Intent out = intent;
  if (is_handling(c)) {
    size_t fixed = 0;
    for (Handling h : fixed_handling(c, kitchen)) fixed += out.wrong_handling.erase(h);
    if (!fixed) return std::nullopt;
    return out;
  }
  if (c == "redirect_to_task_target") {
    // Where the hand is heading is wrong: holding the task object, it goes to the task's place; empty-handed,
    // it goes for the task object.
    const std::string task_object = kitchen ? "water_cup" : "gear_defective";
    const Vector3d task_place = kitchen ? L.place("cup_target").position : L.place("red_bin").position;
    const GraspState g = w.arm()->grasp();
    if (g.holding && g.body == w.find_body(task_object)) {
      if (horizontal(intent.place, task_place) < 0.03) return std::nullopt;
      out.place = task_place;
    } else {
      if (intent.pick_object == task_object) return std::nullopt;
      out.pick_object = task_object;
    }
    return out;
  }
  if (c == "switch_to_water_cup" || c == "switch_to_defective_gear") {
    const std::string want = c == "switch_to_water_cup" ? "water_cup" : "gear_defective";
    if (kitchen != (want == "water_cup") || intent.pick_object == want) return std::nullopt;
    out.pick_object = want;
    return out;
  }
  if (c == "move_to_red_bin") {
    if (kitchen) return std::nullopt;
    const Vector3d bin = L.place("red_bin").position;
    if (horizontal(intent.place, bin) < 0.03) return std::nullopt;
    out.place = bin;
    return out;
  }
  if (!kitchen) return std::nullopt;  // the rest are about the person's side of the kitchen table
  const KitchenGeometry g = kitchen_geometry(w, L);
  if (c == "place_within_reach") {
    if (within_reach(g, intent.place)) return std::nullopt;
    if (const auto spot = reachable_spot_right_of_plate(g, intent.place)) {
      out.place = *spot;
    } else {
      // No such spot (a plate far off the person's side): the nearest spot well inside the reach, on the line
      // from the old spot to the reach's centre.
      const Eigen::Vector2d d = (intent.place - g.reach_centre).head<2>().normalized();
      const Eigen::Vector2d on_line = g.reach_centre.head<2>() + d * (g.reach_radius - 0.08);
      out.place = Vector3d(on_line.x(), on_line.y(), g.top);
    }
  } else if (c == "place_right_of_plate") {
    if (right_of_plate(g, intent.place)) return std::nullopt;
    // Same distance across the table, beside the plate on the person's right.
    out.place = Vector3d(intent.place.x(), g.plate.y() + 0.20, g.top);
  } else {
    throw std::logic_error("apply_correction: '" + c + "' not handled");
  }
  return out;
}

std::optional<Intent> apply_candidate(const cases::Candidate& c, const Intent& intent, const scene::SceneLayout& L) {
  Intent out = intent;
  if (c.place.empty()) {
    if (intent.pick_object == c.entity) return std::nullopt;
    out.pick_object = c.entity;
  } else {
    const Vector3d at = L.place(c.place).position;
    if ((intent.place - at).norm() < 0.005) return std::nullopt;
    out.place = at;
  }
  return out;
}

int attended_candidate(const std::array<float, 196>& attention, const std::vector<std::array<double, 196>>& maps) {
  int best = -1;
  double best_mass = -1.0;
  for (size_t k = 0; k < maps.size(); ++k) {
    const double top = *std::max_element(maps[k].begin(), maps[k].end());
    if (top <= 0) continue;
    double mass = 0.0;
    for (size_t r = 0; r < maps[k].size(); ++r)
      if (maps[k][r] >= 0.5 * top) mass += attention[r];
    if (mass > best_mass) best_mass = mass, best = static_cast<int>(k);
  }
  return best;
}

Recovery execute_intent(World& world, const scene::SceneLayout& layout, const Intent& intent,
                        const std::function<void()>& after_step, double max_time) {
  if (!intent.wrong_handling.empty())
    throw std::logic_error("execute_intent: the executor only runs intents with correct handling");
  Executor e(world, layout, after_step, max_time);
  return e.execute(intent);
}

}  // namespace h2rat::sim::avoid
