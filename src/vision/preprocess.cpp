// Any cv::Mat -> 8-bit BGR -> bilinear resize -> float NCHW with the manifest's channel order, mean and std.
#include "vision/preprocess.h"

#include <opencv2/imgproc.hpp>

namespace h2rat {
namespace {

const char* depth_name(int depth) {
  switch (depth) {
    case CV_8U: return "8U";
    case CV_8S: return "8S";
    case CV_16U: return "16U";
    case CV_16S: return "16S";
    case CV_32S: return "32S";
    case CV_32F: return "32F";
    case CV_64F: return "64F";
    default: return "16F";
  }
}

}  // namespace

FramePreprocessor::FramePreprocessor(const TrunkPreprocessing& preprocessing) : preprocessing_(preprocessing) {
  // (v * scale - mean) / std for every 8-bit value: a table, so each pixel costs one load per channel and
  // every backend gets bit-identical inputs.
  for (int c = 0; c < 3; ++c) {
    for (int v = 0; v < 256; ++v) {
      lut_[c][v] = (static_cast<float>(v) * preprocessing_.scale - preprocessing_.mean[c]) / preprocessing_.std[c];
    }
  }
}

Status FramePreprocessor::to_bgr8(const cv::Mat& image, const cv::Mat*& bgr8) {
  const cv::Mat* current = &image;
  switch (image.depth()) {
    case CV_8U:
      break;
    case CV_16U:  // 65535 -> 255
      image.convertTo(depth8_, CV_8U, 1.0 / 257.0);
      current = &depth8_;
      break;
    case CV_32F:  // OpenCV's convention for float images: 0..1
      image.convertTo(depth8_, CV_8U, 255.0);
      current = &depth8_;
      break;
    default:
      return Status::Error(StatusCode::bad_image, "image depth %s is not supported (8U, 16U or 32F in [0, 1])",
                           depth_name(image.depth()));
  }
  switch (current->channels()) {
    case 3:
      break;
    case 1:
      cv::cvtColor(*current, bgr8_, cv::COLOR_GRAY2BGR);
      current = &bgr8_;
      break;
    case 4:  // alpha is dropped, not blended: the camera's pixels are what the trunk should see
      cv::cvtColor(*current, bgr8_, cv::COLOR_BGRA2BGR);
      current = &bgr8_;
      break;
    default:
      return Status::Error(StatusCode::bad_image, "image has %d channels (1 grey, 3 BGR or 4 BGRA expected)",
                           current->channels());
  }
  bgr8 = current;
  return Status::Ok();
}

Status FramePreprocessor::run(const cv::Mat& image, float* nchw) noexcept {
  if (nchw == nullptr) return Status::Error(StatusCode::invalid_argument, "preprocess: null output buffer");
  if (image.empty() || image.rows <= 0 || image.cols <= 0) {
    return Status::Error(StatusCode::bad_image, "image is empty (%dx%d)", image.cols, image.rows);
  }
  if (image.dims != 2) {
    return Status::Error(StatusCode::bad_image, "image has %d dimensions, expected 2", image.dims);
  }
  try {
    const cv::Mat* bgr8 = nullptr;
    if (Status s = to_bgr8(image, bgr8); !s) return s;
    const int size = preprocessing_.input_size;
    const cv::Mat* sized = bgr8;
    if (bgr8->rows != size || bgr8->cols != size) {
      cv::resize(*bgr8, resized_, cv::Size(size, size), 0, 0, cv::INTER_LINEAR);
      sized = &resized_;
    }
    // Tensor channel c reads BGR channel c (BGR trunks) or 2 - c (RGB trunks).
    const std::size_t plane = static_cast<std::size_t>(size) * size;
    for (int c = 0; c < 3; ++c) {
      const int source = preprocessing_.rgb ? 2 - c : c;
      const float* lut = lut_[c].data();
      float* out = nchw + c * plane;
      for (int y = 0; y < size; ++y) {
        const std::uint8_t* row = sized->ptr<std::uint8_t>(y);
        float* out_row = out + static_cast<std::size_t>(y) * size;
        for (int x = 0; x < size; ++x) out_row[x] = lut[row[3 * x + source]];
      }
    }
    return Status::Ok();
  } catch (const cv::Exception& e) {
    return Status::Error(StatusCode::bad_image, "cannot preprocess the image: %s", e.what());
  } catch (const std::exception& e) {
    return Status::Error(StatusCode::internal, "preprocess: %s", e.what());
  }
}

}  // namespace h2rat
