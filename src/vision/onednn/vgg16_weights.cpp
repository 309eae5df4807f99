#include "vision/onednn/vgg16_weights.h"

#include <array>
#include <cmath>
#include <exception>

#include <opencv2/dnn.hpp>
// all_layers.hpp (the layer classes whose parameters we check) has unused parameters in inline bodies.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#include <opencv2/dnn/all_layers.hpp>
#pragma GCC diagnostic pop

namespace h2rat::onednn {
namespace {

// VGG16's channel plan: the output width of each conv and whether a pool follows it.
constexpr std::array<int, kVggConvCount> kOutChannels = {64, 64, 128, 128, 256, 256, 256,
                                                         512, 512, 512, 512, 512, 512};
constexpr std::array<bool, kVggConvCount> kPoolAfter = {false, true,  false, true,  false, false, true,
                                                        false, false, true,  false, false, true};
constexpr int kOpenCvMaxPool = 0;  // PoolingLayer::type value of max pooling (OpenCV's MAX enumerator)

bool sizes_are(const std::vector<size_t>& v, size_t a, size_t b) { return v.size() == 2 && v[0] == a && v[1] == b; }

Status check_conv(const cv::dnn::Layer& layer, const std::string& name) {
  const auto* conv = dynamic_cast<const cv::dnn::BaseConvolutionLayer*>(&layer);
  if (conv == nullptr || !sizes_are(conv->kernel_size, 3, 3) || !sizes_are(conv->strides, 1, 1) ||
      !sizes_are(conv->pads_begin, 1, 1) || !sizes_are(conv->pads_end, 1, 1) ||
      !sizes_are(conv->dilations, 1, 1))
    return Status::Error(StatusCode::bad_trunk, "trunk layer %s is not a 3x3 stride-1 pad-1 convolution",
                         name.c_str());
  return Status::Ok();
}

Status check_pool(const cv::dnn::Layer& layer, const std::string& name) {
  const auto* pool = dynamic_cast<const cv::dnn::PoolingLayer*>(&layer);
  if (pool == nullptr || pool->type != kOpenCvMaxPool || pool->globalPooling ||
      !sizes_are(pool->kernel_size, 2, 2) || !sizes_are(pool->strides, 2, 2))
    return Status::Error(StatusCode::bad_trunk, "trunk layer %s is not a 2x2 stride-2 max pool", name.c_str());
  return Status::Ok();
}

// Copies a conv layer's blobs (weight OIHW, bias) after checking their shapes against VGG16's plan.
Status take_conv_blobs(const cv::dnn::Layer& layer, const std::string& name, int index, int in_channels,
                       VggConv& conv) {
  const int out_channels = kOutChannels[index];
  if (layer.blobs.size() != 2)
    return Status::Error(StatusCode::bad_trunk, "trunk conv %s has %zu weight tensors, expected weight and bias",
                         name.c_str(), layer.blobs.size());
  const cv::Mat& w = layer.blobs[0];
  const cv::Mat& b = layer.blobs[1];
  const bool w_ok = w.type() == CV_32F && w.dims == 4 && w.size[0] == out_channels &&
                    w.size[1] == in_channels && w.size[2] == 3 && w.size[3] == 3 && w.isContinuous();
  const bool b_ok = b.type() == CV_32F && b.total() == static_cast<size_t>(out_channels) && b.isContinuous();
  if (!w_ok || !b_ok)
    return Status::Error(StatusCode::bad_trunk,
                         "trunk conv %s (conv #%d) does not have VGG16's %dx%dx3x3 float weights and %d biases",
                         name.c_str(), index + 1, out_channels, in_channels, out_channels);
  // OpenCV names imported layers "onnx_node!<ONNX node name>"; keep the ONNX name.
  const std::string prefix = "onnx_node!";
  conv.name = name.rfind(prefix, 0) == 0 ? name.substr(prefix.size()) : name;
  conv.in_channels = in_channels;
  conv.out_channels = out_channels;
  conv.weight.assign(w.ptr<float>(), w.ptr<float>() + w.total());
  conv.bias.assign(b.ptr<float>(), b.ptr<float>() + b.total());
  conv.pool_after = kPoolAfter[index];
  for (float v : conv.weight)
    if (!std::isfinite(v)) return Status::Error(StatusCode::bad_trunk, "trunk conv %s holds NaN or Inf", name.c_str());
  for (float v : conv.bias)
    if (!std::isfinite(v)) return Status::Error(StatusCode::bad_trunk, "trunk conv %s holds NaN or Inf", name.c_str());
  return Status::Ok();
}

Status walk_layers(cv::dnn::Net& net, std::vector<VggConv>& convs) {
  int in_channels = 3;
  bool expect_pool = false;  // true right after a conv whose ReLU must be followed by a pool
  int pools = 0;
  for (const cv::String& name : net.getLayerNames()) {
    const cv::Ptr<cv::dnn::Layer> layer = net.getLayer(name);
    const std::string& type = layer->type;
    const int index = static_cast<int>(convs.size());
    if (type == "Convolution") {
      if (index >= kVggConvCount || expect_pool)
        return Status::Error(StatusCode::bad_trunk, "trunk has an unexpected convolution %s", name.c_str());
      if (Status st = check_conv(*layer, name); !st) return st;
      VggConv conv;
      if (Status st = take_conv_blobs(*layer, name, index, in_channels, conv); !st) return st;
      in_channels = conv.out_channels;
      convs.push_back(std::move(conv));
    } else if (type == "ReLU") {
      if (index == 0) return Status::Error(StatusCode::bad_trunk, "trunk starts with a ReLU (%s)", name.c_str());
      expect_pool = kPoolAfter[index - 1];
    } else if (type == "Pooling") {
      if (!expect_pool)
        return Status::Error(StatusCode::bad_trunk, "trunk has a pool (%s) where VGG16 has none", name.c_str());
      if (Status st = check_pool(*layer, name); !st) return st;
      expect_pool = false;
      ++pools;
    } else if (type == "Identity") {
      continue;  // an output rename (exporters add one): computes nothing
    } else {
      return Status::Error(StatusCode::bad_trunk,
                           "trunk layer %s has type %s; the oneDNN backend runs only VGG16's conv/ReLU/max-pool",
                           name.c_str(), type.c_str());
    }
  }
  if (convs.size() != kVggConvCount || pools != kVggPoolCount || expect_pool)
    return Status::Error(StatusCode::bad_trunk, "trunk has %zu convolutions and %d pools, VGG16 has %d and %d",
                         convs.size(), pools, kVggConvCount, kVggPoolCount);
  return Status::Ok();
}

}  // namespace

Status read_vgg16_convs(const std::string& onnx_path, std::vector<VggConv>& out) noexcept {
  try {
    cv::dnn::Net net = cv::dnn::readNetFromONNX(onnx_path);
    if (net.empty()) return Status::Error(StatusCode::bad_trunk, "%s: not a readable ONNX trunk", onnx_path.c_str());
    std::vector<VggConv> convs;
    if (Status st = walk_layers(net, convs); !st) return st;
    out = std::move(convs);
    return Status::Ok();
  } catch (const cv::Exception& e) {
    return Status::Error(StatusCode::bad_trunk, "%s: OpenCV cannot read the ONNX trunk: %s", onnx_path.c_str(),
                         e.err.c_str());
  } catch (const std::exception& e) {
    return Status::Error(StatusCode::bad_trunk, "%s: cannot read the trunk: %s", onnx_path.c_str(), e.what());
  }
}

}  // namespace h2rat::onednn
