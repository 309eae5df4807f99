#include "vision/onednn/int8_calibration.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "vision/preprocess.h"
#include "vision/trunk_manifest.h"

namespace h2rat::onednn {

std::string int8_calibration_path(const std::string& trunk_path) { return h2rat::int8_calibration_path(trunk_path); }

Status read_int8_calibration(const std::string& path, const std::string& trunk_sha256,
                             Int8Calibration& out) noexcept {
  std::ifstream in(path);
  if (!in)
    return Status::Error(StatusCode::not_found,
                         "no int8 calibration %s: make it with h2rat_calibrate (h2rat::calibrate_int8)",
                         path.c_str());
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    if (j.value("format", "") != kCalibrationFormat)
      return Status::Error(StatusCode::bad_trunk, "%s: not an %s file", path.c_str(), kCalibrationFormat);
    Int8Calibration c;
    c.trunk_sha256 = j.at("trunk_sha256").get<std::string>();
    if (c.trunk_sha256 != trunk_sha256)
      return Status::Error(StatusCode::bad_trunk,
                           "%s was made for trunk %.12s..., this trunk is %.12s...: recalibrate with h2rat_calibrate",
                           path.c_str(), c.trunk_sha256.c_str(), trunk_sha256.c_str());
    c.frames = j.value("frames", "");
    c.images = j.value("images", std::vector<std::string>{});
    const nlohmann::json& layers = j.at("layers");
    if (!layers.is_array() || layers.size() != kVggConvCount)
      return Status::Error(StatusCode::bad_trunk, "%s: expected %d layers", path.c_str(), kVggConvCount);
    for (int i = 0; i < kVggConvCount; ++i) {
      c.layers.push_back(layers[i].at("name").get<std::string>());
      const float m = layers[i].at("clip").get<float>();
      c.observed_max[i] = layers[i].value("observed_max", 0.f);
      if (!std::isfinite(m) || m <= 0.f)
        return Status::Error(StatusCode::bad_trunk, "%s: layer %s has range %g (must be finite and > 0)",
                             path.c_str(), c.layers.back().c_str(), m);
      c.ranges.conv_output_max[i] = m;
    }
    out = std::move(c);
    return Status::Ok();
  } catch (const std::exception& e) {
    return Status::Error(StatusCode::bad_trunk, "%s: malformed int8 calibration: %s", path.c_str(), e.what());
  }
}

Status write_int8_calibration(const std::string& path, const Int8Calibration& c) noexcept {
  try {
    nlohmann::json j;
    j["format"] = kCalibrationFormat;
    j["trunk_sha256"] = c.trunk_sha256;
    j["method"] =
        "per conv: the clip of its ReLU output that minimizes the u8 quantization's squared error over a "
        "2048-bin histogram of the frames' activations (fp32 oneDNN trunk, manifest preprocessing); the int8 graph "
        "maps [0, clip] to u8 [0, 255]; weights are quantized per output channel at load";
    j["frames"] = c.frames;
    j["images"] = c.images;
    nlohmann::json layers = nlohmann::json::array();
    for (int i = 0; i < kVggConvCount; ++i)
      layers.push_back({{"name", i < static_cast<int>(c.layers.size()) ? c.layers[i] : std::string()},
                        {"clip", c.ranges.conv_output_max[i]},
                        {"observed_max", c.observed_max[i]}});
    j["layers"] = layers;
    std::ofstream outf(path);
    if (!outf) return Status::Error(StatusCode::io_error, "cannot write %s", path.c_str());
    outf << j.dump(2) << "\n";
    if (!outf) return Status::Error(StatusCode::io_error, "writing %s failed", path.c_str());
    return Status::Ok();
  } catch (const std::exception& e) {
    return Status::Error(StatusCode::internal, "writing %s: %s", path.c_str(), e.what());
  }
}

namespace {

// Pass 1: the largest ReLU output of each conv over all frames.
class MaxObserver final : public ActivationObserver {
 public:
  std::array<float, kVggConvCount> max{};
  void observe(int conv, const float* data, size_t n) override {
    float m = max[conv];
    for (size_t i = 0; i < n; ++i) m = std::max(m, data[i]);
    max[conv] = m;
  }
};

// Pass 2: a histogram of each conv's positive outputs over [0, max] (exact zeros, most of a ReLU's output,
// are exact in u8 too, so they are left out).
constexpr int kBins = 2048;
class HistogramObserver final : public ActivationObserver {
 public:
  explicit HistogramObserver(const std::array<float, kVggConvCount>& max) : max_(max) {
    for (auto& h : counts) h.assign(kBins, 0);
  }
  std::array<std::vector<double>, kVggConvCount> counts;
  void observe(int conv, const float* data, size_t n) override {
    const float to_bin = max_[conv] > 0.f ? kBins / max_[conv] : 0.f;
    std::vector<double>& h = counts[conv];
    for (size_t i = 0; i < n; ++i)
      if (data[i] > 0.f) h[std::min(kBins - 1, static_cast<int>(data[i] * to_bin))] += 1;
  }

