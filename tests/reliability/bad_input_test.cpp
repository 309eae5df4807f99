// Bad-input rows of docs/errors.md that the owners' test folders do not already cover: model files on disk
// (missing, a directory, empty, cut at every tenth of their length, header length past the end, offsets out
// of range or overlapping, unsupported dtypes), reminders at the library (empty, whitespace, punctuation,
// unknown words, 10,000 characters, invalid UTF-8, NUL bytes) and a 10,000 x 10,000 frame.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

#include <opencv2/core.hpp>

#include "../core/model_builder.h"
#include "vision/preprocess.h"

namespace h2rat {
namespace {

using testing::random_model;
using testing::small_dims;

class TempFile {
 public:
  explicit TempFile(const std::string& name) {
    std::random_device rd;
    path_ = (std::filesystem::temp_directory_path() / ("h2rat_rel_" + std::to_string(rd()) + "_" + name)).string();
  }
  ~TempFile() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }
  void write(const std::vector<std::uint8_t>& bytes) const {
    std::ofstream(path_, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                                 static_cast<std::streamsize>(bytes.size()));
  }

 private:
  std::string path_;
};

bool has(const Status& s, const std::string& needle) {
  return std::string(s.message()).find(needle) != std::string::npos;
}

#define EXPECT_STATUS(status, code_, needle)                                         \
  do {                                                                               \
    const Status s_ = (status);                                                      \
    EXPECT_EQ(s_.code(), code_) << s_.message();                                     \
    EXPECT_TRUE(has(s_, needle)) << "expected '" << (needle) << "' in: " << s_.message(); \
  } while (0)

Status load_file(const std::string& path, std::shared_ptr<const Model>* out = nullptr) {
  std::shared_ptr<const Model> local;
  std::shared_ptr<const Model>& m = out ? *out : local;
  const Status s = Model::load(path, m);
  if (!s) {
    EXPECT_EQ(m, nullptr) << "a failed load must leave no model";
  }
  return s;
}

Status load_bytes(const std::vector<std::uint8_t>& bytes) {
  std::shared_ptr<const Model> m;
  const Status s = Model::load_from_memory(bytes.data(), bytes.size(), m);
  if (!s) {
    EXPECT_EQ(m, nullptr);
  }
  return s;
}

std::uint64_t header_length(const std::vector<std::uint8_t>& file) {
  std::uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= static_cast<std::uint64_t>(file[i]) << (8 * i);
  return n;
}

// Rewrites the JSON header of a valid model file (the data section stays as it is).
std::vector<std::uint8_t> with_header(const std::vector<std::uint8_t>& file,
                                      const std::function<void(nlohmann::ordered_json&)>& edit) {
  const std::uint64_t n = header_length(file);
  auto header = nlohmann::ordered_json::parse(file.begin() + 8, file.begin() + 8 + static_cast<std::ptrdiff_t>(n));
  edit(header);
  const std::vector<std::uint8_t> data(file.begin() + 8 + static_cast<std::ptrdiff_t>(n), file.end());
  return testing::assemble_file(header.dump(), data);
}

TEST(BadModelFile, MissingPathAndDirectory) {
  TempFile missing("missing.safetensors");
  EXPECT_STATUS(load_file(missing.path()), StatusCode::not_found, "does not exist");
  EXPECT_STATUS(load_file(""), StatusCode::not_found, "");
  TempFile dir("dir.safetensors");
  std::filesystem::create_directories(dir.path());
  const Status s = load_file(dir.path());
  EXPECT_FALSE(s);
  EXPECT_NE(s.code(), StatusCode::internal) << s.message();
  EXPECT_TRUE(has(s, dir.path())) << "the message names the path: " << s.message();
}

TEST(BadModelFile, EmptyFile) {
  TempFile f("empty.safetensors");
  f.write({});
  EXPECT_STATUS(load_file(f.path()), StatusCode::bad_model_file, "shorter than the 8-byte header length");
}

TEST(BadModelFile, TruncatedAtEveryTenth) {
  const std::vector<std::uint8_t> good = random_model(small_dims()).bytes();
  TempFile f("cut.safetensors");
  for (int tenth = 0; tenth < 10; ++tenth) {
    const std::size_t n = good.size() * tenth / 10;
    f.write(std::vector<std::uint8_t>(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n)));
    const Status s = load_file(f.path());
    EXPECT_EQ(s.code(), StatusCode::bad_model_file) << tenth << "/10 (" << n << " bytes): " << s.message();
    // Each cut says what is missing: the length word, the header or a tensor's bytes.
    EXPECT_TRUE(has(s, "shorter than the 8-byte") || has(s, "runs past the end of the file") ||
                has(s, "but the data section holds only"))
        << tenth << "/10: " << s.message();
  }
  f.write(good);
  EXPECT_TRUE(load_file(f.path())) << "the whole file loads";
}

