// Test helper: builds h2rat safetensors files in memory (valid ones with seeded random weights, and the raw
// pieces to damage them), independently of the reader under test.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "h2rat/h2rat.h"

namespace h2rat::testing {

struct TensorSpec {
  std::string name;
  std::vector<std::int64_t> shape;
  std::vector<float> values;
  std::string dtype = "F32";  // F32, F16 (round to nearest even) or BF16 (truncating)
};

inline std::uint16_t float_to_half(float f) {
  std::uint32_t x;
  std::memcpy(&x, &f, 4);
  const std::uint32_t sign = (x >> 16) & 0x8000u;
  const int exponent = static_cast<int>((x >> 23) & 0xff) - 127 + 15;
  std::uint32_t mantissa = x & 0x7fffffu;
  if (((x >> 23) & 0xff) == 0xff) return static_cast<std::uint16_t>(sign | 0x7c00u | (mantissa ? 0x200u : 0));
  if (exponent >= 31) return static_cast<std::uint16_t>(sign | 0x7c00u);
  if (exponent <= 0) {
    if (exponent < -10) return static_cast<std::uint16_t>(sign);
    mantissa |= 0x800000u;
    const int shift = 14 - exponent;
    std::uint32_t half = mantissa >> shift;
    const std::uint32_t rest = mantissa & ((1u << shift) - 1), halfway = 1u << (shift - 1);
    if (rest > halfway || (rest == halfway && (half & 1))) ++half;
    return static_cast<std::uint16_t>(sign | half);
  }
  std::uint32_t half = sign | static_cast<std::uint32_t>(exponent) << 10 | (mantissa >> 13);
  const std::uint32_t rest = mantissa & 0x1fffu;
  if (rest > 0x1000u || (rest == 0x1000u && (half & 1))) ++half;
  return static_cast<std::uint16_t>(half);
}

inline std::vector<std::uint8_t> tensor_bytes(const TensorSpec& t) {
  std::vector<std::uint8_t> out;
  for (float v : t.values) {
    std::uint32_t bits;
    std::memcpy(&bits, &v, 4);
    if (t.dtype == "F32") {
      for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
    } else {
      const std::uint16_t h = t.dtype == "F16" ? float_to_half(v) : static_cast<std::uint16_t>(bits >> 16);
      out.push_back(static_cast<std::uint8_t>(h & 0xff));
      out.push_back(static_cast<std::uint8_t>(h >> 8));
    }
  }
  return out;
}

// length (8 bytes LE) + header + data.
inline std::vector<std::uint8_t> assemble_file(const std::string& header, const std::vector<std::uint8_t>& data) {
  std::vector<std::uint8_t> out(8);
  const std::uint64_t n = header.size();
  for (int i = 0; i < 8; ++i) out[i] = static_cast<std::uint8_t>(n >> (8 * i));
  out.insert(out.end(), header.begin(), header.end());
  out.insert(out.end(), data.begin(), data.end());
  return out;
}

// Tensors laid out contiguously in the given order.
inline std::vector<std::uint8_t> safetensors_file(const std::vector<TensorSpec>& tensors,
                                                  const std::map<std::string, std::string>& metadata = {}) {
  nlohmann::ordered_json header = nlohmann::ordered_json::object();
  if (!metadata.empty()) header["__metadata__"] = metadata;
  std::vector<std::uint8_t> data;
  for (const TensorSpec& t : tensors) {
    const std::vector<std::uint8_t> bytes = tensor_bytes(t);
    header[t.name] = {{"dtype", t.dtype}, {"shape", t.shape}, {"data_offsets", {data.size(), data.size() + bytes.size()}}};
    data.insert(data.end(), bytes.begin(), bytes.end());
  }
  return assemble_file(header.dump(), data);
}

// A complete, valid model description with seeded random weights.
struct ModelSpec {
  ModelDims dims;
  std::vector<std::string> vocabulary;
  std::vector<TensorSpec> tensors;
  std::map<std::string, std::string> metadata;

