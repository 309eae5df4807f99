// Precision-recall curves over tau, one per type, drawn with OpenCV to a PNG.
#pragma once

#include <string>
#include <vector>

#include "attention_metric.h"
#include "h2rat/status.h"

namespace h2rat_eval {

struct Curve {
  std::string label;
  AttentionSummary summary;
  int color_bgr[3] = {0, 0, 0};
  bool thin = false;
};

// Writes an 900x700 PNG: recall on x, precision on y, each curve through its 21 tau points with tau = 0.5
// circled, a legend with each curve's accuracy at tau = 0.5.
h2rat::Status draw_pr_curves(const std::string& path, const std::string& title, const std::vector<Curve>& curves);

}  // namespace h2rat_eval
