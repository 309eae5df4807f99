// Strict safetensors reader; see safetensors.h and docs/model-format.md.
#include "io/safetensors.h"

#include <algorithm>
#include <cstdarg>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>
#include <new>
#include <set>

#include <nlohmann/json.hpp>

namespace h2rat::io {
namespace {

using json = nlohmann::json;

// The header is {"name": {"dtype", "shape": [..], "data_offsets": [..]}, "__metadata__": {..}}: three levels.
// Anything deeper is not a safetensors header, and refusing it before parsing keeps a hostile file from
// building a pathologically nested document.
constexpr int kMaxJsonDepth = 3;

struct DTypeInfo {
  const char* name;
  int bytes;
  bool supported;
  DType type;
};

// Every dtype the safetensors format defines; only the floating ones h2rat stores are supported.
constexpr DTypeInfo kDTypes[] = {
    {"F32", 4, true, DType::f32},   {"F16", 2, true, DType::f16},   {"BF16", 2, true, DType::bf16},
    {"F64", 8, false, DType::f32},  {"I64", 8, false, DType::f32},  {"U64", 8, false, DType::f32},
    {"I32", 4, false, DType::f32},  {"U32", 4, false, DType::f32},  {"I16", 2, false, DType::f32},
    {"U16", 2, false, DType::f32},  {"I8", 1, false, DType::f32},   {"U8", 1, false, DType::f32},
    {"BOOL", 1, false, DType::f32}, {"F8_E4M3", 1, false, DType::f32}, {"F8_E5M2", 1, false, DType::f32},
};

const DTypeInfo* find_dtype(const std::string& name) {
  for (const auto& d : kDTypes)
    if (name == d.name) return &d;
  return nullptr;
}

std::uint64_t read_le64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

// Deepest bracket nesting outside strings; -1 when a string is unterminated (the JSON parser reports that).
int json_nesting_depth(const char* text, std::size_t size) {
  int depth = 0, deepest = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < size; ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '{' || c == '[') {
      deepest = std::max(deepest, ++depth);
    } else if (c == '}' || c == ']') {
      --depth;
    }
  }
  return deepest;
}

std::string shape_text(const std::vector<std::int64_t>& shape) {
  std::string s = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i) s += ",";
    s += std::to_string(shape[i]);
  }
  return s + "]";
}

// A header entry before its bytes are looked at.
struct Entry {
  std::string name;
  const DTypeInfo* dtype = nullptr;
  std::vector<std::int64_t> shape;
  std::uint64_t begin = 0, end = 0;
};

Status bad(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
Status bad(const char* fmt, ...) {
  char buffer[240];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buffer, sizeof(buffer), fmt, args);
  va_end(args);
  return Status::Error(StatusCode::bad_model_file, "safetensors: %s", buffer);
}

bool as_u64(const json& j, std::uint64_t& out) {
  if (j.is_number_unsigned()) {
    out = j.get<std::uint64_t>();
    return true;
  }
  if (j.is_number_integer() && j.get<std::int64_t>() >= 0) {
    out = static_cast<std::uint64_t>(j.get<std::int64_t>());
    return true;
  }
  return false;
}