  TensorSpec* find(const std::string& name) {
    for (TensorSpec& t : tensors)
      if (t.name == name) return &t;
    return nullptr;
  }
  void erase(const std::string& name) {
    for (auto it = tensors.begin(); it != tensors.end(); ++it)
      if (it->name == name) {
        tensors.erase(it);
        return;
      }
  }
  void set_vocabulary(const std::vector<std::string>& words) {
    vocabulary = words;
    metadata["h2rat.vocabulary"] = nlohmann::json(words).dump();
  }
  std::vector<std::uint8_t> bytes() const { return safetensors_file(tensors, metadata); }
};

// Words the tokenizer keeps as they are: "qa", "qb", ... then "qaa"...
inline std::string synthetic_word(int i) {
  std::string w = "q";
  do {
    w += static_cast<char>('a' + i % 26);
    i /= 26;
  } while (i > 0);
  return w;
}

inline ModelSpec random_model(ModelDims dims, std::uint32_t seed = 7, std::vector<std::string> words = {}) {
  ModelSpec m;
  m.dims = dims;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uniform(-1.f, 1.f);
  auto add = [&](const std::string& name, std::vector<std::int64_t> shape, float scale) {
    TensorSpec t{name, shape, {}};
    std::int64_t n = 1;
    for (auto d : shape) n *= d;
    t.values.resize(static_cast<std::size_t>(n));
    for (float& v : t.values) v = scale * uniform(rng);
    m.tensors.push_back(std::move(t));
  };
  const std::int64_t V = dims.vocab_size, E = dims.embed_dim, H = dims.hidden_dim, K = dims.attention_dim;
  const float sh = 1.f / std::sqrt(static_cast<float>(H)), sk = 1.f / std::sqrt(static_cast<float>(K));
  add("embedding.weight", {V, E}, 1.f);
  add("lstm.weight_ih_l0", {4 * H, E}, sh);
  add("lstm.weight_hh_l0", {4 * H, H}, sh);
  add("lstm.bias_ih_l0", {4 * H}, sh);
  add("lstm.bias_hh_l0", {4 * H}, sh);
  add("image_proj.weight", {H, kFeatureChannels}, 1.f / std::sqrt(512.f));
  add("image_proj.bias", {H}, 0.05f);
  for (int l = 0; l < 2; ++l) {
    const std::string p = "attention." + std::to_string(l) + ".";
    add(p + "image.weight", {K, H}, sh);
    add(p + "reminder.weight", {K, H}, sh);
    add(p + "reminder.bias", {K}, sh);
    add(p + "score.weight", {1, K}, 3.f * sk);
    add(p + "score.bias", {1}, sk);
    if (dims.position) add(p + "position", {kNumRegions, K}, 0.5f);
    if (dims.context_kernel) add(p + "context.weight", {1, K, dims.context_kernel, dims.context_kernel}, sk);
  }
  add("answer.weight", {kNumTypes, H}, 2.f * sh);
  add("answer.bias", {kNumTypes}, sh);

  if (words.empty()) {
    words = {"<pad>", "<unk>"};
    for (int i = 2; i < dims.vocab_size; ++i) words.push_back(synthetic_word(i - 2));
  }
  m.set_vocabulary(words);
  m.metadata["h2rat.format_version"] = "1";
  m.metadata["h2rat.classes"] = R"(["wrong_action","wrong_pose","wrong_region","wrong_spatial_relation"])";
  nlohmann::json j{{"vocab_size", dims.vocab_size},
                   {"embed_dim", dims.embed_dim},
                   {"hidden_dim", dims.hidden_dim},
                   {"attention_dim", dims.attention_dim},
                   {"num_layers", 2}};
  if (dims.context_kernel) j["context_kernel"] = dims.context_kernel;
  if (dims.position) j["position"] = dims.position;
  m.metadata["h2rat.dims"] = j.dump();
  m.metadata["h2rat.trunk_sha256"] = std::string(64, 'a');
  return m;
}

inline ModelDims small_dims() {
  ModelDims d;
  d.vocab_size = 12;
  d.embed_dim = 8;
  d.hidden_dim = 16;
  d.attention_dim = 12;
  return d;
}

// Seeded VGG-like features: non-negative (ReLU then max-pool), about half of them zero.
inline std::vector<float> random_features(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.f, 1.f);
  std::vector<float> f(kFeatureCount);
  for (float& v : f) v = std::max(0.f, normal(rng));
  return f;
}

}  // namespace h2rat::testing
