// h2rat_infer on bad input: every failure below happens before a frame is encoded (so the suite stays fast)
// and each must give its documented exit code and a message that says what is wrong.
//   2 usage: unknown flags, missing values, conflicting options, reminders with no words
//   3 unreadable input: missing file, not an image, not a video, --at beyond the clip
//   4 bad model: missing, garbage, truncated, $H2RAT_MODEL pointing nowhere
//   5 trunk: a model trained on another trunk, a missing trunk
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "cli_test_support.h"

namespace {

using namespace h2rat_cli_testing;

const std::string kImage = std::string(H2RAT_SOURCE_DIR) + "/tests/vision/images/cup_on_table.png";
const std::string kOtherTrunkModel = std::string(H2RAT_SOURCE_DIR) + "/tests/core/fixtures/reference_model.safetensors";

class InferErrors : public ::testing::Test {
 protected:
  RunResult infer(const std::string& args, const std::string& env = "") {
    return run_command(H2RAT_INFER_BINARY, args, dir_, "", env);
  }
  void expect(const std::string& args, int code, const std::string& message, const std::string& env = "") {
    const RunResult r = infer(args, env);
    EXPECT_EQ(r.code, code) << args << "\nstderr: " << r.err;
    EXPECT_TRUE(contains(r.err, message)) << args << "\nexpected '" << message << "' in stderr: " << r.err;
    EXPECT_TRUE(r.out.empty()) << args << " printed an answer on failure: " << r.out;
  }
  std::string model_arg() const { return " --model " + quote(kOtherTrunkModel); }
  TempDir dir_;
};

TEST_F(InferErrors, UsageErrorsExit2) {
  const std::string image = " --image " + quote(kImage);
  expect("--bogus", 2, "--bogus");
  expect(image + " --reminder", 2, "--reminder");                       // missing value
  expect("--reminder hi --image", 2, "--image");                        // missing value
  expect(image + " --reminder hi --threads many", 2, "--threads");
  expect(image + " --reminder hi --backend cuda", 2, "--backend");
  expect(image + " --reminder hi --border 9", 2, "--border");
  expect(image + " --video clip.avi --at 1 --reminder hi", 2, "excludes");     // conflicting inputs
  expect("--batch" + image, 2, "excludes");
  expect(image + " --at 1 --reminder hi", 2, "--at");                    // --at needs --video
  expect(image + " --frames 3 --reminder hi", 2, "--frames");
  expect("--reminder hi", 2, "give --image");                            // no input
  expect(image, 2, "nothing to do");
  expect(image + " --json", 2, "need --reminder");
}

TEST_F(InferErrors, RemindersWithNoWordsExit2) {
  const std::string image = " --image " + quote(kImage) + model_arg();
  expect(image + " --reminder ''", 2, "the reminder is empty");
  expect(image + " --reminder '   '", 2, "the reminder is empty");
  // Only separators: refused by the library's tokenizer, before the trunk is even opened.
  expect(image + " --reminder '?! ... ,;'", 2, "no words");
  expect(image + " --reminder " + quote(std::string("\xff\xfe\x80", 3)), 2, "no words");  // invalid UTF-8 only
}

TEST_F(InferErrors, UnreadableInputExit3) {
  write_file(dir_.file("text.png"), "this is text, not a PNG\n");
  expect("--image " + quote(dir_.file("missing.png")) + " --reminder hi", 3, "cannot read image");
  expect("--image " + quote(dir_.file("text.png")) + " --reminder hi", 3, "not an image");
  write_file(dir_.file("text.avi"), "not a video either\n");
  expect("--video " + quote(dir_.file("text.avi")) + " --at 0 --reminder hi", 3, "cannot open video");
  expect("--video " + quote(dir_.file("missing.avi")) + " --at 0 --reminder hi", 3, "cannot open video");
  // A 5-frame clip at 10 fps lasts 0.5 s: 0.7 s is beyond it.
  cv::VideoWriter writer(dir_.file("clip.avi"), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(64, 48));
  ASSERT_TRUE(writer.isOpened());
  for (int i = 0; i < 5; ++i) writer.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(10 * i, 80, 160)));
  writer.release();
  expect("--video " + quote(dir_.file("clip.avi")) + " --at 0.7 --reminder hi", 3, "beyond the end");
}

TEST_F(InferErrors, BadModelExit4) {
  const std::string args = " --image " + quote(kImage) + " --reminder 'the cup'";
  expect(args + " --model " + quote(dir_.file("absent.safetensors")), 4, "cannot load the model");
  write_file(dir_.file("garbage.safetensors"), "\x10\x00\x00\x00\x00\x00\x00\x00{not json at all}");
  expect(args + " --model " + quote(dir_.file("garbage.safetensors")), 4, "cannot load the model");
  const std::string model = read_file(kOtherTrunkModel);
  write_file(dir_.file("truncated.safetensors"), model.substr(0, model.size() / 2));
  expect(args + " --model " + quote(dir_.file("truncated.safetensors")), 4, "cannot load the model");
  write_file(dir_.file("empty.safetensors"), "");
  expect(args + " --model " + quote(dir_.file("empty.safetensors")), 4, "cannot load the model");
  // No --model: $H2RAT_MODEL is the only place looked at when set, and a wrong one is said plainly.
  expect(args, 4, "no model at " + dir_.file("nowhere.safetensors"),
         "H2RAT_MODEL=" + quote(dir_.file("nowhere.safetensors")));
  expect("--batch --model " + quote(dir_.file("garbage.safetensors")), 4, "cannot load the model");
}