TEST(BadModelFile, HeaderLengthBeyondTheFile) {
  std::vector<std::uint8_t> file = random_model(small_dims()).bytes();
  const std::uint64_t n = file.size();  // header claims more bytes than the whole file
  for (int i = 0; i < 8; ++i) file[i] = static_cast<std::uint8_t>(n >> (8 * i));
  EXPECT_STATUS(load_bytes(file), StatusCode::bad_model_file, "runs past the end of the file");
  for (int i = 0; i < 8; ++i) file[i] = 0xff;
  EXPECT_STATUS(load_bytes(file), StatusCode::bad_model_file, "exceeds the limit");
}

TEST(BadModelFile, OffsetsOutOfRangeOrOverlapping) {
  const std::vector<std::uint8_t> good = random_model(small_dims()).bytes();
  // The last tensor (answer.bias) pointing past the data section.
  auto past_end = with_header(good, [](nlohmann::ordered_json& h) {
    auto& o = h["answer.bias"]["data_offsets"];
    o[0] = o[0].get<std::uint64_t>() + 1000;
    o[1] = o[1].get<std::uint64_t>() + 1000;
  });
  EXPECT_STATUS(load_bytes(past_end), StatusCode::bad_model_file, "answer.bias");
  // Two tensors sharing bytes.
  auto overlap = with_header(good, [](nlohmann::ordered_json& h) {
    h["answer.bias"]["data_offsets"] = h["answer.weight"]["data_offsets"];
    h["answer.bias"]["shape"] = h["answer.weight"]["shape"];
  });
  EXPECT_STATUS(load_bytes(overlap), StatusCode::bad_model_file, "overlap");
}

TEST(BadModelFile, WrongDtype) {
  const std::vector<std::uint8_t> good = random_model(small_dims()).bytes();
  auto unknown = with_header(good, [](nlohmann::ordered_json& h) { h["answer.bias"]["dtype"] = "F33"; });
  EXPECT_STATUS(load_bytes(unknown), StatusCode::bad_model_file, "unknown dtype 'F33'");
  // The same 16 bytes read as 2 x I64: a valid safetensors dtype that h2rat does not take.
  auto integer = with_header(good, [](nlohmann::ordered_json& h) {
    h["answer.bias"]["dtype"] = "I64";
    h["answer.bias"]["shape"] = {2};
  });
  EXPECT_STATUS(load_bytes(integer), StatusCode::bad_model_file, "dtype I64 is not supported");
}

// ---- reminders through the library ---------------------------------------------------------------------

class Reminders : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::vector<std::uint8_t> bytes = random_model(small_dims(), 3).bytes();
    ASSERT_TRUE(Model::load_from_memory(bytes.data(), bytes.size(), model_));
    ws_ = std::make_unique<Workspace>(model_);
    frame_ = std::make_unique<EncodedFrame>(model_);
    const std::vector<float> f = testing::random_features(4);
    ASSERT_TRUE(ws_->encode(f.data(), f.size(), *frame_));
  }
  Status assess(std::string_view r) { return ws_->assess(*frame_, r, a_); }
  std::shared_ptr<const Model> model_;
  std::unique_ptr<Workspace> ws_;
  std::unique_ptr<EncodedFrame> frame_;
  Assessment a_;
};

TEST_F(Reminders, NoWordsIsInvalidArgument) {
  for (std::string_view r : {std::string_view(""), std::string_view(" \t\n  "), std::string_view("?! ... ,;"),
                             std::string_view("\xff\xfe\x80", 3), std::string_view("\0\0\0", 3)}) {
    a_.token_count = 55;
    EXPECT_STATUS(assess(r), StatusCode::invalid_argument, "the reminder has no words");
    EXPECT_EQ(a_.token_count, 55) << "a failed assess leaves the Assessment as it was";
  }
}

TEST_F(Reminders, AllUnknownWordsStillAnswer) {
  ASSERT_TRUE(assess("zorp blix quux"));
  EXPECT_EQ(a_.token_count, 3);
  EXPECT_EQ(a_.unknown_count, 3);
  float total = 0.f;
  for (float p : a_.probabilities) total += p;
  EXPECT_NEAR(total, 1.f, 1e-5f);
}

TEST_F(Reminders, TenThousandCharactersAreTruncated) {
  std::string r;
  while (r.size() < 10000) r += "qa qb qc ";
  r.resize(10000);
  ASSERT_TRUE(assess(r));
  EXPECT_TRUE(a_.truncated);
  EXPECT_EQ(a_.token_count, kMaxTokens);
  // One 10,000-byte word: cut to kMaxTokenBytes, unknown, not a crash.
  ASSERT_TRUE(assess(std::string(10000, 'x')));
  EXPECT_EQ(a_.token_count, 1);
  EXPECT_EQ(a_.unknown_count, 1);
  EXPECT_EQ(std::string(a_.tokens[0].text).size(), static_cast<std::size_t>(kMaxTokenBytes));
}

