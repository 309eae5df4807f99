// The sixteen abnormal executions: the catalogue (fixed ids, types, attention targets), and running one case
// on one scene seed to its reminder moment (the first physical state where a person would speak) or on to the
// end (to judge that, left alone, it fails its task).
//
// Every case starts as the nominal run does (nominal.h) and runs the nominal pick-and-place plan (plan.h) with
// one perturbation drawn from the seed (how far off, when it starts, which wrong object); everything after
// set-up is physics (World::step).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "h2rat/h2rat.h"
#include "sim/cases/constants.h"
#include "sim/cases/judge.h"
#include "sim/scene/scene.h"

namespace h2rat::sim::cases {

struct CaseInfo {
  std::string id;  // "K-A1" ... "F-S2"
  scene::Scenario scenario;
  h2rat::AbnormalType type;  // the engine's answer for this case is right when it says this type
  std::string robot_does;  // what the robot does wrong, in words for people
  std::string human_looks_at;
  // Intent cases: the scene's extra props. Their frame shows the robot going for one of several candidates
  // and nothing in it says which one the person meant; only the reminder does (Candidate, make_sample).
  scene::Props props = scene::Props::none;
  bool intent() const { return props != scene::Props::none; }
};

// The sixteen cases in the table's order (K-A1 ... F-S2).
const std::vector<CaseInfo>& all_cases();
// The intent cases (K-I1, K-I2, F-I1, F-I2): frames only the reminder can explain.
const std::vector<CaseInfo>& intent_cases();
// Either kind. Throws std::invalid_argument naming the known ids when `id` is not one of them.
const CaseInfo& find_case(const std::string& id);

// What the person looks at: named groups, each some entities (ids in the world: "hand" is link_6 and the six
// finger links) or a place on a surface (a disc, e.g. the spot the cup is put down on, the empty belt).
struct AttentionTarget {
  std::string name;
  std::vector<int> entity_ids;
  std::optional<scene::Place> place;  // a disc in the plane z = place.position.z
};
using AttentionTargets = std::vector<AttentionTarget>;

// One thing an intent case's person may have meant (an object, or a place to put something), how people
// name it, and what they look at when they mean it.
struct Candidate {
  std::string entity;       // the world entity or the layout place it is
  std::string kind;         // "cup", "mug", "glass", "gear", "tray", "spot"
  std::string colour;       // a plain colour word, unique among the candidates; "" for a spot
  std::string description;  // how a person names a place ("beside the plate"); "" for objects
  AttentionTarget target;
  // A place candidate's layout place, where the object goes ("tray_top", "bottle_side", "blue_bin"); "" for
  // objects.
  std::string place;
};

// What the person wanted when they meant `wanted` in this intent case: the task the judge holds the end state
// to (K-I1 that drink brought to them; K-I2 the water cup standing at that place; F-I1 that gear in the red
// bin; F-I2 the defective gear in that bin). Throws std::invalid_argument for a standard case.
Task intended_task(const CaseInfo& info, const Candidate& wanted);

struct RunOptions {
  bool stop_at_moment = true;  // false: run the plan to its end (and judge it)
  double max_time = kMaxRunSeconds;  // simulated seconds
  // Called every `frame_interval` simulated seconds (for video clips); the bool says the moment has passed.
  std::function<void(const World&, double time, bool after_moment)> on_frame;
  double frame_interval = 1.0 / 15.0;
  // With stop_at_moment: run on this long past the moment (the end of a clip) before stopping.
  double continue_after_moment = 0.0;
  // Called once, at the moment, with the world in that state (the sample frame is rendered here).
  std::function<void(const World&)> on_moment;
};

struct CaseResult {
  bool moment_found = false;
  double moment_time = 0.0;  // simulated seconds since the execution started
  std::string moment_rule;   // the rule that fired, with the measured value
  AttentionTargets targets;  // resolved at the moment
  bool finished = false;     // the plan ran to its end (stop_at_moment = false)
  Judgement judgement;       // the final state's judgement (when finished)
  std::string plan_error;    // a planning failure (IK unreachable): the seed's variation is redrawn
  std::uint32_t variation = 0;  // which draw of the perturbation was used
  // Intent cases: every candidate (resolved at the moment) and the one the robot is going for. `targets` is
  // then empty: the truth is the intended candidate's, which the frame does not depend on.
  std::vector<Candidate> candidates;
  int robot_target = -1;
};

// One case on one scene, alive: the world stays at the moment (or the end) for rendering.
class CaseExecution {
 public:
  CaseExecution(const CaseInfo& info, std::uint32_t seed);
  ~CaseExecution();
  CaseExecution(const CaseExecution&) = delete;
  CaseExecution& operator=(const CaseExecution&) = delete;

  // Runs the case. Up to `max_variations` perturbation draws are tried (a fresh world each) when a plan
  // cannot be solved or the moment never comes; the result says which one was used.
  CaseResult run(const RunOptions& options = {}, int max_variations = 4);

  const World& world() const;
  World& world();
  const scene::SceneLayout& layout() const;
  // The judge watching this run (after run()): a caller that goes on from the moment with its own plan
  // (failure avoidance, src/sim/avoid/) keeps feeding it, so the spill and arm-hit history is kept.
  TaskMonitor& monitor();
  const CaseInfo& info() const { return info_; }
  std::uint32_t seed() const { return seed_; }

 private:
  struct State;
  CaseResult run_once(const RunOptions& options, std::uint32_t variation);
  const CaseInfo& info_;
  std::uint32_t seed_;
  std::unique_ptr<State> state_;
};

}  // namespace h2rat::sim::cases
