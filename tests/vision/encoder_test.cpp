// The OpenCV dnn encoder on the real trunk (third_party_weights/get-vgg16-trunk.sh; the test FAILS without
// it): the file is the committed one, every kind of image a user has encodes to what its 8-bit BGR
// equivalent gives, encoding is deterministic, and unusable images or damaged trunks are clear errors.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "h2rat/vision.h"
#include "io/sha256.h"
#include "vision_test_support.h"

namespace h2rat {
namespace {

using vision_testing::all_finite;
using vision_testing::image_path;

// One encoder for the suite: opening hashes and loads 59 MB.
class OpenCvEncoderTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    trunk_ = vision_testing::require_trunk();
    if (trunk_.empty()) return;
    open_status_ = vision_testing::open_opencv_encoder("", 2, encoder_);  // default trunk search, as an app does
  }
  static void TearDownTestSuite() { encoder_.reset(); }
  void SetUp() override {
    ASSERT_FALSE(trunk_.empty()) << "no trunk";
    ASSERT_TRUE(open_status_) << open_status_.message();
  }

  static std::vector<float> encode(const cv::Mat& image) {
    std::vector<float> f(kFeatureCount, -1.f);
    const Status s = encoder_->encode(image, f.data());
    EXPECT_TRUE(s) << s.message();
    return f;
  }
  static const std::vector<float>& cup_features() {
    static const std::vector<float> f = encode(cv::imread(image_path("cup_on_table.png")));
    return f;
  }

  inline static std::string trunk_;
  inline static Status open_status_;
  inline static std::unique_ptr<FrameEncoder> encoder_;
};

// The SHA-256 get-vgg16-trunk.sh commits for the exported ONNX.
std::string committed_trunk_sha256() {
  std::ifstream in(std::string(H2RAT_SOURCE_DIR) + "/third_party_weights/vgg16-trunk.sha256");
  std::string sha, name;
  while (in >> sha >> name) {
    if (name == "vgg16-trunk.onnx") return sha;
  }
  return "";
}

TEST_F(OpenCvEncoderTest, ReportsTheCommittedTrunk) {
  const EncoderInfo& info = encoder_->info();
  EXPECT_EQ(info.backend, Backend::opencv);
  EXPECT_EQ(info.precision, Precision::fp32);
  EXPECT_EQ(info.isa.rfind("opencv-cpu", 0), 0u) << info.isa;
  EXPECT_EQ(info.trunk_sha256, committed_trunk_sha256());
  std::string actual;
  ASSERT_TRUE(sha256_file(info.trunk_path, actual));
  EXPECT_EQ(info.trunk_sha256, actual);
}

TEST_F(OpenCvEncoderTest, FeaturesArePool5OfReluAndDeterministic) {
  const std::vector<float>& f = cup_features();
  ASSERT_TRUE(all_finite(f));
  int positive = 0;
  for (float v : f) {
    EXPECT_GE(v, 0.f);  // max pool of ReLU outputs
    positive += v > 0.f;
  }
  EXPECT_GT(positive, kFeatureCount / 10);  // a real scene lights up many channels
  // Determinism (same frame, same features, bit for bit) is what the exact comparisons below rely on: the
  // BGRA and 16-bit frames preprocess to the same input as this one, so they must encode identically.
}

TEST_F(OpenCvEncoderTest, BgraAndSixteenBitMatchTheirBgrFrame) {
  const cv::Mat bgr = cv::imread(image_path("cup_on_table.png"));
  cv::Mat bgra, wide;
  cv::cvtColor(bgr, bgra, cv::COLOR_BGR2BGRA);
  bgr.convertTo(wide, CV_16UC3, 257.0);
  EXPECT_EQ(encode(bgra), cup_features());
  EXPECT_EQ(encode(wide), cup_features());
}

TEST_F(OpenCvEncoderTest, GreyMatchesItsReplicatedBgrFrame) {
  const cv::Mat grey = cv::imread(image_path("gripper_grey.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(grey.channels(), 1);
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  EXPECT_EQ(encode(grey), encode(bgr));
}

TEST_F(OpenCvEncoderTest, OddSizesEncode) {
  const cv::Mat wide = cv::imread(image_path("wide_frame.png"));
  ASSERT_EQ(wide.size(), cv::Size(640, 360));
  EXPECT_TRUE(all_finite(encode(wide)));
  EXPECT_TRUE(all_finite(encode(cv::Mat(1, 1, CV_8UC3, cv::Scalar(40, 80, 120)))));
}

TEST_F(OpenCvEncoderTest, UnusableImagesAreErrors) {
  std::vector<float> f(kFeatureCount);
  EXPECT_EQ(encoder_->encode(cv::Mat(), f.data()).code(), StatusCode::bad_image);
  EXPECT_EQ(encoder_->encode(cv::Mat(0, 0, CV_8UC3), f.data()).code(), StatusCode::bad_image);
  EXPECT_EQ(encoder_->encode(cv::Mat(4, 4, CV_64FC3), f.data()).code(), StatusCode::bad_image);
  EXPECT_EQ(encoder_->encode(cv::Mat(4, 4, CV_8UC3), nullptr).code(), StatusCode::invalid_argument);
}

TEST_F(OpenCvEncoderTest, OneThreadGivesTheSameFeatures) {
  std::unique_ptr<FrameEncoder> single;
  ASSERT_TRUE(vision_testing::open_opencv_encoder(trunk_, 1, single));
  std::vector<float> f(kFeatureCount);
  ASSERT_TRUE(single->encode(cv::imread(image_path("cup_on_table.png")), f.data()));
  EXPECT_LT(vision_testing::relative_l2(f, cup_features()), 1e-6);
}

TEST(OpenCvEncoderDamagedTrunk, TruncatedTrunkIsBadTrunk) {
  const std::string trunk = vision_testing::require_trunk();
  ASSERT_FALSE(trunk.empty());
  vision_testing::TempDir dir;
  const std::string bytes = vision_testing::read_file(trunk);
  const std::string cut = dir.file("cut.onnx");
  vision_testing::write_file(cut, bytes.substr(0, bytes.size() / 3));
  std::string sha;
  ASSERT_TRUE(sha256_file(cut, sha));
  std::string manifest = vision_testing::read_file(trunk + ".manifest.json");
  const std::string real_sha = committed_trunk_sha256();
  ASSERT_NE(manifest.find(real_sha), std::string::npos);
  manifest.replace(manifest.find(real_sha), real_sha.size(), sha);
  vision_testing::write_file(cut + ".manifest.json", manifest);

  EncoderOptions o;
  o.trunk_path = cut;
  o.backend = Backend::opencv;
  std::unique_ptr<FrameEncoder> encoder;
  const Status s = FrameEncoder::open(o, encoder);
  EXPECT_EQ(s.code(), StatusCode::bad_trunk) << s.message();
  EXPECT_EQ(encoder, nullptr);
}

}  // namespace
}  // namespace h2rat
