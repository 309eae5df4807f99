#include "figure.h"

#include <algorithm>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace h2rat_eval {

namespace {

constexpr int kTile = 300;     // each picture, square
constexpr int kCaption = 46;   // text under each row
constexpr int kHeader = 34;

// The 14x14 map scaled to its maximum, blown up over the frame (bilinear, as a reader's eye smooths it) in a
// colour map, blended with the frame.
cv::Mat overlay(const cv::Mat& frame, const std::array<float, h2rat::kNumRegions>& map) {
  cv::Mat grid(h2rat::kGridSize, h2rat::kGridSize, CV_32F);
  const float peak = std::max(*std::max_element(map.begin(), map.end()), 1e-12f);
  for (int i = 0; i < h2rat::kNumRegions; ++i) grid.at<float>(i / h2rat::kGridSize, i % h2rat::kGridSize) = map[i] / peak;
  cv::Mat up, heat8, heat;
  cv::resize(grid, up, cv::Size(kTile, kTile), 0, 0, cv::INTER_LINEAR);
  up.convertTo(heat8, CV_8U, 255.0);
  cv::applyColorMap(heat8, heat, cv::COLORMAP_JET);
  cv::Mat out;
  cv::addWeighted(frame, 0.45, heat, 0.55, 0, out);
  return out;
}

}  // namespace

h2rat::Status draw_attention_figure(const std::string& path, const std::vector<FigureRow>& rows) {
  if (rows.empty()) return h2rat::Status::Error(h2rat::StatusCode::invalid_argument, "no rows to draw");
  cv::Mat canvas(kHeader + static_cast<int>(rows.size()) * (kTile + kCaption), 3 * kTile, CV_8UC3,
                 cv::Scalar(255, 255, 255));
  const cv::Scalar ink(30, 30, 30);
  const char* headers[3] = {"frame", "robot attention (layer 2)", "human attention (truth)"};
  for (int c = 0; c < 3; ++c)
    cv::putText(canvas, headers[c], cv::Point(c * kTile + 10, 24), cv::FONT_HERSHEY_SIMPLEX, 0.6, ink, 1, cv::LINE_AA);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    cv::Mat image;
    try {
      image = cv::imread(rows[r].frame_path, cv::IMREAD_COLOR);
    } catch (const cv::Exception&) {
    }
    if (image.empty())
      return h2rat::Status::Error(h2rat::StatusCode::bad_image, "%s: cannot read the frame", rows[r].frame_path.c_str());
    cv::Mat frame;
    cv::resize(image, frame, cv::Size(kTile, kTile), 0, 0, cv::INTER_AREA);
    const int y = kHeader + static_cast<int>(r) * (kTile + kCaption);
    frame.copyTo(canvas(cv::Rect(0, y, kTile, kTile)));
    overlay(frame, rows[r].robot).copyTo(canvas(cv::Rect(kTile, y, kTile, kTile)));
    overlay(frame, rows[r].human).copyTo(canvas(cv::Rect(2 * kTile, y, kTile, kTile)));
    cv::putText(canvas, rows[r].label, cv::Point(8, y + kTile + 18), cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1, cv::LINE_AA);
    std::string reminder = "\"" + rows[r].reminder + "\"";
    if (reminder.size() > 100) reminder = reminder.substr(0, 97) + "...";
    cv::putText(canvas, reminder, cv::Point(8, y + kTile + 38), cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1, cv::LINE_AA);
  }
  try {
    if (!cv::imwrite(path, canvas))
      return h2rat::Status::Error(h2rat::StatusCode::io_error, "%s: cannot write the PNG", path.c_str());
  } catch (const cv::Exception& e) {
    return h2rat::Status::Error(h2rat::StatusCode::io_error, "%s: %s", path.c_str(), e.err.c_str());
  }
  return h2rat::Status::Ok();
}

}  // namespace h2rat_eval
