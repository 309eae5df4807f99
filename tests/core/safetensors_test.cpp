// The strict safetensors reader: valid files round-trip, and each kind of damage gives its own message.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <random>

#include "io/safetensors.h"
#include "model_builder.h"

namespace h2rat {
namespace {

using testing::assemble_file;
using testing::safetensors_file;
using testing::TensorSpec;

std::vector<TensorSpec> two_tensors() {
  return {{"a", {2, 3}, {1, 2, 3, 4, 5, 6}}, {"b", {2}, {-0.5f, 1e-3f}}};
}

Status parse(const std::vector<std::uint8_t>& bytes, io::TensorFile* file = nullptr) {
  io::TensorFile local;
  return io::parse_safetensors(bytes.data(), bytes.size(), file ? *file : local);
}

Status parse_header(const std::string& header, std::size_t data_bytes = 0) {
  return parse(assemble_file(header, std::vector<std::uint8_t>(data_bytes, 0)));
}

// The status is bad_model_file and its message contains `needle`.
void expect_bad(const Status& s, const std::string& needle) {
  EXPECT_EQ(s.code(), StatusCode::bad_model_file) << s.message();
  EXPECT_NE(std::string(s.message()).find(needle), std::string::npos) << "message: " << s.message();
}

TEST(Safetensors, ReadsF32TensorsAndMetadata) {
  io::TensorFile file;
  const Status s = parse(safetensors_file(two_tensors(), {{"k", "v"}, {"x", "{\"json\": 1}"}}), &file);
  ASSERT_TRUE(s) << s.message();
  ASSERT_EQ(file.tensors.size(), 2u);
  const io::Tensor* a = file.find("a");
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->shape, (std::vector<std::int64_t>{2, 3}));
  EXPECT_EQ(a->values, (std::vector<float>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(file.find("b")->values, (std::vector<float>{-0.5f, 1e-3f}));
  EXPECT_EQ(file.metadata.at("k"), "v");
  EXPECT_EQ(file.metadata.at("x"), "{\"json\": 1}");
  EXPECT_EQ(file.find("c"), nullptr);
}

TEST(Safetensors, ConvertsF16AndBF16) {
  std::vector<TensorSpec> t = {{"h", {4}, {1.f, -2.f, 0.5f, 65504.f}, "F16"}, {"b", {3}, {1.f, -3.f, 0.25f}, "BF16"}};
  io::TensorFile file;
  ASSERT_TRUE(parse(safetensors_file(t), &file));
  EXPECT_EQ(file.find("h")->values, (std::vector<float>{1.f, -2.f, 0.5f, 65504.f}));
  EXPECT_EQ(file.find("h")->stored, io::DType::f16);
  EXPECT_EQ(file.find("b")->values, (std::vector<float>{1.f, -3.f, 0.25f}));
}

TEST(Safetensors, HalfConversionCoversSpecialValues) {
  EXPECT_EQ(io::half_to_float(0x3c00), 1.f);
  EXPECT_EQ(io::half_to_float(0xc000), -2.f);
  EXPECT_EQ(io::half_to_float(0x7bff), 65504.f);
  EXPECT_EQ(io::half_to_float(0x0001), std::ldexp(1.f, -24));  // smallest subnormal
  EXPECT_EQ(io::half_to_float(0x03ff), std::ldexp(1023.f, -24));  // largest subnormal
  EXPECT_EQ(io::half_to_float(0x0400), std::ldexp(1.f, -14));   // smallest normal
  EXPECT_TRUE(std::isinf(io::half_to_float(0x7c00)));
  EXPECT_TRUE(std::isnan(io::half_to_float(0x7e00)));
  EXPECT_TRUE(std::signbit(io::half_to_float(0x8000)));
  EXPECT_EQ(io::bfloat16_to_float(0x3f80), 1.f);
  // Every finite half round-trips through the test's encoder.
  for (std::uint32_t h = 0; h < 0x10000; ++h) {
    const float f = io::half_to_float(static_cast<std::uint16_t>(h));
    if (std::isfinite(f)) {
      ASSERT_EQ(testing::float_to_half(f), h) << h;
    }
  }
}

TEST(Safetensors, AcceptsEmptyTensorListAndZeroSizedTensors) {
  EXPECT_TRUE(parse_header("{}"));
  EXPECT_TRUE(parse_header("{\"__metadata__\": {}}  "));  // trailing padding spaces are allowed
  EXPECT_TRUE(parse(safetensors_file({{"empty", {0, 3}, {}}, {"a", {1}, {2.f}}})));
}

TEST(Safetensors, TruncatedFiles) {
  expect_bad(parse(std::vector<std::uint8_t>{1, 2, 3}), "shorter than the 8-byte header length");
  std::vector<std::uint8_t> full = safetensors_file(two_tensors());
  std::vector<std::uint8_t> cut(full.begin(), full.begin() + 20);
  expect_bad(parse(cut), "runs past the end of the file");
  cut.assign(full.begin(), full.end() - 1);
  expect_bad(parse(cut), "tensor 'b' ends at data byte 32 but the data section holds only 31 bytes");
  // No prefix of a valid file parses, and none crashes (run under the sanitizer build too).
  for (std::size_t n = 0; n < full.size(); ++n) {
    std::vector<std::uint8_t> prefix(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
    EXPECT_FALSE(parse(prefix)) << n;
  }
}

TEST(Safetensors, HeaderLengthLimits) {
  expect_bad(parse_header(""), "header length is 0");
  std::vector<std::uint8_t> huge(16, 0);
  const std::uint64_t n = 200ull << 20;
  for (int i = 0; i < 8; ++i) huge[i] = static_cast<std::uint8_t>(n >> (8 * i));
  expect_bad(parse(huge), "exceeds the limit");
  for (int i = 0; i < 8; ++i) huge[i] = 0xff;  // 2^64 - 1: must not overflow "8 + length"
  expect_bad(parse(huge), "exceeds the limit");
}

TEST(Safetensors, BadJson) {
  expect_bad(parse_header("{\"a\": {\"dtype\": \"F32\""), "not valid JSON");
  expect_bad(parse_header("not json"), "not valid JSON");
  expect_bad(parse_header("{\"a\": \"\xff\xfe\"}"), "not valid JSON");  // invalid UTF-8 in a string
  expect_bad(parse_header("[1, 2]"), "not an object");
  expect_bad(parse_header("[[[[[[[[[[[[[[[[[[[[[[]]]]]]]]]]]]]]]]]]]]]"), "nests deeper");
  expect_bad(parse_header(R"({"a": {"dtype": "F32", "shape": [1], "data_offsets": [0, 4]},)"
                          R"( "a": {"dtype": "F32", "shape": [1], "data_offsets": [0, 4]}})", 4),
             "repeats the key 'a'");
}

TEST(Safetensors, BadEntries) {
  expect_bad(parse_header(R"({"a": 3})"), "tensor 'a': header entry is not an object");
  expect_bad(parse_header(R"({"a": {"shape": [1], "data_offsets": [0, 4]}})", 4), "missing or non-string \"dtype\"");
  expect_bad(parse_header(R"({"a": {"dtype": "F32", "data_offsets": [0, 4]}})", 4), "non-array \"shape\"");
  expect_bad(parse_header(R"({"a": {"dtype": "F32", "shape": [1]}})", 4), "non-array \"data_offsets\"");
  expect_bad(parse_header(R"({"a": {"dtype": "F32", "shape": [1], "data_offsets": [0, 4], "x": 1}})", 4),
             "unknown header field 'x'");
  expect_bad(parse_header(R"({"": {"dtype": "F32", "shape": [1], "data_offsets": [0, 4]}})", 4), "empty name");
  expect_bad(parse_header(R"({"__metadata__": {"k": 1}})"), "value of key 'k' is not a string");
  expect_bad(parse_header(R"({"__metadata__": [1]})"), "\"__metadata__\" is not an object");
}

TEST(Safetensors, BadDtype) {
  expect_bad(parse_header(R"({"a": {"dtype": "F33", "shape": [1], "data_offsets": [0, 4]}})", 4),
             "tensor 'a': unknown dtype 'F33'");
  expect_bad(parse_header(R"({"a": {"dtype": "I64", "shape": [1], "data_offsets": [0, 8]}})", 8),
             "dtype I64 is not supported");
}

TEST(Safetensors, BadShapes) {
  expect_bad(parse_header(R"({"a": {"dtype": "F32", "shape": [-1], "data_offsets": [0, 4]}})", 4),
             "non-negative integers");
  expect_bad(parse_header(R"({"a": {"dtype": "F32", "shape": [1.5], "data_offsets": [0, 4]}})", 4),
             "non-negative integers");
  expect_bad(parse_header(R"({"a": {"dtype": "F32", "shape": [1,1,1,1,1,1,1,1,1], "data_offsets": [0, 4]}})", 4),
             "rank 9 exceeds");
  expect_bad(parse_header(R"({"a": {"dtype": "F32", "shape": [4294967296, 4294967296], "data_offsets": [0, 4]}})",
                          4),
             "overflows 64-bit");
  expect_bad(parse_header(R"({"a": {"dtype": "F32", "shape": [2, 3], "data_offsets": [0, 20]}})", 20),
             "tensor 'a': shape [2,3] of F32 needs 24 bytes but data_offsets [0, 20] hold 20");
}

TEST(Safetensors, BadOffsets) {
  expect_bad(parse_header(R"({"a": {"dtype": "F32", "shape": [1], "data_offsets": [4, 0]}})", 4),
             "end before they begin");
  expect_bad(parse_header(R"({"a": {"dtype": "F32", "shape": [1], "data_offsets": [0]}})", 4), "two non-negative");
  expect_bad(parse_header(R"({"a": {"dtype": "F32", "shape": [1], "data_offsets": [0, -4]}})", 4),
             "two non-negative");
  expect_bad(parse_header(R"({"a": {"dtype": "F32", "shape": [2], "data_offsets": [0, 8]},)"
                          R"( "b": {"dtype": "F32", "shape": [2], "data_offsets": [4, 12]}})",
                          12),
             "tensors 'a' [0, 8) and 'b' [4, 12) overlap");
  expect_bad(parse_header(R"({"a": {"dtype": "F32", "shape": [1], "data_offsets": [0, 4]},)"
                          R"( "b": {"dtype": "F32", "shape": [1], "data_offsets": [0, 4]}})",
                          4),
             "overlap");
  expect_bad(parse_header(R"({"a": {"dtype": "F32", "shape": [1], "data_offsets": [0, 4]},)"
                          R"( "b": {"dtype": "F32", "shape": [1], "data_offsets": [8, 12]}})",
                          12),
             "4 unused bytes before tensor 'b'");
  expect_bad(parse_header(R"({"a": {"dtype": "F32", "shape": [1], "data_offsets": [4, 8]}})", 8),
             "4 unused bytes before tensor 'a'");
  expect_bad(parse_header(R"({"a": {"dtype": "F32", "shape": [1], "data_offsets": [0, 4]}})", 6),
             "2 unused bytes after the last tensor");
  // Offsets near 2^64: the arithmetic must not wrap.
  expect_bad(parse_header(R"({"a": {"dtype": "F32", "shape": [1], "data_offsets": [18446744073709551611, )"
                          R"(18446744073709551615]}})",
                          4),
             "ends at data byte 18446744073709551615");
}

TEST(Safetensors, RandomDamageNeverCrashes) {
  const std::vector<std::uint8_t> good = safetensors_file(two_tensors(), {{"key", "value"}});
  std::mt19937 rng(1234);
  int parsed = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::vector<std::uint8_t> bytes = good;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int i = 0; i < flips; ++i) bytes[rng() % bytes.size()] = static_cast<std::uint8_t>(rng());
    io::TensorFile file;
    const Status s = io::parse_safetensors(bytes.data(), bytes.size(), file);
    if (s) {
      ++parsed;  // damage in tensor bytes or in a metadata string can leave a valid file
      std::size_t floats = 0;
      for (const auto& t : file.tensors) floats += t.values.size();
      EXPECT_LE(floats * 2, bytes.size());
    } else {
      EXPECT_NE(s.code(), StatusCode::internal) << s.message();
    }
  }
  EXPECT_GT(parsed, 0);
  EXPECT_LT(parsed, 3000);
}

TEST(Safetensors, ReadsFilesAndReportsMissingOnes) {
  const std::string path = (std::filesystem::temp_directory_path() / "h2rat_safetensors_test.safetensors").string();
  const std::vector<std::uint8_t> bytes = safetensors_file(two_tensors());
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fwrite(bytes.data(), 1, bytes.size(), f);
    std::fclose(f);
  }
  io::TensorFile file;
  ASSERT_TRUE(io::read_safetensors(path, file));
  EXPECT_EQ(file.tensors.size(), 2u);
  std::filesystem::remove(path);
  Status s = io::read_safetensors(path, file);
  EXPECT_EQ(s.code(), StatusCode::not_found);
  EXPECT_NE(std::string(s.message()).find("does not exist"), std::string::npos);
  s = io::read_safetensors(std::filesystem::temp_directory_path().string(), file);
  EXPECT_EQ(s.code(), StatusCode::not_found);
  EXPECT_NE(std::string(s.message()).find("not a regular file"), std::string::npos);
}

}  // namespace
}  // namespace h2rat
