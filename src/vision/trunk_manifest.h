// The trunk's manifest ("<trunk>.onnx.manifest.json", written by tools/trunk/export_vgg16_onnx.py): where the
// weights came from, the SHA-256 of the ONNX and the preprocessing every backend must apply. Reading it also
// hashes the ONNX file and refuses a file that does not match the manifest, so a backend handed a
// TrunkManifest knows the file is the one described.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "h2rat/status.h"

namespace h2rat {

// pixel (0-255, channels in channel order) -> (pixel * scale - mean[c]) / std[c], after a bilinear resize to
// input_size x input_size. mean and std are given in the tensor's channel order.
struct TrunkPreprocessing {
  bool rgb = false;  // false: tensor channels are B, G, R (Caffe/HED); true: R, G, B (torchvision)
  float scale = 1.f;
  std::array<float, 3> mean{};
  std::array<float, 3> std{1.f, 1.f, 1.f};
  int input_size = 448;
};

struct TrunkManifest {
  std::string trunk_path;     // the ONNX file
  std::string manifest_path;
  std::string name;           // e.g. "vgg16-hed-bsds500-pool5"
  std::string source;         // human-readable provenance
  std::string licence;
  std::string sha256;         // of the ONNX file, lower-case hex: recorded in the manifest AND recomputed
  std::string input_name;     // "image"
  std::string output_name;    // "pool5"
  std::vector<int> input_shape;   // {1, 3, 448, 448}
  std::vector<int> output_shape;  // {1, 512, 14, 14}
  TrunkPreprocessing preprocessing;
};

// Reads "<trunk_path>.manifest.json", validates every field (bad_trunk naming the defect), hashes trunk_path
// and checks it against the manifest's SHA-256 (bad_trunk on a mismatch: the file changed since export).
// A missing trunk or manifest is bad_trunk too, with the hint to run third_party_weights/get-vgg16-trunk.sh.
Status read_trunk_manifest(const std::string& trunk_path, TrunkManifest& out) noexcept;

// Parses a manifest's text without touching any file (no hashing): for tests and tools.
Status parse_trunk_manifest(const std::string& json_text, const std::string& manifest_path,
                            TrunkManifest& out) noexcept;

// The default trunk file name written by get-vgg16-trunk.sh.
constexpr const char* kDefaultTrunkFile = "vgg16-trunk.onnx";

// find_trunk (the public API, h2rat/vision.h) resolves EncoderOptions::trunk_path.

}  // namespace h2rat
