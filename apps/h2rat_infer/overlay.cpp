#include "overlay.h"

#include <algorithm>
#include <cstdio>

#include <opencv2/imgproc.hpp>

namespace h2rat_infer {

namespace {

// Any frame h2rat accepts (grey, BGRA, 16-bit) as 8-bit BGR, for drawing.
cv::Mat to_bgr8(const cv::Mat& frame) {
  cv::Mat m = frame;
  if (m.depth() == CV_16U) m.convertTo(m, CV_8U, 1.0 / 257.0);
  else if (m.depth() == CV_32F) m.convertTo(m, CV_8U, 255.0);
  else if (m.depth() != CV_8U) m.convertTo(m, CV_8U);
  cv::Mat bgr;
  if (m.channels() == 1) cv::cvtColor(m, bgr, cv::COLOR_GRAY2BGR);
  else if (m.channels() == 4) cv::cvtColor(m, bgr, cv::COLOR_BGRA2BGR);
  else bgr = m.clone();
  return bgr;
}

// 14x14 attention -> heat map at the frame's size. Measured from the uniform level 1/196: a region at or below
// it gets no colour, the peak full colour, but only when the map is really peaked (peak >= 5x uniform); a
// nearly flat map (an unsure model) stays faint instead of painting the whole frame red. Smooth (cubic)
// upsampling reads better than 32-pixel blocks.
cv::Mat heat_map(const h2rat::Assessment& a, cv::Size size, cv::Mat& weight) {
  cv::Mat grid(h2rat::kGridSize, h2rat::kGridSize, CV_32F);
  for (int i = 0; i < h2rat::kNumRegions; ++i) grid.at<float>(i / h2rat::kGridSize, i % h2rat::kGridSize) = a.attention[i];
  double max = 0;
  cv::minMaxLoc(grid, nullptr, &max);
  const double uniform = 1.0 / h2rat::kNumRegions;
  grid = (grid - uniform) / std::max(max - uniform, 4 * uniform);
  cv::resize(grid, weight, size, 0, 0, cv::INTER_CUBIC);
  weight = cv::max(cv::min(weight, 1.0), 0.0);
  cv::Mat u8, colour;
  weight.convertTo(u8, CV_8U, 255.0);
  cv::applyColorMap(u8, colour, cv::COLORMAP_JET);
  return colour;
}

}  // namespace

cv::Mat render_overlay(const cv::Mat& frame, const h2rat::Assessment& a, const std::string& caption) {
  cv::Mat base = to_bgr8(frame);
  cv::Mat weight;
  const cv::Mat colour = heat_map(a, base.size(), weight);
  // Blend per pixel: where attention is low the frame shows through untouched, at the peak the map is 65 %.
  cv::Mat out(base.size(), CV_8UC3);
  for (int y = 0; y < base.rows; ++y) {
    const cv::Vec3b* b = base.ptr<cv::Vec3b>(y);
    const cv::Vec3b* c = colour.ptr<cv::Vec3b>(y);
    const float* w = weight.ptr<float>(y);
    cv::Vec3b* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < base.cols; ++x) {
      const float alpha = 0.65f * w[x];
      for (int k = 0; k < 3; ++k) o[x][k] = cv::saturate_cast<uchar>((1 - alpha) * b[x][k] + alpha * c[x][k]);
    }
  }
  const double sx = base.cols / double(h2rat::kFrameSize), sy = base.rows / double(h2rat::kFrameSize);
  const int thick = std::max(1, base.cols / 224);
  // Lesser focus regions thin and white, the top one thick and green on a black outline (visible on any map).
  for (int i = a.focus_count - 1; i >= 0; --i) {
    const h2rat::FocusRegion& f = a.focus[i];
    const cv::Rect r(cv::Point(int(f.box[0] * sx), int(f.box[1] * sy)), cv::Point(int(f.box[2] * sx), int(f.box[3] * sy)));
    if (i == 0) {
      cv::rectangle(out, r, cv::Scalar(0, 0, 0), 3 * thick + 2);
      cv::rectangle(out, r, cv::Scalar(60, 255, 60), 3 * thick);
    } else {
      cv::rectangle(out, r, cv::Scalar(255, 255, 255), thick);
    }
  }
  // Caption strip above the frame: the answer and the reminder.
  const int strip = std::max(24, base.rows / 14);
  cv::Mat framed(out.rows + strip, out.cols, CV_8UC3, cv::Scalar(30, 30, 30));
  out.copyTo(framed(cv::Rect(0, strip, out.cols, out.rows)));
  // Shrink the text to fit the width; below a legible size, cut it and say so with "...".
  std::string text = caption;
  double scale = strip / 40.0;
  const int weight_px = std::max(1, int(strip / 20));
  auto width = [&](const std::string& t, double sc) {
    int baseline = 0;
    return cv::getTextSize(t, cv::FONT_HERSHEY_SIMPLEX, sc, weight_px, &baseline).width;
  };
  while (width(text, scale) > framed.cols - 12 && scale > strip / 70.0) scale *= 0.95;
  while (text.size() > 4 && width(text, scale) > framed.cols - 12) text = text.substr(0, text.size() - 5) + "...";
  cv::putText(framed, text, cv::Point(6, int(strip * 0.7)), cv::FONT_HERSHEY_SIMPLEX, scale,
              cv::Scalar(255, 255, 255), weight_px, cv::LINE_AA);
  return framed;
}

}  // namespace h2rat_infer
