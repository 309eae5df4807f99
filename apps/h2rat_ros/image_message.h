// Reading a sensor_msgs/Image as the frame the engine takes, with a message saying what is wrong when it
// cannot be used (the node logs it and goes on with the next frame).
#pragma once

#include <string>

#include <opencv2/core.hpp>
#include <sensor_msgs/Image.h>

namespace h2rat_ros {

// bgr8 and mono8 become a cv::Mat header over the message's bytes (valid while the message lives), rgb8 a BGR
// copy. False, with `error` set, for another encoding, a zero width or height, a step shorter than a row, or
// data whose size is not step * height.
bool image_to_mat(const sensor_msgs::Image& msg, cv::Mat& out, std::string& error);

}  // namespace h2rat_ros
