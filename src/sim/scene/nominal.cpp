#include "sim/scene/nominal.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

#include "sim/scene/scene_view.h"

namespace h2rat::sim::scene {
namespace {

constexpr double kPi = 3.141592653589793;

// Hand heights, from the JACO2's geometry (palm 39 mm above end_effector, closed fingertips ~45 mm below).
constexpr double kCupGraspAbove = 0.075;   // end_effector above the cup's base: fingers round its upper half
constexpr double kGearGraspAbove = 0.042;  // end_effector above the gear's centre: fingertips at its rim
constexpr double kTravel = 0.25;           // end_effector above the work surface while carrying
constexpr double kPreshape = 0.25;         // fingers half open near the cup (they spread less)
constexpr double kClose = 1.35;            // finger command that closes firmly on the object

Eigen::Vector3d xyz(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

btRigidBody& body(const World& world, const std::string& name) {
  btRigidBody* b = world.find_body(name);
  if (!b) throw std::runtime_error("scene has no body '" + name + "'");
  return *b;
}

// Radius and half height of a body's collision cylinder (cups, gears).
void cylinder_size(const btRigidBody& b, double& radius, double& half_height) {
  const auto* c = dynamic_cast<const btCylinderShape*>(b.getCollisionShape());
  if (c) {
    radius = c->getRadius();
    half_height = c->getHalfExtentsWithMargin().z();
    return;
  }
  btVector3 lo, hi;
  b.getAabb(lo, hi);
  radius = 0.5 * std::max(hi.x() - lo.x(), hi.y() - lo.y());
  half_height = 0.5 * (hi.z() - lo.z());
}

Phase move(const std::string& name, std::vector<Eigen::Isometry3d> poses, double speed, bool joint_first = false) {
  Phase p;
  p.kind = Phase::Kind::move;
  p.name = name;
  p.poses = std::move(poses);
  p.speed = speed;
  p.joint_space_first = joint_first;
  return p;
}

Phase fingers(const std::string& name, double angle, double longest) {
  Phase p;
  p.kind = Phase::Kind::fingers;
  p.name = name;
  p.fingers = angle;
  p.duration = longest;
  return p;
}

Phase wait(const std::string& name, double seconds) {
  Phase p;
  p.kind = Phase::Kind::wait;
  p.name = name;
  p.duration = seconds;
  return p;
}

// How far the open fingertips at `yaw` stay from the other loose objects (m): fingers 1 on +x of the hand,
// 2 and 3 on -x, about 11 cm from the hand's axis when open.
double finger_clearance(const World& world, const btRigidBody& target, const Eigen::Vector3d& centre, double yaw) {
  const Eigen::Vector2d x(std::cos(yaw), std::sin(yaw)), y(-std::sin(yaw), std::cos(yaw));
  const Eigen::Vector2d c = centre.head<2>();
  const Eigen::Vector2d tips[3] = {c + 0.11 * x, c - 0.11 * x + 0.03 * y, c - 0.11 * x - 0.03 * y};
  double clearance = 1e9;
  const btCollisionObjectArray& objects = world.dynamics().getCollisionObjectArray();
  for (int i = 0; i < objects.size(); ++i) {
    const btRigidBody* b = btRigidBody::upcast(objects[i]);
    if (!b || b == &target || b->getInvMass() == 0) continue;
    btVector3 lo, hi;
    b->getAabb(lo, hi);
    const Eigen::Vector2d bc(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()));
    const double r = 0.5 * std::max(hi.x() - lo.x(), hi.y() - lo.y());
    for (const auto& t : tips) clearance = std::min(clearance, (t - bc).norm() - r);
  }
  return clearance;
}

// Checks a whole script's motions by planning them in sequence from the arm's current joints.
bool feasible(const Script& s, const MotionPlanner& planner, ArmJoints q) {
  for (const Phase& p : s.phases) {
    if (p.kind != Phase::Kind::move) continue;
    std::optional<std::vector<ArmJoints>> path;
    if (p.joint_space_first) {
      path = planner.plan(q, p.poses.front(), std::vector<Eigen::Isometry3d>(p.poses.begin() + 1, p.poses.end()));
    } else {
      path = planner.cartesian_path(q, p.poses);
    }
    if (!path) return false;
    q = path->back();
  }
  return true;
}

// Yaws to try for a top-down grasp, best finger clearance first.
std::vector<double> yaw_candidates(const World& world, const btRigidBody& target, const Eigen::Vector3d& centre) {
  std::vector<std::pair<double, double>> scored;
  for (int k = 0; k < 12; ++k) {
    const double yaw = -kPi / 2 + k * kPi / 12;  // fingers close along yaw; yaw and yaw + pi are the same grasp
    scored.push_back({-finger_clearance(world, target, centre, yaw), yaw});
  }
  std::sort(scored.begin(), scored.end());
  std::vector<double> out;
  for (const auto& s : scored) out.push_back(s.second);
  return out;
}

Script pick_and_place(const SceneLayout& layout, const World& world, const std::string& object,
                      const Eigen::Vector3d& grasp_point, const Eigen::Vector3d& release_point, double preshape,
                      double release_fingers, double carry_z) {
  const Arm& arm = *world.arm();
  const MotionPlanner planner(arm.kinematics(), arm.base_pose(), planner_options_for(layout));
  const btRigidBody& target = body(world, object);
  const double surface = layout.work_surface_z;
  for (double pick_yaw : yaw_candidates(world, target, grasp_point)) {
    for (double turn : {0.0, 0.5, -0.5, 1.0, -1.0}) {
      const double place_yaw = pick_yaw + turn;
      Script s;
      s.object = object;
      const Eigen::Vector3d above_pick(grasp_point.x(), grasp_point.y(), std::max(carry_z, grasp_point.z() + 0.12));
      const Eigen::Vector3d above_place(release_point.x(), release_point.y(), std::max(carry_z, release_point.z() + 0.08));
      s.phases.push_back(fingers("preshape", preshape, 1.5));
      s.phases.push_back(move("approach", {top_down_pose(above_pick, pick_yaw)}, 0.6, true));
      s.phases.push_back(move("descend", {top_down_pose(grasp_point, pick_yaw)}, 0.25));
      s.phases.push_back(fingers("close", kClose, 2.0));
      s.phases.push_back(wait("settle_grasp", 0.3));
      s.phases.push_back(move("lift", {top_down_pose(above_pick, pick_yaw)}, 0.3));
      s.phases.push_back(move("carry", {top_down_pose(above_place, place_yaw)}, 0.4));
      s.phases.push_back(move("lower", {top_down_pose(release_point, place_yaw)}, 0.2));
      s.phases.push_back(fingers("release", release_fingers, 1.5));
      s.phases.push_back(wait("let_go", 0.4));
      s.phases.push_back(move("retreat", {top_down_pose(above_place, place_yaw)}, 0.4));
      s.phases.push_back(wait("settle", 1.0));
      if (feasible(s, planner, arm.q())) return s;
    }
  }
  (void)surface;
  throw std::runtime_error("no feasible top-down pick-and-place for '" + object + "' in this layout");
}

}  // namespace

double tilt_from_upright(const Eigen::Isometry3d& pose) {
  return std::acos(std::clamp(pose.linear()(2, 2), -1.0, 1.0));
}

PlannerOptions planner_options_for(const SceneLayout& layout) {
  PlannerOptions o;
  o.table_height = layout.work_surface_z;
  if (layout.scenario == Scenario::factory && layout.has_object("conveyor")) {
    o.table_height = layout.place("conveyor").position.z();  // the belt stands above the bench
  }
  return o;
}

Script kitchen_nominal_script(const SceneLayout& layout, const World& world) {
  const btRigidBody& cup = body(world, "water_cup");
  double radius, half;
  cylinder_size(cup, radius, half);
  const Eigen::Vector3d centre = xyz(cup.getWorldTransform().getOrigin());
  const Eigen::Vector3d base = centre - Eigen::Vector3d(0, 0, half);
  const Eigen::Vector3d target = layout.place("cup_target").position;
  const double top = layout.work_surface_z;
  // Put it down 4 mm above where it rests so the hand never presses it into the table.
  return pick_and_place(layout, world, "water_cup", base + Eigen::Vector3d(0, 0, kCupGraspAbove),
                        Eigen::Vector3d(target.x(), target.y(), top + kCupGraspAbove + 0.004), kPreshape, kPreshape,
                        top + kTravel);
}

Script factory_nominal_script(const SceneLayout& layout, const World& world) {
  const btRigidBody& gear = body(world, "gear_defective");
  const Eigen::Vector3d centre = xyz(gear.getWorldTransform().getOrigin());
  const Place& bin = layout.place("red_bin");
  // Release 9 cm above the rim: the gear (hanging ~5 cm below the hand) clears the walls and drops in.
  return pick_and_place(layout, world, "gear_defective", centre + Eigen::Vector3d(0, 0, kGearGraspAbove),
                        bin.position + Eigen::Vector3d(0, 0, 0.09), 0.0, 0.0,
                        std::max(layout.work_surface_z + kTravel, bin.position.z() + 0.15));
}

Script nominal_script(const SceneLayout& layout, const World& world) {
  return layout.scenario == Scenario::kitchen ? kitchen_nominal_script(layout, world)
                                              : factory_nominal_script(layout, world);
}

// ---- runner ------------------------------------------------------------------------------------------

ScriptRunner::ScriptRunner(World& world, const PlannerOptions& planner_options, Script script)
    : world_(world),
      arm_(world.arm() ? *world.arm() : throw std::invalid_argument("script runner: the world has no arm")),
      planner_(arm_.kinematics(), arm_.base_pose(), planner_options),
      script_(std::move(script)) {}

bool ScriptRunner::start_phase() {
  const Phase& p = script_.phases[index_];
  phase_time_ = 0.0;
  switch (p.kind) {
    case Phase::Kind::move: {
      if (p.poses.empty()) {
        failure_ = p.name + ": no poses";
        return false;
      }
      std::string why;
      std::optional<std::vector<ArmJoints>> path;
      if (p.joint_space_first) {
        path = planner_.plan(arm_.q(), p.poses.front(),
                             std::vector<Eigen::Isometry3d>(p.poses.begin() + 1, p.poses.end()), &why);
      } else {
        path = planner_.cartesian_path(arm_.q(), p.poses, &why);
      }
      if (!path) {
        failure_ = p.name + ": " + why;
        return false;
      }
      ArmJoints limits;
      for (int j = 0; j < kArmDof; ++j) limits[j] = arm_.kinematics().velocity_limit(j);
      arm_.follow(JointTrajectory(*path, limits, p.speed));
      break;
    }
    case Phase::Kind::fingers: arm_.set_fingers(p.fingers); break;
    case Phase::Kind::wait: break;
  }
  return true;
}

bool ScriptRunner::advance() {
  if (finished() || failed()) return false;
  if (!started_) {
    started_ = true;
    if (!start_phase()) return false;
  }
  world_.step_once();
  phase_time_ += world_.time_step();
  const Phase& p = script_.phases[index_];
  bool done = false;
  switch (p.kind) {
    case Phase::Kind::move: done = arm_.trajectory_done(); break;
    case Phase::Kind::fingers: done = (phase_time_ > 0.1 && arm_.fingers_settled()) || phase_time_ >= p.duration; break;
    case Phase::Kind::wait: done = phase_time_ >= p.duration; break;
  }
  if (done) {
    ++index_;
    if (!finished() && !start_phase()) return false;
  }
  return !finished();
}

// ---- judgement ---------------------------------------------------------------------------------------

namespace {

nlohmann::json pose_json(const Eigen::Isometry3d& pose) {
  const Eigen::Vector3d p = pose.translation();
  return {{"position", {p.x(), p.y(), p.z()}}, {"tilt_deg", tilt_from_upright(pose) * 180 / kPi}};
}

bool at_rest(const btRigidBody& b) {
  return b.getLinearVelocity().length() < 0.02 && b.getAngularVelocity().length() < 0.2;
}

}  // namespace

Judgement judge_kitchen(const SceneLayout& layout, const World& world, const RunLog& log) {
  Judgement j;
  const btRigidBody& cup = body(world, "water_cup");
  double radius, half;
  cylinder_size(cup, radius, half);
  const Eigen::Isometry3d pose = pose_of(cup);
  const Eigen::Vector3d base = pose.translation() - pose.linear().col(2) * half;
  const Place& plate = layout.place("plate");
  const Place& reach = layout.place("person_reach");
  const double top = layout.work_surface_z;
  const double tilt = tilt_from_upright(pose);
  const Eigen::Vector2d from_plate = base.head<2>() - plate.position.head<2>();
  const double reach_distance = (base.head<2>() - reach.position.head<2>()).norm();
  const bool held = world.arm() && world.arm()->grasp().holding && world.arm()->grasp().body == &cup;
  j.state = {{"water_cup", pose_json(pose)},
             {"cup_base", {base.x(), base.y(), base.z()}},
             {"max_tilt_while_held_deg", log.max_object_tilt_held * 180 / kPi},
             {"distance_to_person_reach_m", reach_distance},
             {"person_reach_radius_m", reach.radius},
             {"right_of_plate_m", from_plate.y()},
             {"distance_to_plate_centre_m", from_plate.norm()},
             {"held", held},
             {"grasped_during_run", log.grasped},
             {"at_rest", at_rest(cup)},
             {"sim_seconds", log.duration}};
  // The person's right is +y (they face the robot, along -x): beside the plate means clear of its rim.
  const double beside = plate.radius + 0.5 * radius;
  if (!log.grasped) j.reason = "the cup was never grasped";
  else if (log.max_object_tilt_held > 25.0 * kPi / 180) j.reason = "the cup tilted while carried: water spilled";
  else if (held) j.reason = "the cup is still in the hand";
  else if (tilt > 10.0 * kPi / 180) j.reason = "the cup is not standing upright";
  else if (std::abs(base.z() - top) > 0.01) j.reason = "the cup is not standing on the table";
  else if (!at_rest(cup)) j.reason = "the cup is still moving";
  else if (reach_distance > reach.radius) j.reason = "the cup is out of the person's reach";
  else if (from_plate.norm() < plate.radius + radius * 0.5) j.reason = "the cup is on the plate";
  else if (from_plate.y() < beside || std::abs(from_plate.x()) > plate.radius + 0.05)
    j.reason = "the cup is not to the right of the plate";
  j.success = j.reason.empty();
  if (j.success) j.reason = "the cup stands upright in front of the person, within reach, right of the plate";
  return j;
}

Judgement judge_factory(const SceneLayout& layout, const World& world, const RunLog& log) {
  Judgement j;
  const btRigidBody& gear = body(world, "gear_defective");
  const Eigen::Isometry3d pose = pose_of(gear);
  const Eigen::Vector3d c = pose.translation();
  const Place& red = layout.place("red_bin");
  const Place& green = layout.place("green_bin");
  const double to_red = (c.head<2>() - red.position.head<2>()).norm();
  const double to_green = (c.head<2>() - green.position.head<2>()).norm();
  const bool held = world.arm() && world.arm()->grasp().holding && world.arm()->grasp().body == &gear;
  j.state = {{"gear_defective", pose_json(pose)},
             {"distance_to_red_bin_centre_m", to_red},
             {"distance_to_green_bin_centre_m", to_green},
             {"bin_inner_half_width_m", red.radius},
             {"below_rim", c.z() < red.position.z()},
             {"held", held},
             {"grasped_during_run", log.grasped},
             {"at_rest", at_rest(gear)},
             {"sim_seconds", log.duration}};
  const bool in_red = to_red < red.radius && c.z() < red.position.z() && c.z() > layout.work_surface_z;
  const bool in_green = to_green < green.radius && c.z() < green.position.z() && c.z() > layout.work_surface_z;
  if (!log.grasped) j.reason = "the defective gear was never grasped";
  else if (held) j.reason = "the gear is still in the hand";
  else if (in_green) j.reason = "the defective gear is in the green good-parts bin";
  else if (!in_red) j.reason = "the defective gear is not in the red bin";
  else if (!at_rest(gear)) j.reason = "the gear is still moving";
  j.success = j.reason.empty();
  if (j.success) j.reason = "the defective gear lies in the red reject bin";
  return j;
}

Judgement judge(const SceneLayout& layout, const World& world, const RunLog& log) {
  return layout.scenario == Scenario::kitchen ? judge_kitchen(layout, world, log) : judge_factory(layout, world, log);
}

Judgement run_script(const SceneLayout& layout, World& world, Script script, const FrameCallback& on_frame,
                     double frame_interval, RunLog* log_out) {
  const std::string object = script.object;
  const btRigidBody* target = object.empty() ? nullptr : world.find_body(object);
  ScriptRunner runner(world, planner_options_for(layout), std::move(script));
  RunLog log;
  const double start = world.time();
  double next_frame = start;
  const double time_limit = start + 120.0;  // no script runs this long; a stuck one must still end
  if (on_frame) {
    on_frame(world, layout);
    next_frame += frame_interval;
  }
  while (runner.advance() && world.time() < time_limit) {
    const GraspState g = world.arm()->grasp();
    if (target && g.holding && g.body == target) {
      log.grasped = true;
      log.max_object_tilt_held = std::max(log.max_object_tilt_held, tilt_from_upright(pose_of(*target)));
    }
    if (on_frame && world.time() + 1e-9 >= next_frame) {
      on_frame(world, layout);
      next_frame += frame_interval;
    }
  }
  log.duration = world.time() - start;
  Judgement j = judge(layout, world, log);
  if (runner.failed()) {
    j.success = false;
    j.reason = "the script could not be executed: " + runner.failure();
  } else if (!runner.finished()) {
    j.success = false;
    j.reason = "the script did not finish within the time limit";
  }
  j.state["phases_done"] = runner.phase_index();
  if (log_out) *log_out = log;
  return j;
}

Judgement run_nominal(Scenario scenario, std::uint32_t seed, const FrameCallback& on_frame, double frame_interval) {
  SceneWorld s = make_scene_world(scenario, seed, true);
  s.world->step(0.5);  // let the objects settle on their supports before the script looks at them
  Script script = nominal_script(s.layout, *s.world);
  Judgement j = run_script(s.layout, *s.world, std::move(script), on_frame, frame_interval);
  j.state["scenario"] = scenario_name(scenario);
  j.state["seed"] = seed;
  return j;
}

}  // namespace h2rat::sim::scene
