// Preprocessing: exact values and channel order, every supported image kind maps to what its 8-bit BGR
// equivalent gives, and unusable images are bad_image, never a crash.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "vision/preprocess.h"

namespace h2rat {
namespace {

constexpr int kSize = 448;
constexpr std::size_t kPlane = static_cast<std::size_t>(kSize) * kSize;

TrunkPreprocessing hed_bgr() {
  TrunkPreprocessing p;
  p.rgb = false;
  p.scale = 1.f;
  p.mean = {104.00699f, 116.66877f, 122.67892f};
  p.std = {1.f, 1.f, 1.f};
  p.input_size = kSize;
  return p;
}

TrunkPreprocessing torchvision_rgb() {
  TrunkPreprocessing p;
  p.rgb = true;
  p.scale = 1.f / 255.f;
  p.mean = {0.485f, 0.456f, 0.406f};
  p.std = {0.229f, 0.224f, 0.225f};
  p.input_size = kSize;
  return p;
}

cv::Mat random_bgr(int rows, int cols, unsigned seed) {
  cv::Mat m(rows, cols, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  return m;
}

std::vector<float> run(FramePreprocessor& p, const cv::Mat& image) {
  std::vector<float> out(p.output_count(), -12345.f);
  const Status s = p.run(image, out.data());
  EXPECT_TRUE(s) << s.message();
  return out;
}

TEST(Preprocess, BgrTrunkSubtractsTheMeanPerChannel) {
  FramePreprocessor p(hed_bgr());
  cv::Mat image = random_bgr(kSize, kSize, 1);
  const std::vector<float> out = run(p, image);
  for (int y : {0, 17, 447}) {
    for (int x : {0, 300, 447}) {
      const cv::Vec3b px = image.at<cv::Vec3b>(y, x);
      const std::size_t i = static_cast<std::size_t>(y) * kSize + x;
      EXPECT_FLOAT_EQ(out[i], px[0] - 104.00699f);              // B plane first
      EXPECT_FLOAT_EQ(out[kPlane + i], px[1] - 116.66877f);
      EXPECT_FLOAT_EQ(out[2 * kPlane + i], px[2] - 122.67892f);
    }
  }
}

TEST(Preprocess, RgbTrunkSwapsChannelsAndNormalises) {
  FramePreprocessor p(torchvision_rgb());
  cv::Mat image = random_bgr(kSize, kSize, 2);
  const std::vector<float> out = run(p, image);
  const cv::Vec3b px = image.at<cv::Vec3b>(5, 9);
  const std::size_t i = 5 * kSize + 9;
  EXPECT_NEAR(out[i], (px[2] / 255.f - 0.485f) / 0.229f, 1e-6);  // R plane first
  EXPECT_NEAR(out[kPlane + i], (px[1] / 255.f - 0.456f) / 0.224f, 1e-6);
  EXPECT_NEAR(out[2 * kPlane + i], (px[0] / 255.f - 0.406f) / 0.225f, 1e-6);
}

TEST(Preprocess, GreyEqualsReplicatedBgr) {
  FramePreprocessor p(hed_bgr());
  cv::Mat grey(kSize, kSize, CV_8UC1);
  cv::randu(grey, 0, 256);
  cv::Mat bgr;
  cv::merge(std::vector<cv::Mat>{grey, grey, grey}, bgr);
  EXPECT_EQ(run(p, grey), run(p, bgr));
}

TEST(Preprocess, BgraDropsAlpha) {
  FramePreprocessor p(hed_bgr());
  cv::Mat bgr = random_bgr(kSize, kSize, 3);
  cv::Mat alpha(kSize, kSize, CV_8UC1);
  cv::randu(alpha, 0, 256);
  std::vector<cv::Mat> planes;
  cv::split(bgr, planes);
  planes.push_back(alpha);
  cv::Mat bgra;
  cv::merge(planes, bgra);
  EXPECT_EQ(run(p, bgra), run(p, bgr));
}

TEST(Preprocess, SixteenBitAndFloatMatchTheirEightBitImage) {
  FramePreprocessor p(hed_bgr());
  cv::Mat bgr = random_bgr(kSize, kSize, 4);
  cv::Mat wide, unit;
  bgr.convertTo(wide, CV_16U, 257.0);  // 255 -> 65535
  bgr.convertTo(unit, CV_32F, 1.0 / 255.0);
  const std::vector<float> expected = run(p, bgr);
  EXPECT_EQ(run(p, wide), expected);
  EXPECT_EQ(run(p, unit), expected);
}

TEST(Preprocess, OtherSizesAreResizedBilinearly) {
  FramePreprocessor p(hed_bgr());
  for (cv::Size size : {cv::Size(640, 360), cv::Size(100, 700), cv::Size(1, 1), cv::Size(3000, 2)}) {
    cv::Mat image = random_bgr(size.height, size.width, 5);
    cv::Mat resized;
    cv::resize(image, resized, cv::Size(kSize, kSize), 0, 0, cv::INTER_LINEAR);
    EXPECT_EQ(run(p, image), run(p, resized)) << size;
  }
  // A 1x1 frame is one colour everywhere.
  cv::Mat one(1, 1, CV_8UC3, cv::Scalar(10, 20, 30));
  const std::vector<float> out = run(p, one);
  EXPECT_FLOAT_EQ(out[0], 10 - 104.00699f);
  EXPECT_FLOAT_EQ(out[kPlane - 1], 10 - 104.00699f);
  EXPECT_FLOAT_EQ(out[3 * kPlane - 1], 30 - 122.67892f);
}

TEST(Preprocess, RegionsOfInterestAreReadThroughTheirStride) {
  FramePreprocessor p(hed_bgr());
  cv::Mat big = random_bgr(600, 700, 6);
  cv::Mat roi = big(cv::Rect(50, 60, kSize, kSize));
  ASSERT_FALSE(roi.isContinuous());
  EXPECT_EQ(run(p, roi), run(p, roi.clone()));
}

TEST(Preprocess, SameFrameTwiceGivesTheSameInput) {
  FramePreprocessor p(hed_bgr());
  cv::Mat image = random_bgr(333, 444, 7);
  EXPECT_EQ(run(p, image), run(p, image));
}

TEST(Preprocess, UnusableImagesAreBadImage) {
  FramePreprocessor p(hed_bgr());
  std::vector<float> out(p.output_count());
  const int dims3[3] = {4, 4, 4};
  const std::vector<std::pair<const char*, cv::Mat>> cases = {
      {"empty", cv::Mat()},
      {"0x0", cv::Mat(0, 0, CV_8UC3)},
      {"0 rows", cv::Mat(0, 10, CV_8UC3)},
      {"2 channels", cv::Mat(8, 8, CV_8UC2, cv::Scalar(1, 2))},
      {"5 channels", cv::Mat(8, 8, CV_8UC(5))},  // contents do not matter: rejected first
      {"64F", cv::Mat(8, 8, CV_64FC3, cv::Scalar::all(0.5))},
      {"8S", cv::Mat(8, 8, CV_8SC3, cv::Scalar::all(1))},
      {"3-d", cv::Mat(3, dims3, CV_8UC1, cv::Scalar(0))},
  };
  for (const auto& [name, image] : cases) {
    const Status s = p.run(image, out.data());
    EXPECT_EQ(s.code(), StatusCode::bad_image) << name << ": " << s.message();
  }
  cv::Mat fine = random_bgr(8, 8, 8);
  EXPECT_EQ(p.run(fine, nullptr).code(), StatusCode::invalid_argument);
}

}  // namespace
}  // namespace h2rat
