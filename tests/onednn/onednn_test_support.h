// Shared by the oneDNN tests: the trunk (or a skip reason), the committed test images, relative L2.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace h2rat::onednn_test {

// The trunk get-vgg16-trunk.sh writes, or "" when it is absent (tests then GTEST_SKIP with the hint).
std::string trunk_or_empty();
constexpr const char* kNoTrunk = "no VGG16 trunk: run third_party_weights/get-vgg16-trunk.sh";

// The committed test images (tests/vision/images/*.png|jpg), sorted, at most max_count.
std::vector<std::string> test_image_paths(size_t max_count);
cv::Mat read_image(const std::string& path);

// ||a - b|| / ||b||
double relative_l2(const std::vector<float>& a, const std::vector<float>& b);

}  // namespace h2rat::onednn_test
