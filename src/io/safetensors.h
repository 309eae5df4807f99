// A strict safetensors reader (https://huggingface.co/docs/safetensors, format as documented in
// docs/model-format.md): 8-byte little-endian header length N, N bytes of JSON header, then the data section.
// Every defect of an untrusted file becomes a specific Status (which tensor, what is wrong); nothing here
// throws, and every size computation is overflow-checked before it is trusted.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "h2rat/status.h"

namespace h2rat::io {

// Largest JSON header accepted. Real h2rat headers are a few hundred KiB (the vocabulary dominates); the cap
// keeps a hostile length field from making us allocate gigabytes before we have seen a single byte of JSON.
constexpr std::uint64_t kMaxHeaderBytes = 100ull << 20;  // 100 MiB
// Largest tensor rank accepted (h2rat uses rank 1 and 2).
constexpr int kMaxRank = 8;

// Storage types h2rat converts to float at load time.
enum class DType { f32, f16, bf16 };
const char* dtype_name(DType t) noexcept;

struct Tensor {
  std::string name;
  std::vector<std::int64_t> shape;
  DType stored = DType::f32;   // as it was in the file
  std::vector<float> values;   // row-major (C order), converted from `stored`
  std::int64_t element_count() const noexcept;
};

struct TensorFile {
  std::vector<Tensor> tensors;                  // sorted by data offset (= file order)
  std::map<std::string, std::string> metadata;  // the optional "__metadata__" object
  const Tensor* find(std::string_view name) const noexcept;
};

// Parses a complete safetensors image held in memory. Codes: bad_model_file for any format defect.
Status parse_safetensors(const void* data, std::size_t size, TensorFile& out) noexcept;
// Reads and parses a file. Codes: not_found (missing/unopenable), io_error (read failure), bad_model_file.
Status read_safetensors(const std::string& path, TensorFile& out) noexcept;

// Conversions used by the reader (exposed for tests).
float half_to_float(std::uint16_t bits) noexcept;
float bfloat16_to_float(std::uint16_t bits) noexcept;

}  // namespace h2rat::io
