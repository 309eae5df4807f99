// Static int8 scales for the oneDNN trunk: the file "<trunk>.int8-calibration.json" beside the trunk, written
// by h2rat_calibrate (apps/h2rat_calibrate) and read when an encoder is opened with Precision::int8.
//
// What the file holds: for each of the 13 convolutions, the clip of its ReLU output (the value u8 255 stands
// for), chosen to minimize the squared quantization error over a histogram of its activations on a set of
// calibration frames (run through the fp32 oneDNN trunk with the manifest's preprocessing), and the largest
// value seen. Weights are quantized per output channel from their own range at load, so they need no file. The file names the trunk's SHA-256, and a file made for another trunk
// is refused. Format: docs/benchmarks.md ("oneDNN trunk backend") and the writer below.
//
// The calibration frames should be the simulator's camera frames (what the encoder sees in use). Until the
// simulator exists, the tool is run on the committed test images (tests/vision/images/), and the file says so
// in its "frames" field.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "h2rat/status.h"
#include "h2rat/vision.h"
#include "vision/onednn/vgg16_graph.h"

namespace h2rat::onednn {

constexpr const char* kCalibrationFormat = "h2rat-int8-calibration/1";

struct Int8Calibration {
  std::string trunk_sha256;
  std::string frames;                // where the calibration frames came from, in words
  std::vector<std::string> images;   // the files used
  std::vector<std::string> layers;   // conv names, in order
  Int8Ranges ranges;                                 // the clips the int8 graph uses
  std::array<float, kVggConvCount> observed_max{};  // the largest ReLU output seen (information)
};

// "<trunk_path>.int8-calibration.json"
std::string int8_calibration_path(const std::string& trunk_path);

// not_found when absent; bad_trunk when it is malformed or made for another trunk (sha mismatch).
Status read_int8_calibration(const std::string& path, const std::string& trunk_sha256,
                             Int8Calibration& out) noexcept;
Status write_int8_calibration(const std::string& path, const Int8Calibration& calibration) noexcept;

// Runs the fp32 oneDNN trunk (options.trunk_path, threads) twice over the images (maxima, then histograms)
// and picks each conv's clip. progress(done, total) is called after each run. bad_image names an unreadable
// image.
Status calibrate_int8(const EncoderOptions& options, const std::vector<std::string>& image_paths,
                      const std::string& frames_description, Int8Calibration& out,
                      const std::function<void(int, int)>& progress) noexcept;

}  // namespace h2rat::onednn
