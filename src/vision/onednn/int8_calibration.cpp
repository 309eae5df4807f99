#include "vision/onednn/int8_calibration.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "vision/preprocess.h"
#include "vision/trunk_manifest.h"

namespace h2rat::onednn {

std::string int8_calibration_path(const std::string& trunk_path) { return trunk_path + ".int8-calibration.json"; }

Status read_int8_calibration(const std::string& path, const std::string& trunk_sha256,
                             Int8Calibration& out) noexcept {
  std::ifstream in(path);
  if (!in)
    return Status::Error(StatusCode::not_found,
                         "no int8 calibration %s: make it with h2rat_calibrate --trunk <trunk> <images...>",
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
      const float m = layers[i].at("relu_output_max").get<float>();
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
        "per conv: the largest ReLU output over the frames (fp32 oneDNN trunk, manifest preprocessing); the int8 "
        "graph maps [0, max] to u8 [0, 255]; weights are quantized per output channel at load";
    j["frames"] = c.frames;
    j["images"] = c.images;
    nlohmann::json layers = nlohmann::json::array();
    for (int i = 0; i < kVggConvCount; ++i)
      layers.push_back({{"name", i < static_cast<int>(c.layers.size()) ? c.layers[i] : std::string()},
                        {"relu_output_max", c.ranges.conv_output_max[i]}});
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
    Int8Calibration c;
    c.trunk_sha256 = manifest.sha256;
    c.frames = frames_description;
    for (const VggConv& conv : convs) c.layers.push_back(conv.name);
    std::vector<float> features(kFeatureCount);
    const int n = static_cast<int>(image_paths.size());
    for (int i = 0; i < n; ++i) {
      const cv::Mat image = cv::imread(image_paths[i], cv::IMREAD_UNCHANGED);
      if (image.empty()) return Status::Error(StatusCode::bad_image, "cannot read image %s", image_paths[i].c_str());
      if (Status st = preprocessor.run(image, graph->input()); !st)
        return Status::Error(st.code(), "%s: %s", image_paths[i].c_str(), st.message());
      if (Status st = graph->run_recording_ranges(features.data(), c.ranges); !st) return st;
      c.images.push_back(image_paths[i]);
      if (progress) progress(i + 1, n);
    }
    out = std::move(c);
    return Status::Ok();
  } catch (const std::exception& e) {
    return Status::Error(StatusCode::internal, "calibration failed: %s", e.what());
  }
}

}  // namespace h2rat::onednn
