// The OpenCV dnn trunk backend: the reference and the fallback (fp32 only). It runs the ONNX trunk with
// cv::dnn::Net on the CPU and hands the pool5 output to the core region-major (196 x 512).
#pragma once

#include <memory>

#include "h2rat/status.h"
#include "h2rat/vision.h"
#include "vision/trunk_manifest.h"

namespace h2rat {

// Loads the trunk into a cv::dnn::Net and checks, by shape inference, that it maps the manifest's input shape
// to 1x512x14x14 (bad_trunk otherwise: not ONNX, wrong layers, wrong output). Precision must be auto or fp32
// (unsupported otherwise). threads: 0 = all cores; OpenCV's thread count is process-wide, so the encoder
// re-applies its own before every frame.
Status open_opencv_trunk(const EncoderOptions& options, const TrunkManifest& manifest,
                         std::unique_ptr<FrameEncoder>& out) noexcept;

}  // namespace h2rat
