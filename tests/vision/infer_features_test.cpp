// h2rat_infer --dump-features: a numpy-readable (14, 14, 512) float32 file equal to the library's features,
// and the documented exit codes for bad input (runs the built binary; needs the real trunk).
#include <gtest/gtest.h>

#include <cstdlib>
#include <sys/wait.h>

#include <opencv2/imgcodecs.hpp>

#include "h2rat/vision.h"
#include "vision_test_support.h"

namespace h2rat {
namespace {

using namespace vision_testing;

// Runs h2rat_infer with the arguments (stderr into a file) and returns its exit status.
int infer(const std::string& args, const TempDir& dir) {
  const std::string command = std::string("'") + H2RAT_INFER_BINARY + "' " + args + " 2> '" + dir.file("stderr") + "'";
  const int rc = std::system(command.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(InferDumpFeatures, WritesRegionMajorFloat32Npy) {
  const std::string trunk = require_trunk();
  ASSERT_FALSE(trunk.empty());
  TempDir dir;
  const std::string image = image_path("shapes.png");
  ASSERT_EQ(infer("--image '" + image + "' --dump-features '" + dir.file("f.npy") + "' --backend opencv --threads 2",
                  dir), 0) << read_file(dir.file("stderr"));
  std::vector<int> shape;
  std::vector<float> dumped;
  std::string error;
  ASSERT_TRUE(read_npy_float32(dir.file("f.npy"), shape, dumped, error)) << error;
  EXPECT_EQ(shape, (std::vector<int>{14, 14, 512}));

  std::unique_ptr<FrameEncoder> encoder;
  ASSERT_TRUE(open_opencv_encoder(trunk, 2, encoder));
  std::vector<float> features(kFeatureCount);
  ASSERT_TRUE(encoder->encode(cv::imread(image, cv::IMREAD_UNCHANGED), features.data()));
  EXPECT_EQ(dumped, features);
}

TEST(InferDumpFeatures, ExitCodes) {
  TempDir dir;
  const std::string out = " --dump-features '" + dir.file("f.npy") + "'";
  const std::string image = " --image '" + image_path("shapes.png") + "'";
  write_file(dir.file("not_an_image.png"), "this is text, not a PNG\n");

  EXPECT_EQ(infer("--image '" + dir.file("missing.png") + "'" + out, dir), 3);
  EXPECT_NE(read_file(dir.file("stderr")).find("cannot read image"), std::string::npos);
  EXPECT_EQ(infer("--image '" + dir.file("not_an_image.png") + "'" + out, dir), 3);
  EXPECT_EQ(infer(image + out + " --trunk '" + dir.file("absent.onnx") + "'", dir), 5);
  EXPECT_NE(read_file(dir.file("stderr")).find("get-vgg16-trunk.sh"), std::string::npos);
  EXPECT_EQ(infer(image + out + " --trunk '" + fixture_path("wrong_output.onnx") + "' --backend opencv", dir), 5);
  EXPECT_EQ(infer(image + out + " --backend cuda", dir), 2);
  EXPECT_EQ(infer(image + out + " --threads -3", dir), 2);
  EXPECT_EQ(infer(out, dir), 2);    // no --image
  EXPECT_EQ(infer(image, dir), 2);  // nothing to do
  EXPECT_EQ(infer("--bogus", dir), 2);
  EXPECT_EQ(infer("--help", dir), 0);
  EXPECT_FALSE(std::ifstream(dir.file("f.npy")).good());  // no failed run wrote an output
}

}  // namespace
}  // namespace h2rat