Status parse_entry(const std::string& name, const json& spec, Entry& e) {
  e.name = name;
  const char* n = name.c_str();
  if (name.empty()) return bad("a tensor has an empty name");
  if (!spec.is_object()) return bad("tensor '%s': header entry is not an object", n);
  for (const auto& item : spec.items()) {
    const std::string& key = item.key();
    if (key != "dtype" && key != "shape" && key != "data_offsets")
      return bad("tensor '%s': unknown header field '%.40s'", n, key.c_str());
  }
  if (!spec.contains("dtype") || !spec["dtype"].is_string())
    return bad("tensor '%s': missing or non-string \"dtype\"", n);
  if (!spec.contains("shape") || !spec["shape"].is_array())
    return bad("tensor '%s': missing or non-array \"shape\"", n);
  if (!spec.contains("data_offsets") || !spec["data_offsets"].is_array())
    return bad("tensor '%s': missing or non-array \"data_offsets\"", n);

  const std::string dtype = spec["dtype"].get<std::string>();
  e.dtype = find_dtype(dtype);
  if (!e.dtype) return bad("tensor '%s': unknown dtype '%.20s'", n, dtype.c_str());
  if (!e.dtype->supported)
    return bad("tensor '%s': dtype %s is not supported (h2rat reads F32, F16, BF16)", n, e.dtype->name);

  const json& shape = spec["shape"];
  if (shape.size() > static_cast<std::size_t>(kMaxRank))
    return bad("tensor '%s': rank %zu exceeds the limit of %d", n, shape.size(), kMaxRank);
  for (const json& dim : shape) {
    std::uint64_t d = 0;
    if (!as_u64(dim, d) || d > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
      return bad("tensor '%s': shape entries must be non-negative integers", n);
    e.shape.push_back(static_cast<std::int64_t>(d));
  }

  const json& offsets = spec["data_offsets"];
  if (offsets.size() != 2 || !as_u64(offsets[0], e.begin) || !as_u64(offsets[1], e.end))
    return bad("tensor '%s': data_offsets must be two non-negative integers [begin, end]", n);
  if (e.end < e.begin)
    return bad("tensor '%s': data_offsets [%llu, %llu] end before they begin", n,
               static_cast<unsigned long long>(e.begin), static_cast<unsigned long long>(e.end));

  // bytes = prod(shape) * dtype size, refused as soon as it would overflow 64 bits.
  std::uint64_t bytes = static_cast<std::uint64_t>(e.dtype->bytes);
  for (std::int64_t d : e.shape) {
    if (__builtin_mul_overflow(bytes, static_cast<std::uint64_t>(d), &bytes))
      return bad("tensor '%s': shape %s overflows 64-bit byte counts", n, shape_text(e.shape).c_str());
  }
  if (e.end - e.begin != bytes)
    return bad("tensor '%s': shape %s of %s needs %llu bytes but data_offsets [%llu, %llu] hold %llu", n,
               shape_text(e.shape).c_str(), e.dtype->name, static_cast<unsigned long long>(bytes),
               static_cast<unsigned long long>(e.begin), static_cast<unsigned long long>(e.end),
               static_cast<unsigned long long>(e.end - e.begin));
  return Status::Ok();
}

Status parse_metadata(const json& meta, std::map<std::string, std::string>& out) {
  if (!meta.is_object()) return bad("\"__metadata__\" is not an object");
  for (const auto& item : meta.items()) {
    if (!item.value().is_string())
      return bad("\"__metadata__\" value of key '%.60s' is not a string", item.key().c_str());
    out[item.key()] = item.value().get<std::string>();
  }
  return Status::Ok();
}

// Tensors tile the data section exactly: sorted by offset, each begins where the previous one ended, the
// first at 0 and the last at the end of the file. Anything else is a damaged or hand-edited file.
Status check_layout(std::vector<Entry>& entries, std::uint64_t data_size) {
  for (const Entry& e : entries) {
    if (e.end > data_size)
      return bad("tensor '%s' ends at data byte %llu but the data section holds only %llu bytes (truncated?)",
                 e.name.c_str(), static_cast<unsigned long long>(e.end),
                 static_cast<unsigned long long>(data_size));
  }
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return a.begin != b.begin ? a.begin < b.begin : a.end < b.end;
  });
  std::uint64_t cursor = 0;
  const Entry* previous = nullptr;
  for (const Entry& e : entries) {
    if (e.begin < cursor)
      return bad("tensors '%s' [%llu, %llu) and '%s' [%llu, %llu) overlap", previous->name.c_str(),
                 static_cast<unsigned long long>(previous->begin), static_cast<unsigned long long>(previous->end),
                 e.name.c_str(), static_cast<unsigned long long>(e.begin), static_cast<unsigned long long>(e.end));
    if (e.begin > cursor)
      return bad("%llu unused bytes before tensor '%s' at data offset %llu (offsets must be contiguous)",
                 static_cast<unsigned long long>(e.begin - cursor), e.name.c_str(),
                 static_cast<unsigned long long>(e.begin));
    cursor = e.end;
    previous = &e;
  }
  if (cursor != data_size)
    return bad("%llu unused bytes after the last tensor (offsets must cover the data section exactly)",
               static_cast<unsigned long long>(data_size - cursor));
  return Status::Ok();
}

