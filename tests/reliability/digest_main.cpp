// reliability_digest [THREADS]: assesses the reliability workload (workload.h) and prints one line,
// "<FNV-1a 64 of every Assessment, hex> <count>". THREADS (default 1) workspaces split the reminders between
// them; the digest is taken in reminder order, so it must not depend on THREADS. Exit 1 on any failure.
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "workload.h"

int main(int argc, char** argv) {
  using namespace h2rat;
  using namespace h2rat::reliability;
  const int threads = argc > 1 ? std::atoi(argv[1]) : 1;
  if (threads < 1 || threads > 64) {
    std::fprintf(stderr, "usage: reliability_digest [THREADS 1..64]\n");
    return 2;
  }
  const auto model = workload_model();
  if (!model) {
    std::fprintf(stderr, "reliability_digest: the workload model does not load\n");
    return 1;
  }
  const auto reminders = workload_reminders();
  const auto features = workload_features();
  std::vector<Assessment> answers(reminders.size());
  std::vector<int> failures(threads, 0);
  std::vector<std::thread> pool;
  for (int th = 0; th < threads; ++th) {
    pool.emplace_back([&, th] {
      Workspace ws(model);
      std::vector<EncodedFrame> frames;
      for (int f = 0; f < kFrameCount; ++f) {
        frames.emplace_back(model);
        if (!ws.encode(features[f].data(), features[f].size(), frames.back())) ++failures[th];
        frames.back().region_entity = workload_entities(f);
      }
      for (int i = th; i < kReminderCount; i += threads)
        if (!ws.assess(frames[frame_of(i)], reminders[i], answers[i])) ++failures[th];
    });
  }
  for (auto& t : pool) t.join();
  for (int f : failures)
    if (f) {
      std::fprintf(stderr, "reliability_digest: %d encode/assess calls failed\n", f);
      return 1;
    }
  Digest d;
  for (const Assessment& a : answers) d.add(a);
  std::printf("%016" PRIx64 " %d\n", d.value(), kReminderCount);
  return 0;
}
