// Reading and validating the trunk manifest; finding the trunk file.
#include "vision/trunk_manifest.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "h2rat/vision.h"
#include "io/sha256.h"

namespace h2rat {
namespace {

constexpr const char* kManifestFormat = "h2rat-trunk-manifest/1";
constexpr const char* kGetScriptHint = "run third_party_weights/get-vgg16-trunk.sh";

using nlohmann::json;

bool is_lower_hex_sha256(const std::string& s) {
  if (s.size() != 64) return false;
  for (char c : s) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

bool is_regular_file(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}

// Reads a JSON array of exactly `count` numbers (count < 0: any length) into out.
template <typename T>
bool read_numbers(const json& j, int count, std::vector<T>& out) {
  if (!j.is_array() || (count >= 0 && static_cast<int>(j.size()) != count)) return false;
  out.clear();
  for (const auto& v : j) {
    if (!v.is_number()) return false;
    const double d = v.get<double>();
    if (!std::isfinite(d)) return false;
    out.push_back(static_cast<T>(d));
  }
  return true;
}

Status invalid(const std::string& path, const char* what) {
  return Status::Error(StatusCode::bad_trunk, "trunk manifest %s: %s", path.c_str(), what);
}

Status parse_preprocessing(const json& p, const std::string& path, TrunkPreprocessing& out) {
  if (!p.is_object()) return invalid(path, "no \"preprocessing\" object");
  const std::string order = p.value("channel_order", "");
  if (order != "BGR" && order != "RGB") return invalid(path, "preprocessing.channel_order must be BGR or RGB");
  out.rgb = order == "RGB";
  if (!p.contains("scale") || !p["scale"].is_number()) return invalid(path, "preprocessing.scale missing");
  out.scale = p["scale"].get<float>();
  if (!std::isfinite(out.scale) || out.scale <= 0.f) return invalid(path, "preprocessing.scale must be > 0");
  std::vector<float> mean, stdev;
  if (!p.contains("mean") || !read_numbers(p["mean"], 3, mean)) {
    return invalid(path, "preprocessing.mean must be 3 finite numbers");
  }
  if (!p.contains("std") || !read_numbers(p["std"], 3, stdev)) {
    return invalid(path, "preprocessing.std must be 3 finite numbers");
  }
  for (int c = 0; c < 3; ++c) {
    if (stdev[c] == 0.f) return invalid(path, "preprocessing.std must not contain 0");
    out.mean[c] = mean[c];
    out.std[c] = stdev[c];
  }
  if (!p.contains("input_size") || !p["input_size"].is_number_integer()) {
    return invalid(path, "preprocessing.input_size missing");
  }
  out.input_size = p["input_size"].get<int>();
  if (out.input_size < 32 || out.input_size > 4096) return invalid(path, "preprocessing.input_size out of range");
  if (p.value("layout", "NCHW") != "NCHW") return invalid(path, "preprocessing.layout must be NCHW");
  if (p.value("resize", "bilinear") != "bilinear") return invalid(path, "preprocessing.resize must be bilinear");
  return Status::Ok();
}

Status parse_onnx_section(const json& o, const std::string& path, TrunkManifest& out) {
  if (!o.is_object()) return invalid(path, "no \"onnx\" object");
  out.sha256 = o.value("sha256", "");
  if (!is_lower_hex_sha256(out.sha256)) return invalid(path, "onnx.sha256 is not 64 lower-case hex digits");
  out.input_name = o.value("input", "");
  out.output_name = o.value("output", "");
  if (out.input_name.empty() || out.output_name.empty()) return invalid(path, "onnx.input / onnx.output missing");
  if (!o.contains("input_shape") || !read_numbers(o["input_shape"], 4, out.input_shape)) {
    return invalid(path, "onnx.input_shape must be 4 numbers");
  }
  if (!o.contains("output_shape") || !read_numbers(o["output_shape"], 4, out.output_shape)) {
    return invalid(path, "onnx.output_shape must be 4 numbers");
  }
  return Status::Ok();
}

}  // namespace

Status parse_trunk_manifest(const std::string& json_text, const std::string& manifest_path,
                            TrunkManifest& out) noexcept {
  try {
    const json j = json::parse(json_text, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded() || !j.is_object()) return invalid(manifest_path, "not a JSON object");
    if (j.value("format", "") != kManifestFormat) {
      return invalid(manifest_path, "\"format\" is not h2rat-trunk-manifest/1");
    }
    TrunkManifest m;
    m.manifest_path = manifest_path;
    m.name = j.value("name", "");
    m.licence = j.value("licence", "");
    if (j.contains("source") && j["source"].is_object()) m.source = j["source"].value("description", "");
    if (Status s = parse_onnx_section(j.value("onnx", json()), manifest_path, m); !s) return s;
    if (Status s = parse_preprocessing(j.value("preprocessing", json()), manifest_path, m.preprocessing); !s) {
      return s;
    }
    const int size = m.preprocessing.input_size;
    if (m.input_shape != std::vector<int>{1, 3, size, size}) {
      return invalid(manifest_path, "onnx.input_shape is not [1, 3, input_size, input_size]");
    }
    // The H2R-AT head reads exactly VGG16 pool5: 512 channels on a 14x14 grid.
    if (m.output_shape != std::vector<int>{1, 512, 14, 14}) {
      return invalid(manifest_path, "onnx.output_shape is not [1, 512, 14, 14] (VGG16 pool5)");
    }
    out = std::move(m);
    return Status::Ok();
  } catch (const std::exception& e) {
    return Status::Error(StatusCode::bad_trunk, "trunk manifest %s: %s", manifest_path.c_str(), e.what());
  }
}

Status read_trunk_manifest(const std::string& trunk_path, TrunkManifest& out) noexcept {
  try {
    if (!is_regular_file(trunk_path)) {
      return Status::Error(StatusCode::bad_trunk, "trunk %s does not exist or is not a file (%s)", trunk_path.c_str(),
                           kGetScriptHint);
    }
    const std::string manifest_path = trunk_path + ".manifest.json";
    std::ifstream in(manifest_path, std::ios::binary);
    if (!in) {
      return Status::Error(StatusCode::bad_trunk, "no manifest %s beside the trunk (%s)", manifest_path.c_str(),
                           kGetScriptHint);
    }
    std::ostringstream text;
    text << in.rdbuf();
    TrunkManifest m;
    if (Status s = parse_trunk_manifest(text.str(), manifest_path, m); !s) return s;
    m.trunk_path = trunk_path;
    std::string actual;
    if (Status s = sha256_file(trunk_path, actual); !s) {
      return Status::Error(StatusCode::bad_trunk, "trunk: %s", s.message());
    }
    if (actual != m.sha256) {
      return Status::Error(StatusCode::bad_trunk, "trunk %s has SHA-256 %.16s..., its manifest says %.16s...: "
                           "the file changed since export (%s)", trunk_path.c_str(), actual.c_str(),
                           m.sha256.c_str(), kGetScriptHint);
    }
    out = std::move(m);
    return Status::Ok();
  } catch (const std::exception& e) {
    return Status::Error(StatusCode::bad_trunk, "trunk %s: %s", trunk_path.c_str(), e.what());
  }
}

Status find_trunk(const std::string& requested, std::string& path) noexcept {
  try {
    if (!requested.empty()) {
      path = requested;
      return Status::Ok();
    }
    if (const char* env = std::getenv("H2RAT_TRUNK"); env && *env) {
      path = env;
      if (!is_regular_file(path)) {
        return Status::Error(StatusCode::bad_trunk, "H2RAT_TRUNK=%s does not exist", env);
      }
      return Status::Ok();
    }
    const std::string file = kDefaultTrunkFile;
    const std::string candidates[] = {
        "third_party_weights/" + file,
        std::string(H2RAT_SOURCE_DIR) + "/third_party_weights/" + file,
        std::string(H2RAT_INSTALL_DATADIR) + "/third_party_weights/" + file,
        std::string(H2RAT_INSTALL_DATADIR) + "/" + file,
    };
    for (const auto& c : candidates) {
      if (is_regular_file(c)) {
        path = c;
        return Status::Ok();
      }
    }
    return Status::Error(StatusCode::bad_trunk, "no VGG16 trunk: give its path or set H2RAT_TRUNK, or %s (searched "
                         "./third_party_weights, %s/third_party_weights, %s)", kGetScriptHint, H2RAT_SOURCE_DIR,
                         H2RAT_INSTALL_DATADIR);
  } catch (const std::exception& e) {
    return Status::Error(StatusCode::internal, "find_trunk: %s", e.what());
  }
}

}  // namespace h2rat
