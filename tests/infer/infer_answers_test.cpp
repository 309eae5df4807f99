// h2rat_infer answering on the real VGG16 trunk (random-weight fixture head: the answers mean nothing, but
// every path and the output schema are exercised). Few frame encodings, so the suite stays short: one --image
// --json --overlay run, one --batch run (many requests on the same frame, encoded once), one --video run of
// two frames with a 10,000-character reminder holding invalid UTF-8, and the labels, box-convention and
// warning runs (a 1280x720 frame with boxes, an id image, an 8x8 and a one-colour frame).
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "cli_test_support.h"
#include "h2rat/labels.h"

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
std::vector<float> check_schema(const json& j, bool batch, bool labelled = false) {
  std::set<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.insert(it.key());
  std::set<std::string> expected{"type", "probabilities", "attention", "attention_layer1", "frame_size", "focus",
                                 "correction", "correction_probability", "correction_text", "attended_entity",
                                 "attended_share", "labels", "tokens", "unknown_words", "dropped_bytes", "warnings",
                                 "model",
                                 "timing_ms", "backend", "precision", "algorithm", "isa", "recurrent",
                                 "reminder_kernel"};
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
  const int width = j["frame_size"]["width"], height = j["frame_size"]["height"];
  for (const json& f : j["focus"]) {
    const int row = f["row"], col = f["col"];
    EXPECT_EQ(f["box_448"], json({col * 32, row * 32, col * 32 + 32, row * 32 + 32}));
    const std::array<int, 4> b = h2rat::region_box(row, col, width, height);
    EXPECT_EQ(f["box"], json({b[0], b[1], b[2], b[3]})) << "boxes are in the input frame's pixels";
    EXPECT_FLOAT_EQ(f["weight"].get<float>(), att[row * 14 + col]);
  }
  EXPECT_EQ(j["focus"][0]["weight"].get<float>(), *std::max_element(att.begin(), att.end()));
  if (!labelled) {
    EXPECT_TRUE(j["correction"].is_null()) << "a plain image has no entity labels";
    EXPECT_TRUE(j["labels"].is_null());
  }
  EXPECT_TRUE(contains(j["model"]["path"], ".safetensors")) << j["model"];
  EXPECT_EQ(j["model"]["sha256"].get<std::string>().size(), 64u);
  EXPECT_TRUE(j["warnings"].is_array());
  EXPECT_GT(j["timing_ms"]["assess"].get<double>(), 0.0);
  return att;
}

// Invalid UTF-8 is read as word breaks, and said so: a warning on stderr and "dropped_bytes" in the JSON.
TEST_F(InferAnswers, InvalidBytesInTheReminderAreReportedNotSilentlyDropped) {
  RunResult r = infer("--image " + quote(kImage) + " --reminder " + quote("bad \xff\xfe utf8 cup") + " --json --model " +
                      quote(model()));
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["dropped_bytes"], 2);
  EXPECT_TRUE(contains(r.err, "warning: the reminder has 2 bytes that are not valid UTF-8")) << r.err;
  ASSERT_FALSE(j["warnings"].empty());
  EXPECT_TRUE(contains(j["warnings"][0], "2 bytes that are not valid UTF-8")) << j["warnings"];
  r = infer("--image " + quote(kImage) + " --reminder " + quote("the \xff cup") + " --model " + quote(model()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.err, "1 byte that is not valid UTF-8")) << r.err;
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
  EXPECT_EQ(single["dropped_bytes"], 0);
  EXPECT_GT(single["timing_ms"]["encode"].get<double>(), 0.0);
  const cv::Mat picture = cv::imread(overlay);
  ASSERT_FALSE(picture.empty()) << "no overlay PNG";
  const cv::Mat frame = cv::imread(kImage);
  EXPECT_EQ(picture.cols, frame.cols);
  EXPECT_GT(picture.rows, frame.rows);  // the frame plus the margin below it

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
  EXPECT_EQ(lines[3]["warnings"][0], "no word of the reminder is in the model's vocabulary; the answer rests on the "
                                     "frame alone");
  EXPECT_EQ(lines[4]["exit_code"], 2);
  EXPECT_TRUE(contains(lines[4]["error"], "no words"));
  EXPECT_EQ(lines[5]["exit_code"], 3);
  EXPECT_TRUE(contains(lines[5]["error"], "cannot read image"));
  EXPECT_EQ(lines[6]["exit_code"], 2);
  EXPECT_EQ(lines[7]["exit_code"], 2);
  for (int i = 0; i < 4; ++i) check_schema(lines[i], true);
}

