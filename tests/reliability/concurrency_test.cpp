// One Model shared by 8 threads, each with its own Workspace, assessing the 10,000 workload reminders on mixed
// frames: every Assessment must equal the single-threaded one bit for bit. Half the threads read frames encoded
// once by the main thread (EncodedFrame is read-only in assess), half encode their own; each reminder is
// answered by one thread of each half (20,000 concurrent assessments). Also the base of the
// ThreadSanitizer run (tools/tsan.sh), and of the cross-process determinism check with reliability_digest.
#include <gtest/gtest.h>

#include <atomic>
#include <cinttypes>
#include <cstdio>
#include <thread>

#include "workload.h"

namespace h2rat::reliability {
namespace {

struct Truth {
  std::shared_ptr<const Model> model;
  std::vector<std::string> reminders;
  std::vector<EncodedFrame> frames;  // encoded once, shared read-only by the "shared" threads
  std::vector<Assessment> answers;
};

// The single-threaded answers, per form of W_hh (each made once).
const Truth& truth(Recurrent recurrent = Recurrent::fp32) {
  static const Truth* cache[5] = {};
  const Truth*& t = cache[static_cast<int>(recurrent)];
  if (t) return *t;
  t = [recurrent] {
    auto* truth = new Truth;
    truth->model = workload_model(recurrent);
    if (!truth->model) return truth;
    truth->reminders = workload_reminders();
    Workspace ws(truth->model);
    const auto features = workload_features();
    for (int f = 0; f < kFrameCount; ++f) {
      truth->frames.emplace_back(truth->model);
      if (!ws.encode(features[f].data(), features[f].size(), truth->frames.back())) return truth;
      truth->frames.back().region_entity = workload_entities(f);
    }
    truth->answers.resize(truth->reminders.size());
    for (int i = 0; i < kReminderCount; ++i)
      if (!ws.assess(truth->frames[frame_of(i)], truth->reminders[i], truth->answers[i])) return truth;
    return truth;
  }();
  return *t;
}

TEST(Concurrency, WorkloadIsWellFormed) {
  const Truth& t = truth();
  ASSERT_NE(t.model, nullptr);
  ASSERT_EQ(t.answers.size(), static_cast<std::size_t>(kReminderCount));
  // The workload exercises what it claims to: truncation, unknown words, corrections, several answers.
  int truncated = 0, unknown = 0, corrected = 0;
  std::array<int, kNumTypes> types{};
  for (const Assessment& a : t.answers) {
    truncated += a.truncated;
    unknown += a.unknown_count > 0;
    corrected += a.correction >= 0;
    ++types[static_cast<int>(a.type)];
  }
  EXPECT_GT(truncated, 100);
  EXPECT_GT(unknown, 1000);
  EXPECT_GT(corrected, 1000);
  int types_seen = 0;
  for (int n : types) types_seen += n > 0;
  EXPECT_GE(types_seen, 2);
}

void expect_threads_bit_identical(const Truth& t) {
  ASSERT_EQ(t.answers.size(), static_cast<std::size_t>(kReminderCount));
  constexpr int kThreads = 8;
  const auto features = workload_features();
  std::vector<int> mismatches(kThreads, 0), failures(kThreads, 0), first_bad(kThreads, -1);
  std::atomic<int> ready{0};
  std::vector<std::thread> threads;
  for (int th = 0; th < kThreads; ++th) {
    threads.emplace_back([&, th] {
      Workspace ws(t.model);
      std::vector<EncodedFrame> own;
      // Threads th and th + 4 cover the same quarter of the reminders, one on the shared frames and one on
      // its own: every reminder is answered twice, concurrently, from both kinds of frame.
      const bool shared = th < kThreads / 2;
      if (!shared) {
        for (int f = 0; f < kFrameCount; ++f) {
          own.emplace_back(t.model);
          if (!ws.encode(features[f].data(), features[f].size(), own.back())) ++failures[th];
          own.back().region_entity = workload_entities(f);
        }
      }
      // Start together so that the threads really overlap.
      ready.fetch_add(1);
      while (ready.load() < kThreads) std::this_thread::yield();
      Assessment a;
      for (int i = th % (kThreads / 2); i < kReminderCount; i += kThreads / 2) {
        const EncodedFrame& frame = shared ? t.frames[frame_of(i)] : own[frame_of(i)];
        if (!ws.assess(frame, t.reminders[i], a)) {
          ++failures[th];
        } else if (!same_bits(a, t.answers[i])) {
          if (first_bad[th] < 0) first_bad[th] = i;
          ++mismatches[th];
        }
      }
    });
  }
  for (auto& thread : threads) thread.join();
  for (int th = 0; th < kThreads; ++th) {
    EXPECT_EQ(failures[th], 0) << "thread " << th;
    EXPECT_EQ(mismatches[th], 0) << "thread " << th << ", first at reminder " << first_bad[th] << ": '"
                                 << (first_bad[th] >= 0 ? t.reminders[first_bad[th]] : "") << "'";
  }
}

TEST(Concurrency, EightThreadsOneModelBitIdentical) { expect_threads_bit_identical(truth()); }

// The compact forms of W_hh and auto's choice: the same, bit for bit, whatever the threads do.
TEST(Concurrency, EightThreadsOneModelBitIdenticalCompactRecurrent) {
  for (Recurrent r : {Recurrent::fp16, Recurrent::bf16, Recurrent::int8, Recurrent::automatic}) {
    SCOPED_TRACE(recurrent_name(r));
    const Truth& t = truth(r);
    ASSERT_NE(t.model, nullptr);
    if (r != Recurrent::automatic) ASSERT_EQ(t.model->recurrent(), r);
    expect_threads_bit_identical(t);
  }
}

// The helper executable prints the digest of the whole workload; two processes must print the same bytes, and
// the same digest as this process computes from its own single-threaded answers.
TEST(Determinism, TwoProcessesPrintTheSameDigest) {
  const Truth& t = truth();
  ASSERT_EQ(t.answers.size(), static_cast<std::size_t>(kReminderCount));
  Digest d;
  for (const Assessment& a : t.answers) d.add(a);
  char expected[64];
  std::snprintf(expected, sizeof(expected), "%016" PRIx64 " %d\n", d.value(), kReminderCount);

  auto run = [](const char* args) {
    std::string out;
    const std::string cmd = std::string("'") + H2RAT_DIGEST_BINARY + "' " + args;
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return std::string("popen failed");
    char buf[256];
    while (std::fgets(buf, sizeof(buf), p)) out += buf;
    const int rc = pclose(p);
    if (rc != 0) out += "exit status " + std::to_string(rc);
    return out;
  };
  const std::string first = run("1"), second = run("1"), threaded = run("4");
  EXPECT_EQ(first, expected);
  EXPECT_EQ(second, first);
  EXPECT_EQ(threaded, first) << "the digest must not depend on how many threads computed the answers";
}

}  // namespace
}  // namespace h2rat::reliability
