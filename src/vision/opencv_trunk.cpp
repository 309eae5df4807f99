// OpenCV dnn frame encoder.
#include "vision/opencv_trunk.h"

#include <cstdio>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <opencv2/core/utility.hpp>
#include <opencv2/dnn.hpp>

#include "vision/preprocess.h"

namespace h2rat {
namespace {

constexpr int kPool5Channels = kFeatureChannels;

// What OpenCV's CPU dispatch can use here (its dnn convolutions are compiled for AVX2 and AVX-512).
std::string opencv_isa() {
  if (cv::checkHardwareSupport(CV_CPU_AVX_512F)) return "opencv-cpu-avx512";
  if (cv::checkHardwareSupport(CV_CPU_AVX2)) return "opencv-cpu-avx2";
  if (cv::checkHardwareSupport(CV_CPU_SSE4_1)) return "opencv-cpu-sse4";
  return "opencv-cpu";
}

class OpenCvTrunkEncoder final : public FrameEncoder {
 public:
  OpenCvTrunkEncoder(cv::dnn::Net net, const TrunkManifest& manifest, int threads)
      : net_(std::move(net)), preprocessor_(manifest.preprocessing), threads_(threads) {
    const int size = manifest.preprocessing.input_size;
    const int shape[4] = {1, 3, size, size};
    blob_.create(4, shape, CV_32F);
    info_.backend = Backend::opencv;
    info_.precision = Precision::fp32;
    info_.isa = opencv_isa();
    info_.algorithm = Algorithm::direct;
    info_.convolution = "direct (OpenCV dnn)";
    info_.trunk_path = manifest.trunk_path;
    info_.trunk_sha256 = manifest.sha256;
  }

  Status encode(const cv::Mat& image, float* features) noexcept override {
    if (features == nullptr) return Status::Error(StatusCode::invalid_argument, "encode: null feature buffer");
    if (Status s = preprocessor_.run(image, blob_.ptr<float>()); !s) return s;
    try {
      if (cv::getNumThreads() != threads_) cv::setNumThreads(threads_);
      net_.setInput(blob_);
      const cv::Mat out = net_.forward();  // 1x512x14x14, owned by the net and reused across frames
      if (!out.isContinuous() || out.type() != CV_32F || out.total() != static_cast<std::size_t>(kFeatureCount)) {
        return Status::Error(StatusCode::bad_trunk, "trunk produced %zu values, expected %d",
                             static_cast<std::size_t>(out.total()), kFeatureCount);
      }
      // Channel-major (512 x 196) -> region-major (196 x 512), the core's layout.
      const cv::Mat channel_major(kPool5Channels, kNumRegions, CV_32F, const_cast<float*>(out.ptr<float>()));
      cv::Mat region_major(kNumRegions, kPool5Channels, CV_32F, features);
      cv::transpose(channel_major, region_major);
      return Status::Ok();
    } catch (const cv::Exception& e) {
      return Status::Error(StatusCode::internal, "OpenCV dnn forward failed: %s", e.what());
    } catch (const std::exception& e) {
      return Status::Error(StatusCode::internal, "OpenCV dnn forward failed: %s", e.what());
    }
  }

  const EncoderInfo& info() const noexcept override { return info_; }

 private:
  cv::dnn::Net net_;
  FramePreprocessor preprocessor_;
  cv::Mat blob_;  // the preprocessed frame, 1x3xSxS
  int threads_;
  EncoderInfo info_;
};

std::string shape_text(const cv::dnn::MatShape& shape) {
  std::string text = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) text += (i ? " x " : "") + std::to_string(shape[i]);
  return text + "]";
}

// Shape inference over the whole net: catches a graph that does not end in 512x14x14 without running it.
Status check_output_shape(const cv::dnn::Net& net, const TrunkManifest& manifest) {
  const std::vector<int> outputs = net.getUnconnectedOutLayers();
  if (outputs.size() != 1) {
    return Status::Error(StatusCode::bad_trunk, "trunk %s has %zu outputs, expected 1 (pool5)",
                         manifest.trunk_path.c_str(), outputs.size());
  }
  const cv::dnn::MatShape input(manifest.input_shape.begin(), manifest.input_shape.end());
  std::vector<cv::dnn::MatShape> in_shapes, out_shapes;
  net.getLayerShapes(input, outputs[0], in_shapes, out_shapes);
  const cv::dnn::MatShape expected{1, kPool5Channels, kGridSize, kGridSize};
  if (out_shapes.size() != 1 || out_shapes[0] != expected) {
    std::string got;
    for (const auto& s : out_shapes) got += shape_text(s);
    return Status::Error(StatusCode::bad_trunk, "trunk %s maps %s to %s, expected [1 x 512 x 14 x 14] (pool5)",
                         manifest.trunk_path.c_str(), shape_text(input).c_str(), got.c_str());
  }
  return Status::Ok();
}

}  // namespace

Status open_opencv_trunk(const EncoderOptions& options, const TrunkManifest& manifest,
                         std::unique_ptr<FrameEncoder>& out) noexcept {
  out.reset();
  if (options.precision != Precision::auto_select && options.precision != Precision::fp32) {
    return Status::Error(StatusCode::unsupported, "the OpenCV dnn backend runs fp32 only, not %s (use the "
                         "onednn backend)", precision_name(options.precision));
  }
  if (options.threads < 0) {
    return Status::Error(StatusCode::invalid_argument, "threads must be >= 0, got %d", options.threads);
  }
  if (options.algorithm == Algorithm::winograd) {
    return Status::Error(StatusCode::unsupported, "the OpenCV dnn backend runs the direct convolution only, not "
                         "winograd (use the onednn backend)");
  }
  const int threads = options.threads > 0 ? options.threads : cv::getNumberOfCPUs();
  try {
    cv::dnn::Net net = cv::dnn::readNetFromONNX(manifest.trunk_path);
    if (net.empty()) {
      return Status::Error(StatusCode::bad_trunk, "trunk %s holds no network", manifest.trunk_path.c_str());
    }
    net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    if (Status s = check_output_shape(net, manifest); !s) return s;
#if defined(__GLIBC__)
    // The importer's copy of the ONNX protobuf (the 59 MB of weights once more) was freed into the heap,
    // where glibc keeps it resident; the first forward then maps its activations beside it. Give it back.
    malloc_trim(0);
#endif
    cv::setNumThreads(threads);
    out = std::make_unique<OpenCvTrunkEncoder>(std::move(net), manifest, threads);
    return Status::Ok();
  } catch (const cv::Exception& e) {
    return Status::Error(StatusCode::bad_trunk, "trunk %s cannot be loaded by OpenCV dnn (not a valid ONNX "
                         "VGG16 trunk?): %s", manifest.trunk_path.c_str(), e.err.c_str());
  } catch (const std::exception& e) {
    return Status::Error(StatusCode::bad_trunk, "trunk %s cannot be loaded: %s", manifest.trunk_path.c_str(),
                         e.what());
  }
}

}  // namespace h2rat
