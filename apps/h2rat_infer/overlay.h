// --overlay: the frame with the layer-2 attention as a heat map and the focus boxes drawn on it.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "h2rat/h2rat.h"

namespace h2rat_infer {

// Draws at the frame's own resolution (boxes scaled from the 448x448 grid), with a caption strip on top.
cv::Mat render_overlay(const cv::Mat& frame, const h2rat::Assessment& a, const std::string& caption);

}  // namespace h2rat_infer
