// Ground truth of human attention from the id buffer at the reminder moment: the fraction of each of the
// 14x14 regions (32x32 pixels of the 448x448 frame) covered by the case's attention targets, normalised to
// sum to 1, the pixel box of each target, and the box of every object in view (docs/dataset-format.md).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "sim/cases/cases.h"
#include "sim/render/camera.h"

namespace h2rat::sim::cases {

constexpr int kGrid = 14;
constexpr int kFrameSize = 448;

struct NamedBox {
  std::string name;
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // pixels, x1 and y1 exclusive
};

struct AttentionTruth {
  std::array<double, kGrid * kGrid> attention{};  // region row * 14 + col; sums to 1 when pixels > 0
  std::vector<NamedBox> boxes;    // one per attention target seen
  std::vector<NamedBox> objects;  // every visible entity of kind object (targets included)
  long target_pixels = 0;
  cv::Mat mask;  // CV_8UC1, 255 where a target is
};

// `ids` is the 448x448 id buffer the camera rendered. Place targets are rasterised as their disc projected
// through the camera, minus the pixels where an arm link stands in front of it.
AttentionTruth attention_truth(const cv::Mat& ids, const render::Camera& camera, const World& world,
                               const AttentionTargets& targets);

nlohmann::json box_json(const NamedBox& b);

}  // namespace h2rat::sim::cases
