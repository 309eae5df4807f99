// h2rat_infer on the bad inputs of docs/errors.md that tests/infer does not already run: a video with no
// frames, and a model file that parses but holds a NaN weight (exit 4 with the loader's message).
#include <gtest/gtest.h>

#include <opencv2/videoio.hpp>

#include "../core/model_builder.h"
#include "../infer/cli_test_support.h"

namespace {

using namespace h2rat_cli_testing;

const std::string kImage = std::string(H2RAT_SOURCE_DIR) + "/tests/vision/images/cup_on_table.png";
const std::string kModel = std::string(H2RAT_SOURCE_DIR) + "/tests/core/fixtures/reference_model.safetensors";

RunResult infer(const TempDir& dir, const std::string& args) { return run_command(H2RAT_INFER_BINARY, args, dir); }

TEST(InferBadInput, VideoWithNoFramesExit3) {
  TempDir dir;
  {
    cv::VideoWriter writer(dir.file("empty.avi"), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(64, 48));
    ASSERT_TRUE(writer.isOpened());
  }  // released with no frame written
  const RunResult r = infer(dir, "--video " + quote(dir.file("empty.avi")) + " --at 0 --reminder 'the cup' --model " +
                                     quote(kModel));
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_TRUE(contains(r.err, "no frames") || contains(r.err, "cannot open video")) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(InferBadInput, NonFiniteWeightExit4) {
  TempDir dir;
  h2rat::testing::ModelSpec spec = h2rat::testing::random_model(h2rat::testing::small_dims());
  spec.find("answer.bias")->values[1] = std::nanf("");
  const std::vector<std::uint8_t> bytes = spec.bytes();
  write_file(dir.file("nan.safetensors"), std::string(bytes.begin(), bytes.end()));
  const RunResult r =
      infer(dir, "--image " + quote(kImage) + " --reminder 'the cup' --model " + quote(dir.file("nan.safetensors")));
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_TRUE(contains(r.err, "tensor 'answer.bias' has a non-finite value (nan) at index 1")) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

}  // namespace