void convert(const Entry& e, const std::uint8_t* bytes, Tensor& t) {
  const std::size_t count = static_cast<std::size_t>((e.end - e.begin) / e.dtype->bytes);
  t.values.resize(count);
  const std::uint8_t* p = bytes + e.begin;
  switch (e.dtype->type) {
    case DType::f32:
      for (std::size_t i = 0; i < count; ++i, p += 4) {
        const std::uint32_t bits = std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 |
                                   std::uint32_t(p[3]) << 24;
        std::memcpy(&t.values[i], &bits, 4);
      }
      break;
    case DType::f16:
      for (std::size_t i = 0; i < count; ++i, p += 2)
        t.values[i] = half_to_float(static_cast<std::uint16_t>(p[0] | p[1] << 8));
      break;
    case DType::bf16:
      for (std::size_t i = 0; i < count; ++i, p += 2)
        t.values[i] = bfloat16_to_float(static_cast<std::uint16_t>(p[0] | p[1] << 8));
      break;
  }
}

Status parse(const std::uint8_t* data, std::size_t size, TensorFile& out) {
  if (size < 8) return bad("file is %zu bytes, shorter than the 8-byte header length (truncated?)", size);
  const std::uint64_t header_size = read_le64(data);
  if (header_size == 0) return bad("header length is 0");
  if (header_size > kMaxHeaderBytes)
    return bad("header length %llu exceeds the limit of %llu bytes", static_cast<unsigned long long>(header_size),
               static_cast<unsigned long long>(kMaxHeaderBytes));
  if (header_size > size - 8)
    return bad("header length %llu runs past the end of the file (%zu bytes follow the length; truncated?)",
               static_cast<unsigned long long>(header_size), size - 8);
  const char* header = reinterpret_cast<const char*>(data + 8);
  const std::size_t header_len = static_cast<std::size_t>(header_size);
  const std::uint64_t data_size = size - 8 - header_size;

  if (json_nesting_depth(header, header_len) > kMaxJsonDepth)
    return bad("header JSON nests deeper than %d levels", kMaxJsonDepth);

  // nlohmann keeps the last of duplicate keys silently; a safetensors header with two entries of the same
  // name is ambiguous, so the callback records the first duplicate at any depth.
  std::vector<std::set<std::string>> open_objects;
  std::string duplicate;
  json::parser_callback_t on_event = [&](int, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::object_start) open_objects.emplace_back();
    else if (event == json::parse_event_t::object_end && !open_objects.empty()) open_objects.pop_back();
    else if (event == json::parse_event_t::key && !open_objects.empty() && parsed.is_string()) {
      if (!open_objects.back().insert(parsed.get<std::string>()).second && duplicate.empty())
        duplicate = parsed.get<std::string>();
    }
    return true;
  };
  json root;
  try {
    root = json::parse(header, header + header_len, on_event);
  } catch (const json::exception& e) {
    return bad("header is not valid JSON: %s", e.what());
  }
  if (!duplicate.empty()) return bad("header repeats the key '%.80s'", duplicate.c_str());
  if (!root.is_object()) return bad("header JSON is not an object");

  std::vector<Entry> entries;
  TensorFile file;
  for (const auto& item : root.items()) {
    if (item.key() == "__metadata__") {
      Status s = parse_metadata(item.value(), file.metadata);
      if (!s) return s;
      continue;
    }
    Entry e;
    Status s = parse_entry(item.key(), item.value(), e);
    if (!s) return s;
    entries.push_back(std::move(e));
  }
  Status s = check_layout(entries, data_size);
  if (!s) return s;

  const std::uint8_t* bytes = data + 8 + header_len;
  file.tensors.reserve(entries.size());
  for (const Entry& e : entries) {
    Tensor t;
    t.name = e.name;
    t.shape = e.shape;
    t.stored = e.dtype->type;
    convert(e, bytes, t);
    file.tensors.push_back(std::move(t));
  }
  out = std::move(file);
  return Status::Ok();
}

}  // namespace