// Reads the answers of a --batch run, one JSON object a line.
std::vector<json> json_lines(const std::string& out) {
  std::vector<json> lines;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) lines.push_back(json::parse(line));
  return lines;
}

bool has_warning(const json& j, const std::string& part) {
  for (const json& w : j["warnings"])
    if (contains(w.get<std::string>(), part)) return true;
  return false;
}

// One box convention on a 1280x720 frame: the text, the JSON and the overlay give the focus box in the same
// input-frame pixels; the overlay is the frame at the same coordinates (a margin below it); boxes and polygons
// as labels name the attended thing and a correction; a name the model does not know is reported.
TEST_F(InferAnswers, TextJsonAndOverlayAgreeOnTheFocusBoxOfA1280x720Frame) {
  cv::Mat frame;
  cv::resize(cv::imread(kImage), frame, cv::Size(1280, 720), 0, 0, cv::INTER_CUBIC);
  const std::string image = dir_->file("hd.png"), overlay = dir_->file("hd-overlay.png"), labels = dir_->file("hd-labels.json");
  ASSERT_TRUE(cv::imwrite(image, frame));
  write_file(labels, json::array({{{"name", "table"}, {"box", {0, 400, 1280, 720}}, {"support", true}},
                                  {{"name", "cup"}, {"box", {420, 180, 860, 470}}},
                                  {{"name", "gripper"}, {"polygon", {{600, 0}, {720, 0}, {720, 190}, {600, 190}}}},
                                  {{"name", "water_cup"}, {"box", {0, 0, 200, 200}}}})
                         .dump());
  const std::string args = "--image " + quote(image) + " --reminder " + quote("the zorp cup is too high") +
                           " --labels " + quote(labels) + " --model " + quote(model());
  RunResult r = infer(args + " --json --overlay " + quote(overlay));
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  check_schema(j, false, true);
  EXPECT_EQ(j["frame_size"], json({{"width", 1280}, {"height", 720}}));
  const std::set<std::string> legend{"table", "cup", "gripper"};
  ASSERT_TRUE(j["attended_entity"].is_string()) << j.dump();
  EXPECT_TRUE(legend.count(j["attended_entity"].get<std::string>())) << j["attended_entity"];
  EXPECT_TRUE(j["correction"].is_string()) << "labels given: a correction is recommended";
  EXPECT_GT(j["correction_probability"].get<double>(), 0.0);
  EXPECT_EQ(j["labels"]["unknown_names"], json({"water_cup"}));
  EXPECT_EQ(j["labels"]["source"], labels);
  EXPECT_TRUE(has_warning(j, "does not know 'water_cup'")) << j["warnings"];
  EXPECT_TRUE(has_warning(j, "the word 'zorp'")) << j["warnings"];
  EXPECT_TRUE(contains(r.err, "warning: the model's correction table does not know 'water_cup'")) << r.err;
  EXPECT_TRUE(contains(r.err, "warning: the model does not know the word 'zorp'")) << r.err;
  const json box = j["focus"][0]["box"];
  const int x0 = box[0], y0 = box[1], x1 = box[2], y1 = box[3];

  // The text answer: the same box, the correction with what it is about, the model that answered.
  r = infer(args);
  ASSERT_EQ(r.code, 0) << r.err;
  char expected[128];
  std::snprintf(expected, sizeof(expected), "box x %d..%d y %d..%d px of the 1280x720 frame", x0, x1, y0, y1);
  EXPECT_TRUE(contains(r.out, expected)) << expected << "\n" << r.out;
  EXPECT_TRUE(contains(r.out, "correction: " + j["correction"].get<std::string>() + " (p = ")) << r.out;
  EXPECT_TRUE(contains(r.out, "about the " + j["attended_entity"].get<std::string>() + " (the attended thing: ")) << r.out;
  EXPECT_TRUE(contains(r.out, "model: " + model() + " (SHA-256 " + j["model"]["sha256"].get<std::string>().substr(0, 12)))
      << r.out;
  EXPECT_TRUE(contains(r.out, "zorp?")) << r.out;

  // The overlay: the frame at the same pixel coordinates with a margin below; drawing the JSON box on it
  // changes nothing (it is drawn there already), the line just outside it is the black contrast line.
  const cv::Mat picture = cv::imread(overlay);
  ASSERT_EQ(picture.cols, 1280);
  ASSERT_GT(picture.rows, 720);
  cv::Mat drawn = picture.clone();
  cv::rectangle(drawn, cv::Point(x0, y0), cv::Point(x1 - 1, y1 - 1), cv::Scalar(60, 255, 60), 1);
  cv::Mat diff;
  cv::absdiff(drawn, picture, diff);
  EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0) << "the JSON box " << box << " is not where the overlay draws it";
  for (int x = x0; x < x1; ++x) {
    if (y0 > 0) {
      EXPECT_EQ(picture.at<cv::Vec3b>(y0 - 1, x), cv::Vec3b(0, 0, 0)) << x;
    }
    EXPECT_EQ(picture.at<cv::Vec3b>(y1, x), cv::Vec3b(0, 0, 0)) << x;
  }
  // The border ring has no attention, so its pixels are the frame's own: nothing shifted the picture.
  cv::Mat corner_diff;
  cv::absdiff(picture(cv::Rect(0, 0, 40, 20)), frame(cv::Rect(0, 0, 40, 20)), corner_diff);
  EXPECT_EQ(cv::countNonZero(corner_diff.reshape(1)), 0) << "the overlay is not the frame at its own coordinates";
}

