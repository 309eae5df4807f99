// Wrong or missing trunks, bad options and trunk checks: each is a clear Status, never a crash. Uses only the
// tiny fixture trunks (tools/trunk/make_test_trunks.py) and temporary files, so it needs no real trunk.
#include <gtest/gtest.h>

#include <random>

#include <nlohmann/json.hpp>

#include "../core/model_builder.h"
#include "h2rat/vision.h"
#include "io/sha256.h"
#include "vision_test_support.h"

namespace h2rat {
namespace {

using vision_testing::fixture_path;
using vision_testing::TempDir;
using vision_testing::write_file;

EncoderOptions opencv_options(const std::string& trunk) {
  EncoderOptions o;
  o.trunk_path = trunk;
  o.backend = Backend::opencv;
  o.threads = 1;
  return o;
}

// A file with a manifest that describes it correctly (so only its content is wrong).
std::string trunk_with_manifest(const TempDir& dir, const std::string& name, const std::string& bytes) {
  const std::string path = dir.file(name);
  write_file(path, bytes);
  std::string sha;
  EXPECT_TRUE(sha256_file(path, sha));
  nlohmann::json m = nlohmann::json::parse(vision_testing::read_file(fixture_path("wrong_output.onnx.manifest.json")));
  m["onnx"]["sha256"] = sha;
  write_file(path + ".manifest.json", m.dump());
  return path;
}

void expect_bad_trunk(const EncoderOptions& options, const char* message_part) {
  std::unique_ptr<FrameEncoder> encoder;
  const Status s = FrameEncoder::open(options, encoder);
  EXPECT_EQ(s.code(), StatusCode::bad_trunk) << s.message();
  EXPECT_NE(std::string(s.message()).find(message_part), std::string::npos) << s.message();
  EXPECT_EQ(encoder, nullptr);
}

TEST(EncoderErrors, MissingTrunk) {
  TempDir dir;
  expect_bad_trunk(opencv_options(dir.file("absent.onnx")), "does not exist");
}

TEST(EncoderErrors, NotOnnx) {
  TempDir dir;
  std::mt19937 rng(5);
  std::string noise(5000, '\0');
  for (char& c : noise) c = static_cast<char>(rng() & 0xff);
  expect_bad_trunk(opencv_options(trunk_with_manifest(dir, "noise.onnx", noise)), "OpenCV dnn");
  expect_bad_trunk(opencv_options(trunk_with_manifest(dir, "empty.onnx", "")), "OpenCV dnn");
  expect_bad_trunk(opencv_options(trunk_with_manifest(dir, "text.onnx", "this is not a network\n")), "OpenCV");
}

TEST(EncoderErrors, WrongOutputShapes) {
  expect_bad_trunk(opencv_options(fixture_path("wrong_output.onnx")), "expected [1 x 512 x 14 x 14]");
  expect_bad_trunk(opencv_options(fixture_path("wrong_grid.onnx")), "expected [1 x 512 x 14 x 14]");
}

TEST(EncoderErrors, ManifestMissingOrStale) {
  TempDir dir;
  const std::string bare = dir.file("bare.onnx");
  write_file(bare, vision_testing::read_file(fixture_path("wrong_output.onnx")));
  expect_bad_trunk(opencv_options(bare), "no manifest");
  // the fixture's manifest beside a different file: the SHA-256 disagrees
  write_file(bare + ".manifest.json", vision_testing::read_file(fixture_path("wrong_grid.onnx.manifest.json")));
  expect_bad_trunk(opencv_options(bare), "changed since export");
}

TEST(EncoderErrors, BadOptions) {
  std::unique_ptr<FrameEncoder> encoder;
  EncoderOptions o = opencv_options(fixture_path("wrong_output.onnx"));
  o.threads = -1;
  EXPECT_EQ(FrameEncoder::open(o, encoder).code(), StatusCode::invalid_argument);
  o.threads = 1;
  for (Precision p : {Precision::bf16, Precision::int8}) {
    o.precision = p;
    const Status s = FrameEncoder::open(o, encoder);
    EXPECT_EQ(s.code(), StatusCode::unsupported) << s.message();
    EXPECT_NE(std::string(s.message()).find("fp32 only"), std::string::npos) << s.message();
  }
#if !defined(H2RAT_WITH_ONEDNN)
  o.precision = Precision::auto_select;
  o.backend = Backend::onednn;
  EXPECT_EQ(FrameEncoder::open(o, encoder).code(), StatusCode::unsupported);
#endif
}

TEST(EncoderNames, RoundTrip) {
  for (Backend b : {Backend::auto_select, Backend::opencv, Backend::onednn}) {
    Backend parsed{};
    ASSERT_TRUE(parse_backend(backend_name(b), parsed));
    EXPECT_EQ(parsed, b);
  }
  for (Precision p : {Precision::auto_select, Precision::fp32, Precision::bf16, Precision::int8}) {
    Precision parsed{};
    ASSERT_TRUE(parse_precision(precision_name(p), parsed));
    EXPECT_EQ(parsed, p);
  }
  Backend b = Backend::opencv;
  EXPECT_FALSE(parse_backend("OpenCV", b));
  EXPECT_FALSE(parse_backend("", b));
  Precision p = Precision::fp32;
  EXPECT_FALSE(parse_precision("fp16", p));
  EXPECT_EQ(b, Backend::opencv);
  EXPECT_EQ(p, Precision::fp32);
}

// check_trunk on a stand-in encoder: only its info() matters.
class StandInEncoder : public FrameEncoder {
 public:
  explicit StandInEncoder(std::string sha) {
    info_.trunk_sha256 = std::move(sha);
    info_.trunk_path = "stand-in.onnx";
  }
  Status encode(const cv::Mat&, float*) noexcept override { return Status::Ok(); }
  const EncoderInfo& info() const noexcept override { return info_; }

