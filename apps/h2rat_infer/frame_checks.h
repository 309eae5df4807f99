// Frames an answer cannot be trusted on, said out loud: far smaller than the trunk's 448x448 input, or mostly
// one colour. Such frames are answered (a warning on stderr and in "warnings"), not refused: a small or plain
// frame may still be the robot's real view, and a controller decides what to do with a doubtful answer
// (docs/errors.md).
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace h2rat_infer {

constexpr int kSmallFrameSide = 112;           // a quarter of 448: the trunk would upscale it 4x or more
constexpr double kOneColourFraction = 0.90;    // of the pixels within one 16-level bin per channel

// The warnings for `frame` (any depth and channel count the encoder takes), empty when it looks usable.
std::vector<std::string> frame_warnings(const cv::Mat& frame);

}  // namespace h2rat_infer