const char* dtype_name(DType t) noexcept {
  switch (t) {
    case DType::f32: return "F32";
    case DType::f16: return "F16";
    case DType::bf16: return "BF16";
  }
  return "?";
}

std::int64_t Tensor::element_count() const noexcept {
  return static_cast<std::int64_t>(values.size());
}

const Tensor* TensorFile::find(std::string_view name) const noexcept {
  for (const Tensor& t : tensors)
    if (t.name == name) return &t;
  return nullptr;
}

float half_to_float(std::uint16_t h) noexcept {
  const std::uint32_t sign = static_cast<std::uint32_t>(h & 0x8000u) << 16;
  const std::uint32_t exponent = (h >> 10) & 0x1fu;
  std::uint32_t mantissa = h & 0x3ffu;
  std::uint32_t bits;
  if (exponent == 0x1f) {
    bits = sign | 0x7f800000u | (mantissa << 13);  // inf or nan (payload kept)
  } else if (exponent != 0) {
    bits = sign | ((exponent + 112u) << 23) | (mantissa << 13);
  } else if (mantissa == 0) {
    bits = sign;  // signed zero
  } else {
    // Subnormal half: renormalise into a normal float.
    int e = -1;
    do {
      ++e;
      mantissa <<= 1;
    } while ((mantissa & 0x400u) == 0);
    bits = sign | static_cast<std::uint32_t>(112 - e) << 23 | ((mantissa & 0x3ffu) << 13);
  }
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

float bfloat16_to_float(std::uint16_t b) noexcept {
  const std::uint32_t bits = static_cast<std::uint32_t>(b) << 16;
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

Status parse_safetensors(const void* data, std::size_t size, TensorFile& out) noexcept {
  if (data == nullptr && size != 0) return Status::Error(StatusCode::invalid_argument, "null buffer");
  try {
    return parse(static_cast<const std::uint8_t*>(data), size, out);
  } catch (const std::bad_alloc&) {
    return Status::Error(StatusCode::bad_model_file, "safetensors: out of memory while reading the file");
  } catch (const std::exception& e) {
    return Status::Error(StatusCode::internal, "safetensors: unexpected error: %s", e.what());
  }
}

Status read_safetensors(const std::string& path, TensorFile& out) noexcept {
  try {
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(status))
      return Status::Error(StatusCode::not_found, "model file '%s' does not exist", path.c_str());
    if (!std::filesystem::is_regular_file(status))
      return Status::Error(StatusCode::not_found, "model file '%s' is not a regular file", path.c_str());
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f)
      return Status::Error(StatusCode::not_found, "cannot open model file '%s': %s", path.c_str(),
                           std::strerror(errno));
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(std::filesystem::file_size(path, ec)));
    const std::size_t got = ec ? 0 : std::fread(bytes.data(), 1, bytes.size(), f);
    // A file that shrank while being read is a read error, not a truncated model.
    const bool failed = ec || std::ferror(f) != 0 || got != bytes.size();
    std::fclose(f);
    if (failed) return Status::Error(StatusCode::io_error, "error reading model file '%s'", path.c_str());
    Status s = parse_safetensors(bytes.data(), bytes.size(), out);
    if (!s) return Status::Error(s.code(), "%s (file %s)", s.message(), path.c_str());
    return s;
  } catch (const std::bad_alloc&) {
    return Status::Error(StatusCode::io_error, "out of memory reading model file '%s'", path.c_str());
  } catch (const std::exception& e) {
    return Status::Error(StatusCode::io_error, "cannot read model file '%s': %s", path.c_str(), e.what());
  }
}

}  // namespace h2rat::io