 private:
  EncoderInfo info_;
};

std::shared_ptr<const Model> model_trained_on(const std::string& trunk_sha) {
  testing::ModelSpec spec = testing::random_model(testing::small_dims());
  spec.metadata["h2rat.trunk_sha256"] = trunk_sha;
  const std::vector<std::uint8_t> bytes = spec.bytes();
  std::shared_ptr<const Model> model;
  const Status s = Model::load_from_memory(bytes.data(), bytes.size(), model);
  EXPECT_TRUE(s) << s.message();
  return model;
}

TEST(CheckTrunk, RefusesAMismatchUnlessOverridden) {
  const std::string trained(64, 'a'), other(64, 'b');
  const auto model = model_trained_on(trained);
  ASSERT_NE(model, nullptr);
  EXPECT_TRUE(check_trunk(*model, StandInEncoder(trained), false));

  const Status s = check_trunk(*model, StandInEncoder(other), false);
  EXPECT_EQ(s.code(), StatusCode::trunk_mismatch);
  EXPECT_NE(std::string(s.message()).find("bbbbbbbbbbbb"), std::string::npos) << s.message();
  EXPECT_NE(std::string(s.message()).find("aaaaaaaaaaaa"), std::string::npos) << s.message();

  ::testing::internal::CaptureStderr();
  EXPECT_TRUE(check_trunk(*model, StandInEncoder(other), true));
  const std::string warning = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(warning.find("warning"), std::string::npos) << warning;
}

// The allowed mismatch's warning goes to the caller's log callback, and nothing to stderr, until the
// default is restored.
TEST(CheckTrunk, WarningGoesToTheLogCallback) {
  const std::string trained(64, 'a'), other(64, 'b');
  const auto model = model_trained_on(trained);
  ASSERT_NE(model, nullptr);
  struct Seen {
    int count = 0;
    LogLevel level = LogLevel::info;
    std::string message;
  } seen;
  set_log_callback(
      [](LogLevel level, const char* message, void* user) {
        auto* s = static_cast<Seen*>(user);
        ++s->count;
        s->level = level;
        s->message = message;
      },
      &seen);
  ::testing::internal::CaptureStderr();
  EXPECT_TRUE(check_trunk(*model, StandInEncoder(other), true));
  const std::string printed = ::testing::internal::GetCapturedStderr();
  set_log_callback(nullptr, nullptr);
  EXPECT_EQ(printed, "") << "the library printed although a callback was set";
  EXPECT_EQ(seen.count, 1);
  EXPECT_EQ(seen.level, LogLevel::warning);
  EXPECT_NE(seen.message.find("bbbbbbbbbbbb"), std::string::npos) << seen.message;

  ::testing::internal::CaptureStderr();
  EXPECT_TRUE(check_trunk(*model, StandInEncoder(other), true));
  EXPECT_NE(::testing::internal::GetCapturedStderr().find("h2rat: warning:"), std::string::npos)
      << "set_log_callback(nullptr) restores stderr";
  EXPECT_EQ(seen.count, 1);
}

}  // namespace
}  // namespace h2rat
