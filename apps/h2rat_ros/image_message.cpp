#include "image_message.h"

#include <cstdint>

#include <opencv2/imgproc.hpp>

namespace h2rat_ros {

bool image_to_mat(const sensor_msgs::Image& msg, cv::Mat& out, std::string& error) {
  int channels = 0;
  if (msg.encoding == "bgr8" || msg.encoding == "rgb8") channels = 3;
  else if (msg.encoding == "mono8") channels = 1;
  else {
    error = "unsupported encoding '" + msg.encoding + "' (bgr8, rgb8 or mono8)";
    return false;
  }
  if (msg.width == 0 || msg.height == 0) {
    error = "zero-size image (" + std::to_string(msg.width) + " x " + std::to_string(msg.height) + ")";
    return false;
  }
  const std::uint64_t row = std::uint64_t(msg.width) * channels;
  if (msg.step < row) {
    error = "step " + std::to_string(msg.step) + " is shorter than a row (" + std::to_string(msg.width) + " x " +
            std::to_string(channels) + " = " + std::to_string(row) + " bytes)";
    return false;
  }
  if (std::uint64_t(msg.data.size()) != std::uint64_t(msg.step) * msg.height) {
    error = "data has " + std::to_string(msg.data.size()) + " bytes, not step * height = " +
            std::to_string(msg.step) + " x " + std::to_string(msg.height);
    return false;
  }
  if (msg.width > 1u << 16 || msg.height > 1u << 16) {
    error = "image too large (" + std::to_string(msg.width) + " x " + std::to_string(msg.height) + ")";
    return false;
  }
  const cv::Mat view(static_cast<int>(msg.height), static_cast<int>(msg.width), CV_8UC(channels),
                     const_cast<std::uint8_t*>(msg.data.data()), msg.step);
  if (msg.encoding == "rgb8") cv::cvtColor(view, out, cv::COLOR_RGB2BGR);
  else out = view;
  return true;
}

}  // namespace h2rat_ros
