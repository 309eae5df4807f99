// h2rat_infer answering on the real VGG16 trunk (random-weight fixture head: the answers mean nothing, but
// every path and the output schema are exercised). Four frame encodings in all, so the suite stays short:
// one --image --json --overlay run, one --batch run (many requests on the same frame, encoded once), one
// --video run of two frames with a 10,000-character reminder holding invalid UTF-8.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "cli_test_support.h"

namespace {

using namespace h2rat_cli_testing;
using nlohmann::json;

const std::string kImage = std::string(H2RAT_SOURCE_DIR) + "/tests/vision/images/cup_on_table.png";
const std::string kOtherTrunkModel = std::string(H2RAT_SOURCE_DIR) + "/tests/core/fixtures/reference_model.safetensors";
const std::string kReminder = "your fingers will not close around that cup";

class InferAnswers : public ::testing::Test {
 protected:
  // The fixture head re-labelled with the real trunk's SHA-256 (tests/infer/make_fixture_model.py), made once.
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const std::string cmd = "/usr/bin/python3 " + quote(std::string(H2RAT_TEST_DIR) + "/make_fixture_model.py") + " " +
                            quote(model()) + " > " + quote(dir_->file("py.log")) + " 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << read_file(dir_->file("py.log"));
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string model() { return dir_->file("real_trunk_model.safetensors"); }
  static RunResult infer(const std::string& args, const std::string& stdin_file = "") {
    return run_command(H2RAT_INFER_BINARY, args + " --threads 2", *dir_, stdin_file);
  }
  static TempDir* dir_;
};
TempDir* InferAnswers::dir_ = nullptr;

// Checks one answer object against the README's schema; returns its layer-2 attention.
std::vector<float> check_schema(const json& j, bool batch) {
  std::set<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.insert(it.key());
  std::set<std::string> expected{"type", "probabilities", "attention", "attention_layer1", "focus", "correction",
                                 "tokens", "unknown_words", "timing_ms", "backend", "precision", "algorithm",
                                 "isa", "recurrent", "reminder_kernel"};
  if (batch) expected.insert({"line", "truncated"});
  EXPECT_EQ(keys, expected);
  double psum = 0;
  std::string best;
  double best_p = -1;
  for (auto it = j["probabilities"].begin(); it != j["probabilities"].end(); ++it) {
    psum += it.value().get<double>();
    if (it.value().get<double>() > best_p) best_p = it.value().get<double>(), best = it.key();
  }
  EXPECT_EQ(j["probabilities"].size(), 4u);
  EXPECT_NEAR(psum, 1.0, 1e-5);
  EXPECT_EQ(j["type"], best);
  const std::vector<float> att = j["attention"].get<std::vector<float>>();
  EXPECT_EQ(att.size(), 196u);
  EXPECT_EQ(j["attention_layer1"].size(), 196u);
  EXPECT_NEAR(std::accumulate(att.begin(), att.end(), 0.0), 1.0, 1e-4);
  for (int c = 0; c < 14; ++c) EXPECT_EQ(att[c], 0.f) << "the fixture's border ring of 1 is suppressed";
  EXPECT_EQ(j["focus"].size(), 5u);
  for (const json& f : j["focus"]) {
    const int row = f["row"], col = f["col"];
    EXPECT_EQ(f["box"], json({col * 32, row * 32, col * 32 + 32, row * 32 + 32}));
    EXPECT_FLOAT_EQ(f["weight"].get<float>(), att[row * 14 + col]);
  }
  EXPECT_EQ(j["focus"][0]["weight"].get<float>(), *std::max_element(att.begin(), att.end()));
  EXPECT_TRUE(j["correction"].is_null()) << "a plain image has no entity labels";
  EXPECT_GT(j["timing_ms"]["assess"].get<double>(), 0.0);
  return att;
}

TEST_F(InferAnswers, ImageJsonOverlayAndBatchAgree) {
  const std::string overlay = dir_->file("overlay.png");
  RunResult r = infer("--image " + quote(kImage) + " --reminder " + quote(kReminder) + " --json --overlay " + quote(overlay) +
                " --model " + quote(model()));
  ASSERT_EQ(r.code, 0) << r.err;
  const json single = json::parse(r.out);
  const std::vector<float> attention = check_schema(single, false);
  EXPECT_EQ(single["tokens"], json({"your", "fingers", "will", "not", "close", "around", "that", "cup"}));
  EXPECT_EQ(single["unknown_words"], json::array());
  EXPECT_GT(single["timing_ms"]["encode"].get<double>(), 0.0);
  const cv::Mat picture = cv::imread(overlay);
  ASSERT_FALSE(picture.empty()) << "no overlay PNG";
  const cv::Mat frame = cv::imread(kImage);
  EXPECT_EQ(picture.cols, frame.cols);
  EXPECT_GT(picture.rows, frame.rows);  // the frame plus the caption strip

  // --batch: the same request answers bit for bit the same; the frame is encoded once for all requests.
  const std::string long_reminder = [] {
    std::string s;
    while (s.size() < 10000) s += "move the arm left ";
    return s.substr(0, 10000);
  }();
  std::ostringstream requests;
  requests << json({{"image", kImage}, {"reminder", kReminder}}).dump() << "\n"
           << json({{"image", kImage}, {"reminder", long_reminder}}).dump() << "\n"
           << "\n"  // a blank line is skipped
           << json({{"image", kImage}, {"reminder", std::string("put\0it on the plate", 19)}}).dump() << "\n"
           << json({{"image", kImage}, {"reminder", "zorp blick"}}).dump() << "\n"
           << json({{"image", kImage}, {"reminder", ""}}).dump() << "\n"
           << json({{"image", dir_->file("missing.png")}, {"reminder", "the cup"}}).dump() << "\n"
           << "{not json\n"
           << json({{"reminder", "no image"}}).dump() << "\n";
  write_file(dir_->file("requests.jsonl"), requests.str());
  r = infer("--batch --model " + quote(model()), dir_->file("requests.jsonl"));
  EXPECT_EQ(r.code, 2) << "the first failed line was a usage error (empty reminder)\n" << r.err;
  std::vector<json> lines;
  std::istringstream out(r.out);
  for (std::string line; std::getline(out, line);) lines.push_back(json::parse(line));
  ASSERT_EQ(lines.size(), 8u) << r.out;
  EXPECT_EQ(check_schema(lines[0], true), attention);
  EXPECT_GT(lines[0]["timing_ms"]["encode"].get<double>(), 0.0);
  EXPECT_EQ(lines[1]["timing_ms"]["encode"].get<double>(), 0.0) << "the frame was encoded again";
  EXPECT_EQ(lines[1]["truncated"], true);
  EXPECT_EQ(lines[1]["tokens"].size(), 32u);
  EXPECT_EQ(lines[2]["line"], 4);
  EXPECT_EQ(lines[2]["tokens"], json({"put", "it", "on", "the", "plate"}));  // NUL separates words
  EXPECT_EQ(lines[3]["unknown_words"], json({"zorp", "blick"}));
  EXPECT_EQ(lines[4]["exit_code"], 2);
  EXPECT_TRUE(contains(lines[4]["error"], "no words"));
  EXPECT_EQ(lines[5]["exit_code"], 3);
  EXPECT_TRUE(contains(lines[5]["error"], "cannot read image"));
  EXPECT_EQ(lines[6]["exit_code"], 2);
  EXPECT_EQ(lines[7]["exit_code"], 2);
  for (int i = 0; i < 4; ++i) check_schema(lines[i], true);
}

TEST_F(InferAnswers, VideoTextAnswerWithLongInvalidUtf8Reminder) {
  // 6 frames at 4 fps: --at 0.6 s is frame 2; --frames 2 assesses frames 2..3 and reports their mean.
  const cv::Mat frame = cv::imread(kImage);
  ASSERT_FALSE(frame.empty());
  const std::string clip = dir_->file("clip.avi");
  cv::VideoWriter writer(clip, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 4.0, frame.size());
  ASSERT_TRUE(writer.isOpened());
  for (int i = 0; i < 6; ++i) writer.write(frame);
  writer.release();
  std::string reminder;
  while (reminder.size() < 10000) reminder += "the gripper \xff\xfe is too high ";
  reminder.resize(10000);
  const RunResult r = infer("--video " + quote(clip) + " --at 0.6 --frames 2 --reminder " + quote(reminder) +
                      " --model " + quote(kOtherTrunkModel) + " --allow-trunk-mismatch");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.err, "frame 2")) << r.err;
  EXPECT_TRUE(contains(r.err, "assessing frames 2..3")) << r.err;
  EXPECT_TRUE(contains(r.err, "cut to its first 32 words")) << r.err;
  EXPECT_TRUE(contains(r.err, "mismatch allowed")) << "the override still warns: " << r.err;
  EXPECT_TRUE(contains(r.out, "(p = ")) << r.out;
  EXPECT_TRUE(contains(r.out, "attention: region row ")) << r.out;
  EXPECT_TRUE(contains(r.out, "px of the 448x448 frame")) << r.out;
  EXPECT_TRUE(contains(r.out, "tokens: the gripper is too high the gripper")) << r.out;
  EXPECT_TRUE(contains(r.out, "timing: encode ")) << r.out;
}

}  // namespace
