// oneDNN trunk vs OpenCV dnn (the reference) on the committed test images: fp32 within 1e-5 relative L2,
// bf16 within 2e-2 (CPUs with native bf16 only), int8 within 6e-2 (calibrated on the same committed images,
// as the shipped calibration is until the simulator's frames exist); the same frame twice is bit-identical.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <map>

#include <unistd.h>

#include "h2rat/vision.h"
#include "onednn_test_support.h"
#include "vision/onednn/int8_calibration.h"
#include "vision/onednn/vgg16_graph.h"

namespace h2rat {
namespace {

using onednn_test::relative_l2;

constexpr int kThreads = 2;
constexpr size_t kMaxImages = 4;  // keeps the suite to ~half a minute on 2 cores

class OnednnParity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    trunk_ = onednn_test::trunk_or_empty();
    if (!trunk_.empty()) images_ = onednn_test::test_image_paths(kMaxImages);
  }

  // OpenCV dnn's features for every image, computed on first use (not for skipped tests).
  static const std::vector<float>& reference(const std::string& path) {
    if (reference_.empty()) {
      EncoderOptions options;
      options.trunk_path = trunk_;
      options.backend = Backend::opencv;
      options.precision = Precision::fp32;
      options.threads = kThreads;
      std::unique_ptr<FrameEncoder> opencv;
      const Status st = FrameEncoder::open(options, opencv);
      EXPECT_TRUE(st.ok()) << st.message();
      for (const std::string& p : images_) {
        std::vector<float> f(kFeatureCount, 0.f);
        if (opencv) {
          const Status e = opencv->encode(onednn_test::read_image(p), f.data());
          EXPECT_TRUE(e.ok()) << p << ": " << e.message();
        }
        reference_[p] = std::move(f);
      }
    }
    return reference_.at(path);
  }

  void SetUp() override {
    if (trunk_.empty()) GTEST_SKIP() << onednn_test::kNoTrunk;
    ASSERT_FALSE(images_.empty()) << "no committed test images under tests/vision/images";
  }

  static std::unique_ptr<FrameEncoder> open(Precision precision, const std::string& trunk) {
    EncoderOptions options;
    options.trunk_path = trunk;
    options.backend = Backend::onednn;
    options.precision = precision;
    options.threads = kThreads;
    std::unique_ptr<FrameEncoder> encoder;
    const Status st = FrameEncoder::open(options, encoder);
    EXPECT_TRUE(st.ok()) << precision_name(precision) << ": " << st.message();
    return encoder;
  }

  // Encodes every image and checks the relative L2 against OpenCV dnn's features.
  static void expect_close_to_opencv(FrameEncoder& encoder, double tolerance) {
    for (const std::string& path : images_) {
      std::vector<float> f(kFeatureCount, -1.f);
      const Status st = encoder.encode(onednn_test::read_image(path), f.data());
      ASSERT_TRUE(st.ok()) << path << ": " << st.message();
      const double err = relative_l2(f, reference(path));
      std::printf("  %s %s: relative L2 vs OpenCV dnn %.3g\n", precision_name(encoder.info().precision),
                  std::filesystem::path(path).filename().c_str(), err);
      EXPECT_LT(err, tolerance) << path;
    }
  }

  static std::string trunk_;
  static std::vector<std::string> images_;
  static std::map<std::string, std::vector<float>> reference_;
};
std::string OnednnParity::trunk_;
std::vector<std::string> OnednnParity::images_;
std::map<std::string, std::vector<float>> OnednnParity::reference_;

TEST_F(OnednnParity, Fp32MatchesOpenCvDnn) {
  auto encoder = open(Precision::fp32, trunk_);
  ASSERT_TRUE(encoder);
  EXPECT_EQ(encoder->info().backend, Backend::onednn);
  EXPECT_EQ(encoder->info().precision, Precision::fp32);
  EXPECT_EQ(encoder->info().isa, onednn::cpu_capabilities().isa);
  expect_close_to_opencv(*encoder, 1e-5);
}

TEST_F(OnednnParity, Bf16WithinTwoPercent) {
  if (!onednn::cpu_capabilities().native_bf16)
    GTEST_SKIP() << "this CPU (oneDNN ISA " << onednn::cpu_capabilities().isa
                 << ") has no native bf16; the bf16 backend refuses it";
  auto encoder = open(Precision::bf16, trunk_);
  ASSERT_TRUE(encoder);
  EXPECT_EQ(encoder->info().precision, Precision::bf16);
  expect_close_to_opencv(*encoder, 2e-2);
}

// Calibrates into a scratch copy of the trunk's folder (links to the trunk and manifest), exactly as
// h2rat_calibrate does, then runs int8 from there.
TEST_F(OnednnParity, Int8WithinSixPercent) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("h2rat-onednn-int8-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path trunk = dir / fs::path(trunk_).filename();
  fs::create_symlink(fs::absolute(trunk_), trunk);
  fs::create_symlink(fs::absolute(trunk_ + ".manifest.json"), trunk.string() + ".manifest.json");

  EncoderOptions options;
  options.trunk_path = trunk.string();
  options.threads = kThreads;
  onednn::Int8Calibration calibration;
  Status st = onednn::calibrate_int8(options, images_, "committed test images (tests/vision/images)", calibration,
                                     nullptr);
  ASSERT_TRUE(st.ok()) << st.message();
  st = onednn::write_int8_calibration(onednn::int8_calibration_path(trunk.string()), calibration);
  ASSERT_TRUE(st.ok()) << st.message();

  auto encoder = open(Precision::int8, trunk.string());
  ASSERT_TRUE(encoder);
  EXPECT_EQ(encoder->info().precision, Precision::int8);
  expect_close_to_opencv(*encoder, 6e-2);
  encoder.reset();
  fs::remove_all(dir);
}

TEST_F(OnednnParity, SameFrameTwiceGivesIdenticalFeatures) {
  auto encoder = open(Precision::fp32, trunk_);
  ASSERT_TRUE(encoder);
  const cv::Mat image = onednn_test::read_image(images_.front());
  const cv::Mat other = onednn_test::read_image(images_.back());
  std::vector<float> first(kFeatureCount), between(kFeatureCount), second(kFeatureCount);
  ASSERT_TRUE(encoder->encode(image, first.data()).ok());
  ASSERT_TRUE(encoder->encode(other, between.data()).ok());  // buffers hold another frame in between
  ASSERT_TRUE(encoder->encode(image, second.data()).ok());
  EXPECT_EQ(std::memcmp(first.data(), second.data(), first.size() * sizeof(float)), 0);
}

}  // namespace
}  // namespace h2rat
