// oneDNN trunk vs OpenCV dnn (the reference) on the committed test images: fp32 within 1e-5 relative L2 with
// the direct convolution and with our Winograd F(4x4,3x3) (every transform kernel this CPU runs) and oneDNN's
// own Winograd (where the CPU has it), bf16 within 2e-2 (CPUs with native bf16 only), int8 within 6e-2
// calibrated on these same images, and with the shipped calibration (made on simulator train frames) on the
// committed simulator test frames; the same frame twice is bit-identical, Winograd included.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <map>

#include <unistd.h>

#include "h2rat/vision.h"
#include "onednn_test_support.h"
#include "vision/onednn/int8_calibration.h"
#include "vision/onednn/onednn_trunk.h"
#include "vision/onednn/vgg16_graph.h"
#include "vision/onednn/winograd_kernels.h"
#include "vision/preprocess.h"
#include "vision/trunk_manifest.h"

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
  static void TearDownTestSuite() { opencv_.reset(); }  // before static destruction, not during it

  // OpenCV dnn's features of an image, computed on first use (not for skipped tests).
  static const std::vector<float>& reference(const std::string& path) {
    auto it = reference_.find(path);
    if (it != reference_.end()) return it->second;
    if (!opencv_) {
      EncoderOptions options;
      options.trunk_path = trunk_;
      options.backend = Backend::opencv;
      options.precision = Precision::fp32;
      options.threads = kThreads;
      const Status st = FrameEncoder::open(options, opencv_);
      EXPECT_TRUE(st.ok()) << st.message();
    }
    std::vector<float> f(kFeatureCount, 0.f);
    if (opencv_) {
      const Status e = opencv_->encode(onednn_test::read_image(path), f.data());
      EXPECT_TRUE(e.ok()) << path << ": " << e.message();
    }
    return reference_[path] = std::move(f);
  }

  // The simulator's frames committed for the shipped model's regression test (test split, tests/model/frames).
  static std::vector<std::string> simulator_frames() {
    namespace fs = std::filesystem;
    std::vector<std::string> paths;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(fs::path(H2RAT_SOURCE_DIR) / "tests" / "model" / "frames", ec))
      if (e.path().extension() == ".png") paths.push_back(e.path().string());
    std::sort(paths.begin(), paths.end());
    return paths;
  }

  void SetUp() override {
    if (trunk_.empty()) GTEST_SKIP() << onednn_test::kNoTrunk;
    ASSERT_FALSE(images_.empty()) << "no committed test images under tests/vision/images";
  }

  static std::unique_ptr<FrameEncoder> open(Precision precision, const std::string& trunk,
                                            Algorithm algorithm = Algorithm::direct) {
    EncoderOptions options;
    options.trunk_path = trunk;
    options.backend = Backend::onednn;
    options.precision = precision;
    options.algorithm = algorithm;
    options.threads = kThreads;
    std::unique_ptr<FrameEncoder> encoder;
    const Status st = FrameEncoder::open(options, encoder);
    EXPECT_TRUE(st.ok()) << precision_name(precision) << ": " << st.message();
    return encoder;
  }

  // Encodes every image (the committed test images unless told) and checks the relative L2 against
  // OpenCV dnn's features.
  static void expect_close_to_opencv(FrameEncoder& encoder, double tolerance) {
    expect_close_to_opencv(encoder, tolerance, images_);
  }
  static void expect_close_to_opencv(FrameEncoder& encoder, double tolerance,
                                     const std::vector<std::string>& images) {
    for (const std::string& path : images) {
      std::vector<float> f(kFeatureCount, -1.f);
      const Status st = encoder.encode(onednn_test::read_image(path), f.data());
      ASSERT_TRUE(st.ok()) << path << ": " << st.message();
      const double err = relative_l2(f, reference(path));
      std::printf("  %s %s %s: relative L2 vs OpenCV dnn %.3g\n", precision_name(encoder.info().precision),
                  algorithm_name(encoder.info().algorithm), std::filesystem::path(path).filename().c_str(), err);
      EXPECT_LT(err, tolerance) << path;
    }
  }

  static std::string trunk_;
  static std::vector<std::string> images_;
  static std::map<std::string, std::vector<float>> reference_;
  static std::unique_ptr<FrameEncoder> opencv_;
};
std::string OnednnParity::trunk_;
std::vector<std::string> OnednnParity::images_;
std::map<std::string, std::vector<float>> OnednnParity::reference_;
std::unique_ptr<FrameEncoder> OnednnParity::opencv_;

TEST_F(OnednnParity, Fp32MatchesOpenCvDnn) {
  auto encoder = open(Precision::fp32, trunk_);
  ASSERT_TRUE(encoder);
  EXPECT_EQ(encoder->info().backend, Backend::onednn);
  EXPECT_EQ(encoder->info().precision, Precision::fp32);
  EXPECT_EQ(encoder->info().isa, onednn::cpu_capabilities().isa);
  expect_close_to_opencv(*encoder, 1e-5);
}