TEST_F(Reminders, InvalidUtf8AndNulBytesSeparateWords) {
  // \xc3 and \xf0 start sequences that \x28 breaks, \x8c is a lone continuation byte: three dropped bytes.
  const std::string_view damaged("qa\xc3\x28qb\xf0\x28\x8c\x28", 10);
  ASSERT_TRUE(assess(damaged));
  EXPECT_EQ(a_.token_count, 2);
  EXPECT_EQ(a_.dropped_bytes, 3) << "the answer says how many bytes of the reminder were not UTF-8";
  TokenizedReminder t;
  model_->tokenize(damaged, t);
  EXPECT_EQ(t.count, 2);
  EXPECT_EQ(t.dropped_bytes, 3);
  EXPECT_STREQ(t.tokens[1].text, a_.tokens[1].text) << "Model::tokenize reads a reminder as assess does";
  const std::string with_nul("qa\0qb\0\0qc", 9);
  ASSERT_TRUE(assess(with_nul));
  EXPECT_EQ(a_.token_count, 3) << "NUL is a separator, not the end of the reminder";
  EXPECT_STREQ(a_.tokens[2].text, "qc");
  EXPECT_EQ(a_.unknown_count, 0);
  EXPECT_EQ(a_.dropped_bytes, 0) << "NUL is valid UTF-8";
}

TEST_F(Reminders, TokenizeAgreesWithAssessOnEveryField) {
  for (std::string_view r : {std::string_view("qa qb"), std::string_view("zz qa zz"),
                             std::string_view(" \t "), std::string_view("\xff\xfeqa", 4)}) {
    TokenizedReminder t;
    model_->tokenize(r, t);
    const Status s = assess(r);
    ASSERT_EQ(s.ok(), t.count > 0) << "assess refuses exactly the reminders with no tokens: " << s.message();
    if (!s) continue;
    EXPECT_EQ(t.count, a_.token_count);
    EXPECT_EQ(t.unknown_count, a_.unknown_count);
    EXPECT_EQ(t.truncated, a_.truncated);
    EXPECT_EQ(t.dropped_bytes, a_.dropped_bytes);
    for (int i = 0; i < t.count; ++i) {
      EXPECT_STREQ(t.tokens[i].text, a_.tokens[i].text);
      EXPECT_EQ(t.tokens[i].id, a_.tokens[i].id);
      EXPECT_EQ(t.tokens[i].unknown, a_.tokens[i].unknown);
    }
  }
}

TEST_F(Reminders, FocusRegionsIsWhatAssessReports) {
  ASSERT_TRUE(assess("qa qb"));
  std::array<FocusRegion, kMaxFocus> focus;
  EXPECT_EQ(focus_regions(a_.attention, focus), a_.focus_count);
  for (int i = 0; i < a_.focus_count; ++i) {
    EXPECT_EQ(focus[i].row, a_.focus[i].row);
    EXPECT_EQ(focus[i].col, a_.focus[i].col);
    EXPECT_EQ(focus[i].box, a_.focus[i].box);
  }
  // Zero-weight regions are never reported, ties go to the lower region.
  std::array<float, kNumRegions> p{};
  p[30] = 0.5f;
  p[20] = 0.25f;
  p[10] = 0.25f;
  ASSERT_EQ(focus_regions(p, focus), 3);
  EXPECT_EQ(focus[0].row * kGridSize + focus[0].col, 30);
  EXPECT_EQ(focus[1].row * kGridSize + focus[1].col, 10);
  EXPECT_EQ(focus[2].row * kGridSize + focus[2].col, 20);
  EXPECT_EQ(focus[0].box, (std::array<int, 4>{2 * kRegionPixels, 2 * kRegionPixels, 3 * kRegionPixels,
                                               3 * kRegionPixels}));
  EXPECT_EQ(focus[3].weight, 0.f);
}

// ---- images ---------------------------------------------------------------------------------------------

TEST(BadImage, TenThousandSquareIsResizedNotRefused) {
  TrunkPreprocessing p;
  p.mean = {104.f, 117.f, 123.f};
  FramePreprocessor pre(p);
  std::vector<float> out(pre.output_count(), -1e9f);
  const cv::Mat huge(10000, 10000, CV_8UC3, cv::Scalar(10, 120, 250));
  const Status s = pre.run(huge, out.data());
  ASSERT_TRUE(s) << s.message();
  // A constant image stays constant: each plane is value - mean.
  EXPECT_FLOAT_EQ(out[0], 10.f - 104.f);
  EXPECT_FLOAT_EQ(out[out.size() - 1], 250.f - 123.f);
  EXPECT_STATUS(pre.run(cv::Mat(0, 0, CV_8UC3), out.data()), StatusCode::bad_image, "");
  EXPECT_STATUS(pre.run(cv::Mat(10000, 0, CV_8UC3), out.data()), StatusCode::bad_image, "");
  ASSERT_TRUE(pre.run(cv::Mat(1, 1, CV_16UC4, cv::Scalar(0, 0, 65535, 0)), out.data()));
}

}  // namespace
}  // namespace h2rat