 private:
  std::array<float, kVggConvCount> max_;
};

// The clip c minimizing the expected squared error of u8 quantization over the histogram: values above c
// lose (x - c)^2, values below get rounding noise (c / 255)^2 / 12. Plain max calibration lets a few rare
// large activations spend most of the 255 levels; VGG's activations are heavy-tailed.
float mse_optimal_clip(const std::vector<double>& counts, float max) {
  if (max <= 0.f) return 1e-6f;
  const double width = static_cast<double>(max) / kBins;
  double best_error = -1, best_clip = max;
  for (int j = kBins / 32; j < kBins; ++j) {
    const double clip = (j + 1) * width;
    double below = 0, clipped = 0;
    for (int b = 0; b <= j; ++b) below += counts[b];
    for (int b = j + 1; b < kBins; ++b) {
      const double over = (b + 0.5) * width - clip;
      clipped += counts[b] * over * over;
    }
    const double step = clip / 255.0;
    const double error = clipped + below * step * step / 12.0;
    if (best_error < 0 || error < best_error) {
      best_error = error;
      best_clip = clip;
    }
  }
  return static_cast<float>(best_clip);
}

}  // namespace

Status calibrate_int8(const EncoderOptions& options, const std::vector<std::string>& image_paths,
                      const std::string& frames_description, Int8Calibration& out,
                      const std::function<void(int, int)>& progress) noexcept {
  if (image_paths.empty()) return Status::Error(StatusCode::invalid_argument, "calibration needs at least one image");
  try {
    std::string trunk;
    if (Status st = find_trunk(options.trunk_path, trunk); !st) return st;
    TrunkManifest manifest;
    if (Status st = read_trunk_manifest(trunk, manifest); !st) return st;
    std::vector<VggConv> convs;
    if (Status st = read_vgg16_convs(manifest.trunk_path, convs); !st) return st;
    std::unique_ptr<Vgg16Graph> graph;
    if (Status st = Vgg16Graph::build(convs, GraphPrecision::fp32, nullptr, options.threads, graph); !st) return st;
    FramePreprocessor preprocessor(manifest.preprocessing);
    if (preprocessor.input_size() != kFrameSize)
      return Status::Error(StatusCode::bad_trunk, "the oneDNN trunk needs a %d input, the manifest says %d",
                           kFrameSize, preprocessor.input_size());
    // Preprocess every frame once; both passes run the trunk on the same inputs.
    const int n = static_cast<int>(image_paths.size());
    std::vector<std::vector<float>> inputs;
    for (const std::string& path : image_paths) {
      const cv::Mat image = cv::imread(path, cv::IMREAD_UNCHANGED);
      if (image.empty()) return Status::Error(StatusCode::bad_image, "cannot read image %s", path.c_str());
      std::vector<float> input(preprocessor.output_count());
      if (Status st = preprocessor.run(image, input.data()); !st)
        return Status::Error(st.code(), "%s: %s", path.c_str(), st.message());
      inputs.push_back(std::move(input));
    }
    std::vector<float> features(kFeatureCount);
    auto run_all = [&](ActivationObserver& observer, int pass) -> Status {
      for (int i = 0; i < n; ++i) {
        std::copy(inputs[i].begin(), inputs[i].end(), graph->input());
        if (Status st = graph->run_observed(features.data(), observer); !st) return st;
        if (progress) progress(pass * n + i + 1, 2 * n);
      }
      return Status::Ok();
    };
    MaxObserver maxima;
    if (Status st = run_all(maxima, 0); !st) return st;
    HistogramObserver histograms(maxima.max);
    if (Status st = run_all(histograms, 1); !st) return st;

    Int8Calibration c;
    c.trunk_sha256 = manifest.sha256;
    c.frames = frames_description;
    c.images = image_paths;
    for (int i = 0; i < kVggConvCount; ++i) {
      c.layers.push_back(convs[i].name);
      c.observed_max[i] = maxima.max[i];
      c.ranges.conv_output_max[i] = mse_optimal_clip(histograms.counts[i], maxima.max[i]);
    }
    out = std::move(c);
    return Status::Ok();
  } catch (const std::exception& e) {
    return Status::Error(StatusCode::internal, "calibration failed: %s", e.what());
  }
}

}  // namespace h2rat::onednn
