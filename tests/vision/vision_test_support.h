// Helpers for the vision tests: locating the trunk, temporary files, reading .npy and comparing features.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "h2rat/h2rat.h"
#include "h2rat/vision.h"

namespace h2rat::vision_testing {

inline std::string test_dir() { return H2RAT_TEST_DIR; }
inline std::string image_path(const std::string& name) { return test_dir() + "/images/" + name; }
inline std::string fixture_path(const std::string& name) { return test_dir() + "/fixtures/" + name; }

// The real trunk, or "" after recording a test FAILURE that says how to get it: tests that need the trunk
// must not pass silently without it (the CI runs get-vgg16-trunk.sh before ctest).
inline std::string require_trunk() {
  std::string path;
  const Status s = find_trunk("", path);
  if (!s) {
    ADD_FAILURE() << "the VGG16 trunk is required: " << s.message()
                  << " (bash third_party_weights/get-vgg16-trunk.sh)";
    return "";
  }
  return path;
}

// A fresh directory under the system temp dir, removed with the object.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = "h2rat_vision_";
    if (info) name += std::string(info->test_suite_name()) + "_" + info->name() + "_";
    name += std::to_string(std::hash<std::string>{}(std::to_string(reinterpret_cast<std::uintptr_t>(this))) % 100000);
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::string path() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

inline void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Reads a little-endian float32 C-order .npy (format 1.0), as numpy.save writes it. Returns false with a
// message on anything else.
inline bool read_npy_float32(const std::string& path, std::vector<int>& shape, std::vector<float>& values,
                             std::string& error) {
  const std::string data = read_file(path);
  if (data.size() < 10 || data.compare(0, 6, "\x93NUMPY") != 0) {
    error = path + ": not a .npy file";
    return false;
  }
  const std::size_t header_len = static_cast<unsigned char>(data[8]) | (static_cast<unsigned char>(data[9]) << 8);
  const std::string header = data.substr(10, header_len);
  if (header.find("'descr': '<f4'") == std::string::npos ||
      header.find("'fortran_order': False") == std::string::npos) {
    error = path + ": not little-endian float32 C order: " + header;
    return false;
  }
  const std::size_t open = header.find("'shape': (");
  const std::size_t close = header.find(')', open);
  if (open == std::string::npos || close == std::string::npos) {
    error = path + ": no shape";
    return false;
  }
  shape.clear();
  std::size_t count = 1;
  std::string dims = header.substr(open + 10, close - open - 10);
  for (std::size_t pos = 0; pos < dims.size();) {
    std::size_t end = dims.find(',', pos);
    if (end == std::string::npos) end = dims.size();
    const std::string item = dims.substr(pos, end - pos);
    if (item.find_first_not_of(' ') != std::string::npos) {
      shape.push_back(std::stoi(item));
      count *= static_cast<std::size_t>(shape.back());
    }
    pos = end + 1;
  }
  const std::size_t offset = 10 + header_len;
  if (data.size() != offset + count * sizeof(float)) {
    error = path + ": size does not match its shape";
    return false;
  }
  values.resize(count);
  std::memcpy(values.data(), data.data() + offset, count * sizeof(float));
  return true;
}

// ||a - b|| / ||b||.
// An OpenCV dnn encoder of `trunk` ("" = the default search) on `threads` threads.
inline Status open_opencv_encoder(const std::string& trunk, int threads, std::unique_ptr<FrameEncoder>& out) {
  EncoderOptions o;
  o.trunk_path = trunk;
  o.backend = Backend::opencv;
  o.threads = threads;
  return FrameEncoder::open(o, out);
}

inline double relative_l2(const std::vector<float>& a, const std::vector<float>& b) {
  double diff = 0, norm = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
    diff += (static_cast<double>(a[i]) - b[i]) * (static_cast<double>(a[i]) - b[i]);
    norm += static_cast<double>(b[i]) * b[i];
  }
  return norm > 0 ? std::sqrt(diff / norm) : std::sqrt(diff);
}

inline bool all_finite(const std::vector<float>& v) {
  for (float x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

}  // namespace h2rat::vision_testing
