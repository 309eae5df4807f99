// Frame preprocessing shared by every trunk backend: any cv::Mat a user has (8-bit or 16-bit, float in [0, 1];
// grey, BGR or BGRA; any size) -> the trunk's float NCHW input, as the manifest says. Keeping this in one
// place is what makes the OpenCV dnn and oneDNN backends see identical inputs.
#pragma once

#include <array>
#include <cstddef>

#include <opencv2/core.hpp>

#include "h2rat/status.h"
#include "vision/trunk_manifest.h"

namespace h2rat {

class FramePreprocessor {
 public:
  explicit FramePreprocessor(const TrunkPreprocessing& preprocessing);

  // Writes 3 * input_size * input_size floats to nchw (channel planes in the manifest's order). bad_image for
  // an empty image, a 0-sized one, more than 2 dimensions, a channel count other than 1, 3 or 4, or a depth
  // other than 8U, 16U (scaled to 8-bit, /257) or 32F (0..1, scaled to 0..255 and rounded to 8-bit). Reuses
  // its scratch images: after the first frame of a given size and type it allocates nothing.
  Status run(const cv::Mat& image, float* nchw) noexcept;

  int input_size() const noexcept { return preprocessing_.input_size; }
  std::size_t output_count() const noexcept {
    return 3u * static_cast<std::size_t>(preprocessing_.input_size) * preprocessing_.input_size;
  }

 private:
  Status to_bgr8(const cv::Mat& image, const cv::Mat*& bgr8);

  TrunkPreprocessing preprocessing_;
  std::array<std::array<float, 256>, 3> lut_{};  // tensor channel -> 8-bit value -> input value
  cv::Mat depth8_;   // the image converted to 8-bit, when it was not
  cv::Mat bgr8_;     // ... and to 3 channels, when it was not
  cv::Mat resized_;  // input_size x input_size BGR 8-bit
};

}  // namespace h2rat
