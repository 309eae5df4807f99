// The oneDNN backend's choices and refusals: precision selection, bf16 on CPUs without it, int8 without or
// with a wrong calibration file, unreadable trunks, bad images.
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

Status open_onednn(Precision precision, const std::string& trunk, std::unique_ptr<FrameEncoder>& out) {
  EncoderOptions options;
  options.trunk_path = trunk;
  options.backend = Backend::onednn;
  options.precision = precision;
  options.threads = 1;
  return FrameEncoder::open(options, out);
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
