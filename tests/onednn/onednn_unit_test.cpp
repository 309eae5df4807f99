// The oneDNN backend's choices and refusals: precision and algorithm selection, bf16 on CPUs without it, int8
// without or with a wrong calibration file, Winograd in another precision or on OpenCV dnn, unreadable trunks,
// bad images.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "h2rat/vision.h"
#include "onednn_test_support.h"
#include "vision/onednn/int8_calibration.h"
#include "vision/onednn/onednn_trunk.h"
#include "vision/onednn/vgg16_graph.h"
#include "vision/onednn/vgg16_weights.h"
#include "vision/onednn/winograd_kernels.h"

namespace h2rat {
namespace {

namespace fs = std::filesystem;

fs::path scratch_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("h2rat-onednn-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// The trunk and its manifest linked into `dir`, without a calibration file beside them.
fs::path uncalibrated_trunk(const fs::path& dir, const std::string& trunk) {
  const fs::path linked = dir / "vgg16-trunk.onnx";
  fs::create_symlink(fs::absolute(trunk), linked);
  fs::create_symlink(fs::absolute(trunk + ".manifest.json"), linked.string() + ".manifest.json");
  return linked;
}

Status open_onednn(Precision precision, const std::string& trunk, std::unique_ptr<FrameEncoder>& out,
                   Algorithm algorithm = Algorithm::auto_select, Backend backend = Backend::onednn) {
  EncoderOptions options;
  options.trunk_path = trunk;
  options.backend = backend;
  options.precision = precision;
  options.algorithm = algorithm;
  options.threads = 1;
  return FrameEncoder::open(options, out);
}

// Where our Winograd has vector transforms (AVX2 or AVX-512), fp32 runs it unless told otherwise.
bool winograd_is_the_fp32_default() {
  const onednn::winograd::Kernels* k = onednn::winograd::winograd_kernels(onednn::winograd::KernelChoice::automatic);
  return k != nullptr && k->lanes > 1;
}

onednn::Int8Calibration some_calibration(const std::string& sha) {
  onednn::Int8Calibration c;
  c.trunk_sha256 = sha;
  c.frames = "test";
  c.images = {"a.png"};
  for (int i = 0; i < onednn::kVggConvCount; ++i) {
    c.layers.push_back("conv" + std::to_string(i));
    c.ranges.conv_output_max[i] = 1.5f + static_cast<float>(i);
  }
  return c;
}

TEST(OnednnCalibrationFile, RoundTrips) {
  const fs::path dir = scratch_dir("roundtrip");
  const std::string path = (dir / "t.json").string();
  ASSERT_TRUE(onednn::write_int8_calibration(path, some_calibration("abc")).ok());
  onednn::Int8Calibration back;
  const Status st = onednn::read_int8_calibration(path, "abc", back);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(back.layers.size(), static_cast<size_t>(onednn::kVggConvCount));
  for (int i = 0; i < onednn::kVggConvCount; ++i)
    EXPECT_FLOAT_EQ(back.ranges.conv_output_max[i], 1.5f + static_cast<float>(i));
  fs::remove_all(dir);
}

TEST(OnednnCalibrationFile, RefusesAnotherTrunk) {
  const fs::path dir = scratch_dir("othertrunk");
  const std::string path = (dir / "t.json").string();
  ASSERT_TRUE(onednn::write_int8_calibration(path, some_calibration("aaaa")).ok());
  onednn::Int8Calibration back;
  const Status st = onednn::read_int8_calibration(path, "bbbb", back);
  EXPECT_EQ(st.code(), StatusCode::bad_trunk);
  EXPECT_NE(std::string(st.message()).find("recalibrate"), std::string::npos) << st.message();
  fs::remove_all(dir);
}

TEST(OnednnCalibrationFile, RefusesMalformedFiles) {
  const fs::path dir = scratch_dir("malformed");
  const std::string path = (dir / "t.json").string();
  onednn::Int8Calibration back;
  EXPECT_EQ(onednn::read_int8_calibration(path, "x", back).code(), StatusCode::not_found);
  std::ofstream(path) << "{ not json";
  EXPECT_EQ(onednn::read_int8_calibration(path, "x", back).code(), StatusCode::bad_trunk);
  onednn::Int8Calibration bad = some_calibration("x");
  bad.ranges.conv_output_max[3] = -1.f;
  ASSERT_TRUE(onednn::write_int8_calibration(path, bad).ok());
  EXPECT_EQ(onednn::read_int8_calibration(path, "x", back).code(), StatusCode::bad_trunk);
  std::ofstream(path) << R"({"format": "h2rat-int8-calibration/1", "trunk_sha256": "x", "layers": []})";
  EXPECT_EQ(onednn::read_int8_calibration(path, "x", back).code(), StatusCode::bad_trunk);
  fs::remove_all(dir);
}

TEST(OnednnWeights, RefusesFilesThatAreNotTheTrunk) {
  const fs::path dir = scratch_dir("weights");
  std::vector<onednn::VggConv> convs;
  EXPECT_EQ(onednn::read_vgg16_convs((dir / "missing.onnx").string(), convs).code(), StatusCode::bad_trunk);
  std::ofstream(dir / "text.onnx") << "this is not a protobuf";
  EXPECT_EQ(onednn::read_vgg16_convs((dir / "text.onnx").string(), convs).code(), StatusCode::bad_trunk);
  EXPECT_TRUE(convs.empty());
  std::unique_ptr<onednn::Vgg16Graph> graph;
  EXPECT_EQ(onednn::Vgg16Graph::build(convs, onednn::GraphPrecision::fp32, nullptr, 1, graph).code(),
            StatusCode::bad_trunk);
  fs::remove_all(dir);
}

TEST(OnednnCpu, ReportsAnIsa) {
  const onednn::CpuCapabilities cpu = onednn::cpu_capabilities();
  EXPECT_FALSE(cpu.isa.empty());
  EXPECT_NE(cpu.isa, "unknown");
  if (cpu.native_bf16) {
    EXPECT_NE(cpu.isa.find("avx512"), std::string::npos) << cpu.isa;
  }
}

class OnednnWithTrunk : public ::testing::Test {
 protected:
  void SetUp() override {
    trunk_ = onednn_test::trunk_or_empty();
    if (trunk_.empty()) GTEST_SKIP() << onednn_test::kNoTrunk;
  }
  std::string trunk_;
};

// auto's rule on every kind of CPU oneDNN can report, whatever this machine is.
TEST(OnednnAuto, PicksInt8WithVnniThenBf16ThenFp32) {
  auto cpu = [](const char* isa, bool bf16, bool vnni) {
    onednn::CpuCapabilities c;
    c.isa = isa;
    c.native_bf16 = bf16;
    c.int8_vnni = vnni;
    return c;
  };
  using onednn::GraphPrecision;
  for (bool calibrated : {false, true}) {
    EXPECT_EQ(onednn::auto_graph_precision(cpu("avx2", false, false), calibrated), GraphPrecision::fp32);
    EXPECT_EQ(onednn::auto_graph_precision(cpu("avx512_core", false, false), calibrated), GraphPrecision::fp32);
  }
  EXPECT_EQ(onednn::auto_graph_precision(cpu("avx2_vnni", false, true), true), GraphPrecision::int8);
  EXPECT_EQ(onednn::auto_graph_precision(cpu("avx512_core_vnni", false, true), true), GraphPrecision::int8);
  EXPECT_EQ(onednn::auto_graph_precision(cpu("avx512_core_bf16", true, true), true), GraphPrecision::int8);
  EXPECT_EQ(onednn::auto_graph_precision(cpu("avx512_core_amx", true, true), true), GraphPrecision::int8);
  // Without a calibration file: the next choice.
  EXPECT_EQ(onednn::auto_graph_precision(cpu("avx512_core_vnni", false, true), false), GraphPrecision::fp32);
  EXPECT_EQ(onednn::auto_graph_precision(cpu("avx512_core_amx", true, true), false), GraphPrecision::bf16);
}

TEST(OnednnCpu, VnniComesWithEveryBf16Isa) {
  const onednn::CpuCapabilities c = onednn::cpu_capabilities();
  if (c.native_bf16) {
    EXPECT_TRUE(c.int8_vnni) << c.isa;
  }
}

TEST_F(OnednnWithTrunk, AutoPicksWhatThisCpuRunsFastest) {
  std::unique_ptr<FrameEncoder> encoder;
  const Status st = open_onednn(Precision::auto_select, trunk_, encoder);
  ASSERT_TRUE(st.ok()) << st.message();
  const onednn::CpuCapabilities cpu = onednn::cpu_capabilities();
  onednn::Int8Calibration calibration;
  const bool calibrated = onednn::read_int8_calibration(onednn::int8_calibration_path(trunk_),
                                                        encoder->info().trunk_sha256, calibration).ok();
  const Precision expected = cpu.int8_vnni && calibrated ? Precision::int8
                             : cpu.native_bf16           ? Precision::bf16
                                                         : Precision::fp32;
  EXPECT_EQ(encoder->info().precision, expected) << cpu.isa;
  EXPECT_EQ(encoder->info().backend, Backend::onednn);
  EXPECT_FALSE(encoder->info().trunk_sha256.empty());
}

TEST_F(OnednnWithTrunk, AutoWithoutCalibrationNeverPicksInt8) {
  const fs::path dir = scratch_dir("autonocalib");
  const fs::path trunk = uncalibrated_trunk(dir, trunk_);
  std::unique_ptr<FrameEncoder> encoder;
  const Status st = open_onednn(Precision::auto_select, trunk.string(), encoder);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(encoder->info().precision, onednn::cpu_capabilities().native_bf16 ? Precision::bf16 : Precision::fp32);
  fs::remove_all(dir);
}

TEST_F(OnednnWithTrunk, Bf16IsRefusedWithoutNativeSupport) {
  if (onednn::cpu_capabilities().native_bf16) GTEST_SKIP() << "this CPU has native bf16";
  std::unique_ptr<FrameEncoder> encoder;
  const Status st = open_onednn(Precision::bf16, trunk_, encoder);
  EXPECT_EQ(st.code(), StatusCode::unsupported);
  EXPECT_NE(std::string(st.message()).find("bf16"), std::string::npos) << st.message();
  EXPECT_FALSE(encoder);
}

TEST_F(OnednnWithTrunk, Int8WithoutCalibrationIsUnsupported) {
  const fs::path dir = scratch_dir("nocalib");
  const fs::path trunk = uncalibrated_trunk(dir, trunk_);
  std::unique_ptr<FrameEncoder> encoder;
  const Status st = open_onednn(Precision::int8, trunk.string(), encoder);
  EXPECT_EQ(st.code(), StatusCode::unsupported);
  EXPECT_NE(std::string(st.message()).find("h2rat_calibrate"), std::string::npos) << st.message();
  fs::remove_all(dir);
}

TEST(EncoderAlgorithm, NamesRoundTrip) {
  for (Algorithm a : {Algorithm::auto_select, Algorithm::direct, Algorithm::winograd}) {
    Algorithm parsed = Algorithm::direct;
    ASSERT_TRUE(parse_algorithm(algorithm_name(a), parsed)) << algorithm_name(a);
    EXPECT_EQ(parsed, a);
  }
  Algorithm parsed = Algorithm::direct;
  EXPECT_FALSE(parse_algorithm("fft", parsed));
  EXPECT_FALSE(parse_algorithm("", parsed));
}

TEST_F(OnednnWithTrunk, WinogradRunsFp32AndSaysSo) {
  std::unique_ptr<FrameEncoder> encoder;
  for (Precision p : {Precision::auto_select, Precision::fp32}) {
    const Status st = open_onednn(p, trunk_, encoder, Algorithm::winograd);
    ASSERT_TRUE(st.ok()) << st.message();
    EXPECT_EQ(encoder->info().algorithm, Algorithm::winograd);
    EXPECT_EQ(encoder->info().precision, Precision::fp32);
    EXPECT_NE(encoder->info().convolution.find("winograd"), std::string::npos) << encoder->info().convolution;
  }
  // backend auto with winograd asked for: oneDNN (OpenCV dnn has none)
  ASSERT_TRUE(open_onednn(Precision::auto_select, trunk_, encoder, Algorithm::winograd, Backend::auto_select).ok());
  EXPECT_EQ(encoder->info().backend, Backend::onednn);
  EXPECT_EQ(encoder->info().algorithm, Algorithm::winograd);
}

TEST_F(OnednnWithTrunk, WinogradIsRefusedInOtherPrecisionsAndOnOpenCv) {
  std::unique_ptr<FrameEncoder> encoder;
  for (Precision p : {Precision::bf16, Precision::int8}) {
    const Status st = open_onednn(p, trunk_, encoder, Algorithm::winograd);
    EXPECT_EQ(st.code(), StatusCode::unsupported) << precision_name(p);
    EXPECT_NE(std::string(st.message()).find(p == Precision::int8 && !fs::exists(trunk_ + ".int8-calibration.json")
                                                 ? "int8"
                                                 : "fp32"),
              std::string::npos)
        << st.message();
    EXPECT_FALSE(encoder);
  }
  const Status st = open_onednn(Precision::fp32, trunk_, encoder, Algorithm::winograd, Backend::opencv);
  EXPECT_EQ(st.code(), StatusCode::unsupported);
  EXPECT_NE(std::string(st.message()).find("winograd"), std::string::npos) << st.message();
}

TEST_F(OnednnWithTrunk, Fp32PicksWinogradWhereItHasVectorKernels) {
  std::unique_ptr<FrameEncoder> encoder;
  ASSERT_TRUE(open_onednn(Precision::fp32, trunk_, encoder).ok());
  EXPECT_EQ(encoder->info().algorithm, winograd_is_the_fp32_default() ? Algorithm::winograd : Algorithm::direct);
  ASSERT_TRUE(open_onednn(Precision::fp32, trunk_, encoder, Algorithm::direct).ok());
  EXPECT_EQ(encoder->info().algorithm, Algorithm::direct);
  EXPECT_EQ(encoder->info().convolution, "direct (oneDNN)");
  // int8 and bf16 keep the direct convolution
  if (fs::exists(trunk_ + ".int8-calibration.json")) {
    ASSERT_TRUE(open_onednn(Precision::int8, trunk_, encoder).ok());
    EXPECT_EQ(encoder->info().algorithm, Algorithm::direct);
  }
}

TEST_F(OnednnWithTrunk, CalibrationRefusesTheWinogradGraph) {
  std::vector<onednn::VggConv> convs;
  ASSERT_TRUE(onednn::read_vgg16_convs(trunk_, convs).ok());
  std::unique_ptr<onednn::Vgg16Graph> graph;
  ASSERT_TRUE(onednn::Vgg16Graph::build(convs, onednn::GraphPrecision::fp32, nullptr, 1, graph,
                                        onednn::ConvAlgorithm::winograd)
                  .ok());
  struct Ignore : onednn::ActivationObserver {
    void observe(int, const float*, size_t) override {}
  } observer;
  std::vector<float> f(kFeatureCount);
  EXPECT_EQ(graph->run_observed(f.data(), observer).code(), StatusCode::invalid_argument);
  // and a Winograd graph in int8 is refused at build
  onednn::Int8Ranges ranges;
  ranges.conv_output_max.fill(1.f);
  EXPECT_EQ(onednn::Vgg16Graph::build(convs, onednn::GraphPrecision::int8, &ranges, 1, graph,
                                      onednn::ConvAlgorithm::winograd)
                .code(),
            StatusCode::unsupported);
}

TEST_F(OnednnWithTrunk, EncodeRejectsBadInput) {
  std::unique_ptr<FrameEncoder> encoder;
  ASSERT_TRUE(open_onednn(Precision::fp32, trunk_, encoder).ok());
  std::vector<float> f(kFeatureCount);
  EXPECT_EQ(encoder->encode(cv::Mat(), f.data()).code(), StatusCode::bad_image);
  EXPECT_EQ(encoder->encode(cv::Mat(8, 8, CV_8UC2, cv::Scalar(1)), f.data()).code(), StatusCode::bad_image);
  EXPECT_EQ(encoder->encode(cv::Mat(8, 8, CV_8UC3, cv::Scalar(1)), nullptr).code(), StatusCode::invalid_argument);
}

}  // namespace
}  // namespace h2rat
