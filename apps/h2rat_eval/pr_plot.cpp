#include "pr_plot.h"

#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace h2rat_eval {

namespace {

constexpr int kWidth = 900, kHeight = 700;
constexpr int kLeft = 80, kRight = 330, kTop = 60, kBottom = 70;  // the legend lives in the right margin

cv::Point to_pixel(double recall, double precision) {
  const int w = kWidth - kLeft - kRight, h = kHeight - kTop - kBottom;
  return {kLeft + static_cast<int>(recall * w + 0.5), kTop + static_cast<int>((1 - precision) * h + 0.5)};
}

void draw_axes(cv::Mat& img, const std::string& title) {
  const cv::Scalar grid(225, 225, 225), ink(40, 40, 40);
  for (int k = 0; k <= 10; ++k) {
    const double v = k / 10.0;
    cv::line(img, to_pixel(v, 0), to_pixel(v, 1), grid, 1);
    cv::line(img, to_pixel(0, v), to_pixel(1, v), grid, 1);
    char label[8];
    std::snprintf(label, sizeof label, "%.1f", v);
    cv::putText(img, label, to_pixel(v, 0) + cv::Point(-12, 22), cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
    cv::putText(img, label, to_pixel(0, v) + cv::Point(-38, 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
  }
  cv::rectangle(img, to_pixel(0, 1), to_pixel(1, 0), ink, 1);
  cv::putText(img, "recall |A n H| / |H|", to_pixel(0.33, 0) + cv::Point(0, 50), cv::FONT_HERSHEY_SIMPLEX, 0.6, ink, 1,
              cv::LINE_AA);
  cv::putText(img, "precision", cv::Point(kLeft - 40, kTop - 12), cv::FONT_HERSHEY_SIMPLEX, 0.6, ink, 1, cv::LINE_AA);
  cv::putText(img, title, cv::Point(kLeft - 40, 24), cv::FONT_HERSHEY_SIMPLEX, 0.65, ink, 1, cv::LINE_AA);
}

}  // namespace

h2rat::Status draw_pr_curves(const std::string& path, const std::string& title, const std::vector<Curve>& curves) {
  cv::Mat img(kHeight, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  draw_axes(img, title);
  int legend_y = kTop + 10;
  const int legend_x = kWidth - kRight + 20;
  cv::putText(img, "tau = 0, 0.05, ..., 1 (o: tau = 0.5)", cv::Point(legend_x, legend_y), cv::FONT_HERSHEY_SIMPLEX,
              0.45, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  legend_y += 28;
  for (const Curve& c : curves) {
    if (c.summary.samples == 0) continue;
    const cv::Scalar color(c.color_bgr[0], c.color_bgr[1], c.color_bgr[2]);
    const int thickness = c.thin ? 1 : 2;
    for (int k = 0; k + 1 < kTauSteps; ++k)
      cv::line(img, to_pixel(c.summary.recall[k], c.summary.precision[k]),
               to_pixel(c.summary.recall[k + 1], c.summary.precision[k + 1]), color, thickness, cv::LINE_AA);
    for (int k = 0; k < kTauSteps; ++k)
      cv::circle(img, to_pixel(c.summary.recall[k], c.summary.precision[k]), 2, color, cv::FILLED, cv::LINE_AA);
    cv::circle(img, to_pixel(c.summary.recall[kTauHalf], c.summary.precision[kTauHalf]), 7, color, 2, cv::LINE_AA);
    cv::line(img, cv::Point(legend_x, legend_y - 4), cv::Point(legend_x + 24, legend_y - 4), color, thickness + 1);
    char text[160];
    std::snprintf(text, sizeof text, "%s  acc %.3f (n=%d)", c.label.c_str(), c.summary.accuracy(), c.summary.samples);
    cv::putText(img, text, cv::Point(legend_x + 32, legend_y), cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(40, 40, 40),
                1, cv::LINE_AA);
    legend_y += 24;
  }
  try {
    if (!cv::imwrite(path, img))
      return h2rat::Status::Error(h2rat::StatusCode::io_error, "%s: cannot write the PNG", path.c_str());
  } catch (const cv::Exception& e) {
    return h2rat::Status::Error(h2rat::StatusCode::io_error, "%s: %s", path.c_str(), e.err.c_str());
  }
  return h2rat::Status::Ok();
}

}  // namespace h2rat_eval