// Both label formats, as files and inline in --batch lines, and the simulator's id-image form.
TEST_F(InferAnswers, LabelsAsAnIdImageOrAsShapesNameAnEntityOfTheirLegend) {
  // An id image with its legend (the form `h2rat_sim render --labels` writes): cup left, plate right, the table
  // along the bottom, a spoon the model does not know in the top-left corner.
  cv::Mat ids(448, 448, CV_16UC1, cv::Scalar(3));
  ids(cv::Rect(224, 0, 224, 448)).setTo(7);
  ids(cv::Rect(0, 384, 448, 64)).setTo(9);
  ids(cv::Rect(0, 0, 64, 64)).setTo(11);
  ASSERT_TRUE(cv::imwrite(dir_->file("ids.png"), ids));
  const std::string labels = dir_->file("labels.json");
  write_file(labels, json({{"id_image", "ids.png"},
                           {"legend", {{{"id", 3}, {"name", "cup"}}, {{"id", 7}, {"name", "plate"}},
                                       {{"id", 9}, {"name", "table"}, {"support", true}}, {{"id", 11}, {"name", "spoon"}}}}})
                         .dump());
  RunResult r = infer("--image " + quote(kImage) + " --reminder " + quote(kReminder) + " --labels " + quote(labels) +
                      " --json --model " + quote(model()));
  ASSERT_EQ(r.code, 0) << r.err;
  const json single = json::parse(r.out);
  check_schema(single, false, true);
  const std::set<std::string> legend{"cup", "plate", "table"};
  ASSERT_TRUE(single["attended_entity"].is_string()) << single.dump();
  EXPECT_TRUE(legend.count(single["attended_entity"].get<std::string>())) << single["attended_entity"];
  EXPECT_TRUE(single["correction"].is_string());
  EXPECT_EQ(single["labels"]["labelled_regions"], 192) << "all but the spoon's four regions";
  EXPECT_EQ(single["labels"]["unknown_names"], json({"spoon"}));

  // --batch: the id image by file, shapes inline, no labels, a broken label file: one encoding for all.
  std::ostringstream requests;
  requests << json({{"image", kImage}, {"reminder", kReminder}, {"labels", labels}}).dump() << "\n"
           << json({{"image", kImage}, {"reminder", kReminder},
                    {"labels", {{{"name", "bowl"}, {"box", {0, 0, 448, 448}}}}}}).dump() << "\n"
           << json({{"image", kImage}, {"reminder", kReminder}}).dump() << "\n"
           << json({{"image", kImage}, {"reminder", kReminder}, {"labels", {{{"name", "bowl"}}}}}).dump() << "\n"
           << json({{"image", kImage}, {"reminder", kReminder}, {"labels", dir_->file("none.json")}}).dump() << "\n";
  write_file(dir_->file("label-requests.jsonl"), requests.str());
  r = infer("--batch --model " + quote(model()), dir_->file("label-requests.jsonl"));
  EXPECT_EQ(r.code, 3) << r.err;
  const std::vector<json> lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), 5u) << r.out;
  EXPECT_EQ(lines[0]["attended_entity"], single["attended_entity"]);
  EXPECT_EQ(lines[0]["correction"], single["correction"]);
  EXPECT_EQ(lines[0]["attention"], single["attention"]);
  EXPECT_EQ(lines[1]["attended_entity"], "bowl") << "every region is the bowl's";
  EXPECT_EQ(lines[1]["labels"]["source"], "inline");
  EXPECT_TRUE(lines[1]["correction"].is_string());
  EXPECT_TRUE(lines[2]["correction"].is_null()) << "a line without labels does not inherit the previous line's";
  EXPECT_EQ(lines[3]["exit_code"], 3);
  EXPECT_TRUE(contains(lines[3]["error"], "has neither \"box\" nor \"polygon\"")) << lines[3];
  EXPECT_EQ(lines[4]["exit_code"], 3);
  EXPECT_TRUE(contains(lines[4]["error"], "does not exist")) << lines[4];
  EXPECT_EQ(lines[1]["timing_ms"]["encode"].get<double>(), 0.0) << "the frame was encoded again";
}

