// One failure-avoidance episode: an abnormal case on a scene seed, run to its reminder moment (where the
// frame, its id buffer, the human-attention truth and the region labels are taken), then either left alone
// (the "none" baseline) or corrected there and run to its end, judged by the task's physical judge.
//
// Every outcome re-runs the case from its start (the simulation is deterministic, so each reaches the same
// moment in the same state); a correction that changes nothing (corrections.h) has the "none" outcome.
#pragma once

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
  Episode(const cases::CaseInfo& info, std::uint32_t seed);

  // Runs to the moment. With a renderer, also renders the frame and computes the truth and labels.
  // Throws std::runtime_error when the case finds no moment on this seed.
  const Moment& moment(render::OffscreenRenderer* renderer);
  // Throw std::runtime_error when the case finds no moment on this seed.
  Outcome none(const FrameHook& hook = {}, double frame_interval = 1.0 / 15);
  // `correction` < 0 means none.
  Outcome corrected(int correction, const FrameHook& hook = {}, double frame_interval = 1.0 / 15);

  const cases::CaseInfo& info() const { return info_; }
  std::uint32_t seed() const { return seed_; }

 private:
  const cases::CaseInfo& info_;
  std::uint32_t seed_;
  std::optional<Moment> moment_;
  std::optional<Outcome> none_;
};

}  // namespace h2rat::sim::avoid
