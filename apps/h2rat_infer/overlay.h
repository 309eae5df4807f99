// --overlay: the input frame, unchanged in size and position, with the layer-2 attention drawn so the subject
// stays visible (a translucent tint and a contour at half the peak), the focus boxes, and a margin below the
// frame with the answer, the reminder and a legend. Pixel (x, y) of the frame is pixel (x, y) of the overlay,
// so the boxes of the text and JSON answers (input frame pixels) are where they are drawn.
#pragma once

#include <array>
#include <string>

#include <opencv2/core.hpp>

#include "h2rat/h2rat.h"

namespace h2rat_infer {

// The focus box colours, for readers of the picture (and the test that finds the box in it).
inline const cv::Scalar kTopBoxColour(60, 255, 60);    // BGR: the top region, a solid line inside its box
inline const cv::Scalar kNextBoxColour(255, 255, 255);  // the next four regions, a thin line inside theirs

struct OverlayText {
  std::string answer;      // "wrong_pose 0.97"
  std::string correction;  // "regrasp_hand_rotated: turn the hand round ... (about the hand)" or ""
  std::string reminder;    // what the person said
};

// The focus boxes are drawn where h2rat::region_box puts them in a frame of this size, as the answers print them.
cv::Mat render_overlay(const cv::Mat& frame, const h2rat::Assessment& a, const OverlayText& text);
// OverlayText for an answer: "wrong_pose 0.97", "regrasp_hand_rotated (about the hand)", the reminder.
OverlayText overlay_text(const h2rat::Model& model, const h2rat::Assessment& a, const std::string& reminder);

// Any frame h2rat accepts (grey, BGRA, 16-bit, float) as 8-bit BGR.
cv::Mat to_bgr8(const cv::Mat& frame);

}  // namespace h2rat_infer
