// h2rat::Monitor under test: the answer is the one for the newest encoded frame (bit for bit what a Workspace
// gives on that frame's features), a flood of frames from one thread while another asks reminders never
// mixes two frames, never queues (bounded memory), and shutdown is clean.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <fstream>
#include <thread>
#include <unistd.h>

#include "h2rat/monitor.h"

namespace h2rat {
namespace {

const std::string kModelPath = std::string(H2RAT_SOURCE_DIR) + "/tests/core/fixtures/reference_model.safetensors";
constexpr const char* kReminder = "your fingers will not close around that cup";

// Features from the top-left pixel's blue value v: a different, deterministic pattern per v. Sleeps a little
// like a (very fast) trunk so frames pile up behind it.
void features_for_value(int v, float* f) {
  for (int i = 0; i < kFeatureCount; ++i) f[i] = static_cast<float>(((i * 7 + v * 13) % 101) * 0.01 * (1 + v % 3));
}

class PixelEncoder : public FrameEncoder {
 public:
  PixelEncoder(std::string sha, std::chrono::microseconds delay) : delay_(delay) {
    info_.backend = Backend::opencv;
    info_.isa = "test";
    info_.trunk_sha256 = std::move(sha);
  }
  Status encode(const cv::Mat& image, float* features) noexcept override {
    if (image.empty() || image.type() != CV_8UC3) return Status::Error(StatusCode::bad_image, "test: bad image");
    std::this_thread::sleep_for(delay_);
    features_for_value(image.at<cv::Vec3b>(0, 0)[0], features);
    return Status::Ok();
  }
  const EncoderInfo& info() const noexcept override { return info_; }