// Frames an answer cannot be trusted on are answered with a warning, on stderr and in "warnings".
TEST_F(InferAnswers, TinyAndOneColourFramesAreAnsweredWithAWarning) {
  cv::Mat tiny(8, 8, CV_8UC3);
  cv::randu(tiny, 0, 255);
  ASSERT_TRUE(cv::imwrite(dir_->file("tiny.png"), tiny));
  ASSERT_TRUE(cv::imwrite(dir_->file("grey.png"), cv::Mat(448, 448, CV_8UC3, cv::Scalar(128, 128, 128))));
  RunResult r = infer("--image " + quote(dir_->file("tiny.png")) + " --reminder " + quote(kReminder) +
                      " --json --model " + quote(model()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.err, "warning: the frame is 8x8 pixels, far smaller than the 448x448 the trunk sees")) << r.err;
  json j = json::parse(r.out);
  EXPECT_TRUE(has_warning(j, "the frame is 8x8 pixels")) << j["warnings"];
  EXPECT_FALSE(has_warning(j, "one colour")) << j["warnings"];
  const std::array<int, 4> b = h2rat::region_box(j["focus"][0]["row"], j["focus"][0]["col"], 8, 8);
  EXPECT_EQ(j["focus"][0]["box"], json({b[0], b[1], b[2], b[3]}));
  write_file(dir_->file("grey.jsonl"), json({{"image", dir_->file("grey.png")}, {"reminder", kReminder}}).dump() + "\n");
  r = infer("--batch --model " + quote(model()), dir_->file("grey.jsonl"));
  ASSERT_EQ(r.code, 0) << r.err;
  j = json::parse(r.out);
  EXPECT_TRUE(has_warning(j, "100 % of the frame is one colour")) << j["warnings"];
  EXPECT_FALSE(has_warning(j, "far smaller")) << j["warnings"];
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
  EXPECT_TRUE(contains(r.out, "correction: none (no entity labels: give --labels FILE")) << r.out;
  EXPECT_TRUE(contains(r.out, "tokens: the gripper is too high the gripper")) << r.out;
  EXPECT_TRUE(contains(r.out, "timing: encode ")) << r.out;
}

}  // namespace