TEST_F(InferErrors, TrunkProblemsExit5) {
  const std::string args = " --image " + quote(kImage) + " --reminder 'the cup'" + model_arg();
  // The fixture model records a trunk SHA-256 of 00..01: not the exported VGG16 trunk.
  expect(args, 5, "is not the trunk the model was trained on");
  expect("--batch" + model_arg(), 5, "is not the trunk the model was trained on");
  expect(args + " --trunk " + quote(dir_.file("absent.onnx")), 5, "trunk");
}

TEST_F(InferErrors, AMistypedOptionIsNamedWithTheNearestKnownOne) {
  expect("--imgae out/frame.png --reminder hi", 2, "h2rat_infer: unknown option --imgae (did you mean --image?)");
  expect("--image " + quote(kImage) + " --reminder hi --overlya o.png", 2, "unknown option --overlya (did you mean --overlay?)");
  expect("--image " + quote(kImage) + " --reminder hi --label l.json", 2, "(did you mean --labels?)");
  expect("--image " + quote(kImage) + " --reminder hi --qqqqqqqq", 2, "unknown option --qqqqqqqq (see --help)");
}

TEST_F(InferErrors, ADirectoryIsReportedAsADirectory) {
  expect("--image " + quote(dir_.file("")) + " --reminder hi" + model_arg(), 3, "it is a directory, not a file");
  expect("--image " + quote(kImage) + " --reminder hi --labels " + quote(dir_.file("")) + model_arg(), 3,
         "is a directory, not a file");
}

TEST_F(InferErrors, BadLabelFilesExit3NamingWhatIsWrong) {
  const std::string image = "--image " + quote(kImage) + " --reminder hi" + model_arg() + " --labels ";
  expect(image + quote(dir_.file("missing.json")), 3, "does not exist");
  write_file(dir_.file("garbage.json"), "{not json");
  expect(image + quote(dir_.file("garbage.json")), 3, "not JSON");
  write_file(dir_.file("object.json"), "{\"boxes\": 3}");
  expect(image + quote(dir_.file("object.json")), 3, "expected a list of named boxes or polygons");
  write_file(dir_.file("box.json"), "[{\"name\": \"cup\", \"box\": [10, 10, 5, 20]}]");
  expect(image + quote(dir_.file("box.json")), 3, "the box needs x1 > x0 and y1 > y0");
  write_file(dir_.file("ids.json"), "{\"id_image\": \"nowhere.png\", \"legend\": []}");
  expect(image + quote(dir_.file("ids.json")), 3, "nowhere.png does not exist");
  write_file(dir_.file("nolegend.json"), "{\"id_image\": \"x.png\"}");
  expect(image + quote(dir_.file("nolegend.json")), 3, "needs its \"legend\"");
  cv::imwrite(dir_.file("colour-ids.png"), cv::Mat(8, 8, CV_8UC3, cv::Scalar(1, 2, 3)));
  write_file(dir_.file("colour.json"), "{\"id_image\": \"colour-ids.png\", \"legend\": []}");
  expect(image + quote(dir_.file("colour.json")), 3, "must be one channel of 8 or 16 bits");
}

TEST_F(InferErrors, HelpAndVersion) {
  RunResult r = infer("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(contains(r.out, "Exit codes: 0 ok, 1 other failure, 2 usage, 3 unreadable input, 4 bad model"));
  for (const char* flag : {"--image", "--reminder", "--json", "--overlay", "--video", "--at", "--batch", "--model",
                           "--trunk", "--threads", "--border", "--backend", "--precision", "--algorithm",
                           "--allow-trunk-mismatch"})
    EXPECT_TRUE(contains(r.out, flag)) << flag;
  EXPECT_TRUE(contains(r.out, "--labels")) << r.out;
  // Defaults and examples.
  EXPECT_TRUE(contains(r.out, "--backend TEXT:{auto,opencv,onednn}=auto")) << "defaults are shown\n" << r.out;
  EXPECT_TRUE(contains(r.out, "--threads INT:NONNEGATIVE=0")) << r.out;
  EXPECT_TRUE(contains(r.out, "Examples:\n  h2rat_infer --image out/frame.png --reminder")) << r.out;
  r = infer("--version" + model_arg());
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(contains(r.out, "h2rat_infer 0.")) << r.out;
  EXPECT_TRUE(contains(r.out, "fp32 convolution: ")) << r.out;  // which convolution the trunk runs here
  EXPECT_TRUE(contains(r.out, "(commit ")) << r.out;
  EXPECT_TRUE(contains(r.out, "trunk backends: opencv")) << r.out;
  EXPECT_TRUE(contains(r.out, "model: " + kOtherTrunkModel + " (SHA-256 ")) << r.out;
  EXPECT_TRUE(contains(r.out, "trunk: ")) << r.out;
}

}  // namespace
