// The VGG16 trunk's weights as the oneDNN backend needs them, read from the same ONNX file the OpenCV dnn
// encoder runs (through OpenCV dnn's ONNX importer, so both backends see exactly the same numbers).
#pragma once

#include <string>
#include <vector>

#include "h2rat/status.h"

namespace h2rat::onednn {

constexpr int kVggConvCount = 13;
constexpr int kVggPoolCount = 5;

// One 3x3 pad-1 stride-1 convolution followed by ReLU (and by a 2x2 stride-2 max pool when pool_after).
struct VggConv {
  std::string name;            // the ONNX layer's name, for messages and the calibration file
  int in_channels = 0;
  int out_channels = 0;
  std::vector<float> weight;   // OIHW, out_channels * in_channels * 3 * 3
  std::vector<float> bias;     // out_channels
  bool pool_after = false;
};

// Reads the 13 convolutions of the trunk in execution order and checks that the graph is exactly VGG16's
// conv/ReLU/max-pool sequence (3 -> 64 ... 512 channels, pools after blocks 1-5); anything else is bad_trunk,
// because the oneDNN graph would silently compute something other than the ONNX file.
Status read_vgg16_convs(const std::string& onnx_path, std::vector<VggConv>& out) noexcept;

}  // namespace h2rat::onednn
