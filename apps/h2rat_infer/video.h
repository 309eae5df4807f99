// --video CLIP --at SECONDS: the frames around that moment.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "h2rat/status.h"

namespace h2rat_infer {

struct VideoFrames {
  std::vector<cv::Mat> frames;  // consecutive frames, the one shown at `at` in the middle (or as near as the clip allows)
  int centre = 0;               // index into frames of the frame shown at `at`
  int first_index = 0;          // clip frame number of frames[0]
  double fps = 0;
};

// The frame shown at `at` seconds (the last frame starting at or before it: index floor(at * fps)) and up to
// count - 1 neighbours, half before and half after (fewer at the clip's ends). bad_image for a clip OpenCV
// cannot open, one with no frames, or `at` outside [0, end).
h2rat::Status read_video_frames(const std::string& path, double at, int count, VideoFrames& out);

}  // namespace h2rat_infer