// Our Winograd trunk as users run it (the best transforms for this CPU). Its layers measure ~1e-6 against a
// double-precision direct convolution (winograd_test), and 12 of them stay well inside direct fp32's 1e-5.
TEST_F(OnednnParity, WinogradFp32MatchesOpenCvDnn) {
  auto encoder = open(Precision::fp32, trunk_, Algorithm::winograd);
  ASSERT_TRUE(encoder);
  EXPECT_EQ(encoder->info().algorithm, Algorithm::winograd);
  expect_close_to_opencv(*encoder, 1e-5);
}

// Every transform kernel this CPU runs, on the whole trunk (one image: the portable kernel is slow).
TEST_F(OnednnParity, WinogradEveryKernelMatchesOpenCvDnn) {
  TrunkManifest manifest;
  ASSERT_TRUE(read_trunk_manifest(trunk_, manifest).ok());
  std::vector<onednn::VggConv> convs;
  ASSERT_TRUE(onednn::read_vgg16_convs(trunk_, convs).ok());
  FramePreprocessor preprocessor(manifest.preprocessing);
  const std::string& image = images_.front();
  using onednn::winograd::KernelChoice;
  for (KernelChoice choice : {KernelChoice::generic, KernelChoice::avx2, KernelChoice::avx512}) {
    const onednn::winograd::Kernels* kernels = onednn::winograd::winograd_kernels(choice);
    if (kernels == nullptr) continue;  // not on this CPU
    std::unique_ptr<onednn::Vgg16Graph> graph;
    const Status st = onednn::Vgg16Graph::build(convs, onednn::GraphPrecision::fp32, nullptr, kThreads, graph,
                                                onednn::ConvAlgorithm::winograd, choice);
    ASSERT_TRUE(st.ok()) << st.message();
    EXPECT_STREQ(graph->winograd_kernel(), kernels->name);
    ASSERT_TRUE(preprocessor.run(onednn_test::read_image(image), graph->input()).ok());
    std::vector<float> f(kFeatureCount, -1.f);
    ASSERT_TRUE(graph->run(f.data()).ok());
    const double err = relative_l2(f, reference(image));
    std::printf("  winograd %s kernel: relative L2 vs OpenCV dnn %.3g\n", kernels->name, err);
    EXPECT_LT(err, 1e-5) << kernels->name;
  }
}

// oneDNN's own convolution_winograd, which benchmarks compare: only where oneDNN has it (AVX-512).
TEST_F(OnednnParity, OnednnWinogradMatchesOpenCvDnnWhereAvailable) {
  TrunkManifest manifest;
  ASSERT_TRUE(read_trunk_manifest(trunk_, manifest).ok());
  EncoderOptions options;
  options.trunk_path = trunk_;
  options.precision = Precision::fp32;
  options.threads = kThreads;
  std::unique_ptr<FrameEncoder> encoder;
  const Status st = open_onednn_trunk(options, manifest, onednn::ConvAlgorithm::onednn_winograd, encoder);
  if (!st) {
    EXPECT_EQ(st.code(), StatusCode::unsupported) << st.message();
    GTEST_SKIP() << "this CPU (oneDNN ISA " << onednn::cpu_capabilities().isa
                 << ") has no oneDNN Winograd convolution kernel: " << st.message();
  }
  EXPECT_EQ(encoder->info().algorithm, Algorithm::winograd);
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

// The calibration file users run (third_party_weights/, calibrated on simulator frames of the train split), on
// the committed simulator frames of the test split: frames like those it was made for, none of them among
// its own. (On the committed test images above, which are not camera frames, it is not held to 6e-2: flat
// saturated synthetic colours, shapes.png, go past its clips; docs/benchmarks.md has the figures.)
TEST_F(OnednnParity, Int8WithTheShippedCalibrationWithinSixPercent) {
  if (!std::filesystem::exists(onednn::int8_calibration_path(trunk_)))
    GTEST_SKIP() << "no calibration file beside " << trunk_ << " (the shipped one is beside the committed trunk)";
  const std::vector<std::string> frames = simulator_frames();
  ASSERT_FALSE(frames.empty()) << "no committed simulator frames under tests/model/frames";
  auto encoder = open(Precision::int8, trunk_);
  ASSERT_TRUE(encoder);
  EXPECT_EQ(encoder->info().precision, Precision::int8);
  expect_close_to_opencv(*encoder, 6e-2, frames);
}

TEST_F(OnednnParity, SameFrameTwiceGivesIdenticalFeatures) {
  for (Algorithm algorithm : {Algorithm::direct, Algorithm::winograd}) {
  auto encoder = open(Precision::fp32, trunk_, algorithm);
  ASSERT_TRUE(encoder);
  const cv::Mat image = onednn_test::read_image(images_.front());
  const cv::Mat other = onednn_test::read_image(images_.back());
  std::vector<float> first(kFeatureCount), between(kFeatureCount), second(kFeatureCount);
  ASSERT_TRUE(encoder->encode(image, first.data()).ok());
  ASSERT_TRUE(encoder->encode(other, between.data()).ok());  // buffers hold another frame in between
  ASSERT_TRUE(encoder->encode(image, second.data()).ok());
  EXPECT_EQ(std::memcmp(first.data(), second.data(), first.size() * sizeof(float)), 0) << algorithm_name(algorithm);
  }
}

}  // namespace
}  // namespace h2rat
