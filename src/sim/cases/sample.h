// One dataset sample: a case on a scene seed run to its reminder moment, the 448x448 frame there and the
// attention truth from the id buffer (docs/dataset-format.md's truth JSON). Shared by `h2rat_sim render` and
// `h2rat_sim generate`.
#pragma once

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
};

// Throws std::runtime_error when the case finds no moment on this seed (after its variations).
Sample make_sample(const CaseInfo& info, std::uint32_t seed, render::OffscreenRenderer& renderer,
                   const SampleOptions& options = {});

}  // namespace h2rat::sim::cases
