// One dataset sample: a case on a scene seed run to its reminder moment, the 448x448 frame there and the
// attention truth from the id buffer (docs/dataset-format.md's truth JSON). Shared by `h2rat_sim render` and
// `h2rat_sim generate`.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "sim/cases/attention.h"
#include "sim/cases/cases.h"
#include "sim/render/renderer.h"

namespace h2rat::sim::cases {

struct Sample {
  CaseResult result;
  cv::Mat frame;  // 448x448 BGR at the moment
  cv::Mat ids;    // its id buffer
  AttentionTruth truth;
  nlohmann::json truth_json;  // {"case","scenario","type","seed","attention","boxes","objects",...}
  std::vector<cv::Mat> clip;  // 448x448 frames around the moment (when asked for)
};

struct SampleOptions {
  bool clip = false;
  double clip_before = 2.0, clip_after = 1.0;  // seconds around the moment
  double clip_fps = 15.0;
  // Intent cases: which candidate the person meant, as its index in "candidates" or its entity name; "" for
  // the seed's default. Only the truth depends on it, never the frame.
  std::string intent;
};

// The seed's default intended candidate of an intent case: drawn from the scene seed, never the robot's target.
int default_intended(std::uint32_t seed, int candidates, int robot_target);

// Each candidate's own truth (its map, boxes, pixels) in a moment's id buffer: what the truth JSON's
// "candidates" hold, and what the avoidance loop matches the model's attention against.
std::vector<AttentionTruth> candidate_truths(const cv::Mat& ids, const render::Camera& camera, const World& world,
                                             const std::vector<Candidate>& candidates);

// Throws std::runtime_error when the case finds no moment on this seed (after its variations), and
// std::invalid_argument for an intent that names no candidate or the robot's own target.
Sample make_sample(const CaseInfo& info, std::uint32_t seed, render::OffscreenRenderer& renderer,
                   const SampleOptions& options = {});

}  // namespace h2rat::sim::cases
