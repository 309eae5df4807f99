// One failure-avoidance episode: an abnormal case on a scene seed, run to its reminder moment (where the
// frame, its id buffer, the human-attention truth and the region labels are taken), then either left alone
// (the "none" baseline) or corrected there and run to its end, judged by the task's physical judge.
//
// An intent case's episode is judged against what the person wanted (cases::intended_task of the intended
// candidate: the seed's default_intended unless given), and its corrections take a candidate (to_candidate).
//
// Every outcome re-runs the case from its start (the simulation is deterministic, so each reaches the same
// moment in the same state); a correction that changes nothing (corrections.h) has the "none" outcome.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sim/avoid/corrections.h"
#include "sim/avoid/entities.h"
#include "sim/cases/attention.h"
#include "sim/cases/cases.h"
#include "sim/render/renderer.h"

namespace h2rat::sim::avoid {

struct Moment {
  cases::CaseResult result;
  cv::Mat frame;  // 448x448 BGR, the same frame `h2rat_sim render` writes
  cv::Mat ids;    // its id buffer
  cases::AttentionTruth truth;
  RegionLabels labels{};
  int truth_entity = -1;  // the class holding the most human-truth attention
  Intent intent;
  // Intent cases: the candidate the person meant, and each candidate's own truth map (with a renderer).
  int intended = -1;
  std::vector<std::array<double, kRegions>> candidate_maps;
};

struct Outcome {
  bool corrected = false;  // false: nothing was changed (no correction, or one asking for what the robot does)
  cases::Judgement judgement;
  std::string plan_error;
  std::vector<std::string> steps;
};

// Called every `frame_interval` simulated seconds with the world (for clips); `after_moment` is true past it.
using FrameHook = std::function<void(const World&, bool after_moment)>;

class Episode {
 public:
  // `intended`: an intent case's candidate the person meant (-1: the seed's default); ignored otherwise.
  Episode(const cases::CaseInfo& info, std::uint32_t seed, int intended = -1);

  // Runs to the moment. With a renderer, also renders the frame and computes the truth and labels.
  // Throws std::runtime_error when the case finds no moment on this seed.
  const Moment& moment(render::OffscreenRenderer* renderer);
  // Throw std::runtime_error when the case finds no moment on this seed.
  Outcome none(const FrameHook& hook = {}, double frame_interval = 1.0 / 15);
  // `correction` < 0 means none.
  Outcome corrected(int correction, const FrameHook& hook = {}, double frame_interval = 1.0 / 15);
  // Intent cases: the correction that takes candidate `k` (switch to that object, put it at that place).
  Outcome to_candidate(int k, const FrameHook& hook = {}, double frame_interval = 1.0 / 15);

  const cases::CaseInfo& info() const { return info_; }
  std::uint32_t seed() const { return seed_; }
  // The task the end state is judged against (after a run has found the moment: moment() or an outcome).
  cases::Task task() const;
  int intended() const { return intended_; }

 private:
  using Change = std::function<std::optional<Intent>(const Intent&, const World&, const scene::SceneLayout&,
                                                     const cases::CaseResult&)>;
  Outcome finish(const Change& change, const FrameHook& hook, double frame_interval);
  void resolve_intended(const cases::CaseResult& r);

  const cases::CaseInfo& info_;
  std::uint32_t seed_;
  int intended_ = -1;
  std::vector<cases::Candidate> candidates_;
  std::optional<Moment> moment_;
  std::optional<Outcome> none_;
};

}  // namespace h2rat::sim::avoid