 private:
  EncoderInfo info_;
  std::chrono::microseconds delay_;
};

cv::Mat frame_with_value(int v, cv::Size size = cv::Size(640, 480)) {
  return cv::Mat(size, CV_8UC3, cv::Scalar(v, 255 - v, 7));
}

std::shared_ptr<const Model> load_model() {
  std::shared_ptr<const Model> m;
  const Status s = Model::load(kModelPath, m);
  EXPECT_TRUE(s) << s.message();
  return m;
}

std::unique_ptr<Monitor> open_monitor(const std::shared_ptr<const Model>& model, std::chrono::microseconds delay) {
  std::unique_ptr<Monitor> monitor;
  const Status s = Monitor::open(model, std::make_unique<PixelEncoder>(model->trunk_sha256(), delay),
                                 MonitorOptions{}, monitor);
  EXPECT_TRUE(s) << s.message();
  return monitor;
}

// What a plain Workspace answers on the frame of value v.
Assessment reference_for_value(const std::shared_ptr<const Model>& model, int v) {
  Workspace ws(model);
  EncodedFrame frame(model);
  std::vector<float> f(kFeatureCount);
  features_for_value(v, f.data());
  EXPECT_TRUE(ws.encode(f.data(), f.size(), frame));
  Assessment a;
  EXPECT_TRUE(ws.assess(frame, kReminder, a));
  return a;
}

bool same(const Assessment& a, const Assessment& b) {
  return a.type == b.type && a.probabilities == b.probabilities && a.attention == b.attention &&
         a.attention_layer1 == b.attention_layer1 && a.token_count == b.token_count;
}

// Sanitizers keep shadow memory and traces that grow with the work done: the bound on RSS growth is looser
// there, still far below what a queue of the flood's frames would take (3.7 GB).
#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
constexpr long kRssGrowthBound = 1l << 30;
#else
constexpr long kRssGrowthBound = 64l << 20;
#endif

// Resident set size of this process, bytes (Linux).
long resident_bytes() {
  long pages = 0, resident = 0;
  std::ifstream("/proc/self/statm") >> pages >> resident;
  return resident * sysconf(_SC_PAGESIZE);
}

TEST(Monitor, AnswersOnTheNewestEncodedFrame) {
  auto model = load_model();
  ASSERT_TRUE(model);
  auto monitor = open_monitor(model, std::chrono::microseconds(0));
  ASSERT_TRUE(monitor);
  Assessment a;
  Status s = monitor->assess(kReminder, a);
  EXPECT_EQ(s.code(), StatusCode::invalid_argument);
  EXPECT_NE(std::string(s.message()).find("no frame"), std::string::npos) << s.message();

  for (int v : {17, 90, 200}) {
    monitor->push_frame(frame_with_value(v), v * 0.5);
    const std::uint64_t seq = monitor->stats().pushed;
    ASSERT_TRUE(monitor->wait_for_encoded(seq, std::chrono::seconds(10)));
    FrameInfo seen;
    ASSERT_TRUE(monitor->assess(kReminder, a, &seen));
    EXPECT_EQ(seen.sequence, seq);
    EXPECT_EQ(seen.timestamp, v * 0.5);
    EXPECT_GE(seen.age_ms, 0.0);
    EXPECT_TRUE(same(a, reference_for_value(model, v))) << "frame " << v;
  }
  EXPECT_EQ(monitor->assess("?!", a).code(), StatusCode::invalid_argument);  // no words
}

TEST(Monitor, RegionEntitiesNameTheCorrection) {
  auto model = load_model();
  ASSERT_TRUE(model);
  ASSERT_FALSE(model->entities().empty());
  auto monitor = open_monitor(model, std::chrono::microseconds(0));
  std::array<std::int16_t, kNumRegions> labels;
  labels.fill(0);  // every region shows entity 0
  monitor->push_frame(frame_with_value(3), 0.0, &labels);
  ASSERT_TRUE(monitor->wait_for_encoded(1, std::chrono::seconds(10)));
  Assessment a;
  ASSERT_TRUE(monitor->assess(kReminder, a));
  EXPECT_EQ(a.attended_entity, 0);
  EXPECT_GE(a.correction, 0);
}

TEST(Monitor, BadFrameIsCountedAndTheLastGoodFrameStillAnswers) {
  auto model = load_model();
  auto monitor = open_monitor(model, std::chrono::microseconds(0));
  monitor->push_frame(frame_with_value(40), 1.0);
  ASSERT_TRUE(monitor->wait_for_encoded(1, std::chrono::seconds(10)));
  monitor->push_frame(cv::Mat(), 2.0);  // the encoder refuses it
  for (int i = 0; i < 1000 && monitor->stats().failed == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const MonitorStats st = monitor->stats();
  EXPECT_EQ(st.failed, 1u);
  EXPECT_EQ(st.last_error.code(), StatusCode::bad_image);
  Assessment a;
  FrameInfo seen;
  ASSERT_TRUE(monitor->assess(kReminder, a, &seen));
  EXPECT_EQ(seen.sequence, 1u);
  EXPECT_TRUE(same(a, reference_for_value(model, 40)));
}

TEST(Monitor, RefusesAnotherTrunk) {
  auto model = load_model();
  std::unique_ptr<Monitor> monitor;
  MonitorOptions o;
  Status s = Monitor::open(model, std::make_unique<PixelEncoder>(std::string(64, 'a'), std::chrono::microseconds(0)),
                           o, monitor);
  EXPECT_EQ(s.code(), StatusCode::trunk_mismatch);
  EXPECT_FALSE(monitor);
  o.allow_trunk_mismatch = true;
  s = Monitor::open(model, std::make_unique<PixelEncoder>(std::string(64, 'a'), std::chrono::microseconds(0)), o,
                    monitor);
  EXPECT_TRUE(s) << s.message();
  EXPECT_EQ(Monitor::open(model, nullptr, MonitorOptions{}, monitor).code(), StatusCode::invalid_argument);
}

// One thread floods 640x480 frames as fast as it can; another asks reminders all the while. Every answer must
// be exactly the answer for ONE frame (no torn frame), frames seen never go backwards, most frames are dropped
// rather than queued, and memory stays flat (a queue of 4,000 frames would need 3.7 GB).
TEST(Monitor, FloodOfFramesAndRemindersFromTwoThreads) {
  auto model = load_model();
  ASSERT_TRUE(model);
  constexpr int kValues = 64, kFrames = 4000;
  std::vector<Assessment> reference(kValues);
  for (int v = 0; v < kValues; ++v) reference[v] = reference_for_value(model, v);
  auto monitor = open_monitor(model, std::chrono::microseconds(200));
  std::vector<cv::Mat> frames;
  for (int v = 0; v < kValues; ++v) frames.push_back(frame_with_value(v));

  monitor->push_frame(frames[0], 0);
  ASSERT_TRUE(monitor->wait_for_encoded(1, std::chrono::seconds(10)));
  const long rss_before = resident_bytes();
  std::atomic<bool> done{false};
  std::thread camera([&] {
    for (int i = 1; i < kFrames; ++i) monitor->push_frame(frames[i % kValues], i);
    done = true;
  });
  int answers = 0, wrong = 0, backwards = 0;
  std::uint64_t last_seq = 0;
  Assessment a;
  FrameInfo seen;
  while (!done) {
    ASSERT_TRUE(monitor->assess(kReminder, a, &seen));
    const int v = static_cast<int>(seen.sequence - 1) % kValues;  // frame i has sequence i + 1
    if (!same(a, reference[v])) ++wrong;
    if (seen.sequence < last_seq) ++backwards;
    last_seq = seen.sequence;
    ++answers;
  }
  camera.join();
  const long rss_after = resident_bytes();
  ASSERT_TRUE(monitor->wait_for_encoded(kFrames, std::chrono::seconds(10))) << "the last frame is always encoded";
  ASSERT_TRUE(monitor->assess(kReminder, a, &seen));
  EXPECT_EQ(seen.sequence, static_cast<std::uint64_t>(kFrames));
  EXPECT_TRUE(same(a, reference[(kFrames - 1) % kValues]));

  const MonitorStats st = monitor->stats();
  EXPECT_EQ(wrong, 0) << "answers that match no single frame, of " << answers;
  EXPECT_EQ(backwards, 0);
  EXPECT_GT(answers, 0);
  EXPECT_EQ(st.pushed, static_cast<std::uint64_t>(kFrames));
  EXPECT_EQ(st.failed, 0u);
  EXPECT_EQ(st.encoded + st.dropped, st.pushed) << "each frame is encoded or dropped, none is left queued";
  EXPECT_GT(st.dropped, 0u);
  EXPECT_LT(rss_after - rss_before, kRssGrowthBound) << "memory grew by " << (rss_after - rss_before) / 1e6 << " MB";
  std::printf("flood: %d answers, %llu frames encoded, %llu dropped, RSS %+0.1f MB\n", answers,
              static_cast<unsigned long long>(st.encoded), static_cast<unsigned long long>(st.dropped),
              (rss_after - rss_before) / 1e6);
}

TEST(Monitor, ShutsDownWhileFramesArrive) {
  auto model = load_model();
  std::atomic<bool> stop{false};
  auto monitor = open_monitor(model, std::chrono::microseconds(500));
  Monitor* raw = monitor.get();
  std::thread camera([&] {
    for (int i = 0; !stop; ++i) raw->push_frame(frame_with_value(i % 50), i);
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  stop = true;
  camera.join();
  monitor.reset();  // joins the encoder thread
  SUCCEED();
}

}  // namespace
}  // namespace h2rat
