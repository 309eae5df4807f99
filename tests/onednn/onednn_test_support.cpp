#include "onednn_test_support.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "h2rat/status.h"
#include "h2rat/vision.h"
#include "vision/trunk_manifest.h"

namespace h2rat::onednn_test {

std::string trunk_or_empty() {
  std::string path;
  return find_trunk("", path) ? path : std::string();
}

std::vector<std::string> test_image_paths(size_t max_count) {
  namespace fs = std::filesystem;
  std::vector<std::string> paths;
  const fs::path dir = fs::path(H2RAT_SOURCE_DIR) / "tests" / "vision" / "images";
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string ext = entry.path().extension().string();
    if (ext == ".png" || ext == ".jpg") paths.push_back(entry.path().string());
  }
  std::sort(paths.begin(), paths.end());
  if (paths.size() > max_count) paths.resize(max_count);
  return paths;
}

cv::Mat read_image(const std::string& path) { return cv::imread(path, cv::IMREAD_UNCHANGED); }

double relative_l2(const std::vector<float>& a, const std::vector<float>& b) {
  double num = 0, den = 0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) {
    const double d = static_cast<double>(a[i]) - b[i];
    num += d * d;
    den += static_cast<double>(b[i]) * b[i];
  }
  return den > 0 ? std::sqrt(num / den) : std::sqrt(num);
}

}  // namespace h2rat::onednn_test
