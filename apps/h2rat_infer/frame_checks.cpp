#include "frame_checks.h"

#include <algorithm>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "overlay.h"

namespace h2rat_infer {

std::vector<std::string> frame_warnings(const cv::Mat& frame) {
  std::vector<std::string> w;
  if (frame.empty()) return w;
  char buf[240];
  if (frame.cols < kSmallFrameSide || frame.rows < kSmallFrameSide) {
    std::snprintf(buf, sizeof(buf),
                  "the frame is %dx%d pixels, far smaller than the 448x448 the trunk sees (upscaled %.0fx): the "
                  "answer says little about it",
                  frame.cols, frame.rows, 448.0 / std::max(1, std::min(frame.cols, frame.rows)));
    w.push_back(buf);
  }
  // The share of the most common colour, each channel cut to 16 levels, on at most 448x448 samples.
  cv::Mat bgr = to_bgr8(frame);
  if (bgr.cols > 448 || bgr.rows > 448) cv::resize(bgr, bgr, cv::Size(std::min(bgr.cols, 448), std::min(bgr.rows, 448)), 0, 0, cv::INTER_NEAREST);
  std::vector<int> bins(4096, 0);
  for (int y = 0; y < bgr.rows; ++y) {
    const cv::Vec3b* p = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x) ++bins[(p[x][0] >> 4) << 8 | (p[x][1] >> 4) << 4 | (p[x][2] >> 4)];
  }
  const auto top = std::max_element(bins.begin(), bins.end());
  const double share = double(*top) / (double(bgr.rows) * bgr.cols);
  if (share >= kOneColourFraction) {
    const int bin = static_cast<int>(top - bins.begin());
    std::snprintf(buf, sizeof(buf),
                  "%.0f %% of the frame is one colour (BGR about %d, %d, %d): there may be nothing in it to attend to",
                  100 * share, ((bin >> 8) << 4) + 8, (((bin >> 4) & 15) << 4) + 8, ((bin & 15) << 4) + 8);
    w.push_back(buf);
  }
  return w;
}

}  // namespace h2rat_infer
