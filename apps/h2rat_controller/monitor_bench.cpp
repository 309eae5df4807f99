// h2rat_monitor_bench: the reminder-to-assessment latency of h2rat::Monitor on the real trunk, with the frame
// already encoded: median, p90 and p99 of N assess() calls, first with the encoder idle, then while a camera
// thread keeps pushing frames (so the encoder thread is busy on another core, as in a controller). Then, for
// --seconds, a 30 fps camera and a reminder every 100 ms: the frames encoded per second and the age of the
// frame each answer was made on (from its push_frame() to the assess() call), which is what a faster trunk buys.
//
//   h2rat_monitor_bench --model M.safetensors [--image frame.png] [--calls 10000] [--seconds 30]
//                       [--backend B --precision P --algorithm A --threads N] [--allow-trunk-mismatch]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>

#include "encoder_cli.h"
#include "h2rat/monitor.h"

namespace {

using Clock = std::chrono::steady_clock;

const char* const kReminders[] = {"your fingers won't close around that cup", "the gripper is too high",
                                  "put it on the plate", "move the arm a bit to the left",
                                  "you are about to knock the bottle over", "rotate your wrist"};

void report(const char* what, std::vector<double> ms) {
  std::sort(ms.begin(), ms.end());
  auto q = [&](double p) { return ms[std::min(ms.size() - 1, static_cast<std::size_t>(p * (ms.size() - 1) + 0.5))]; };
  std::printf("%-34s median %.4f ms  p90 %.4f ms  p99 %.4f ms  max %.3f ms  (%zu calls)\n", what, q(0.5), q(0.9),
              q(0.99), ms.back(), ms.size());
}

std::vector<double> time_calls(h2rat::Monitor& m, int calls) {
  std::vector<double> ms;
  ms.reserve(calls);
  h2rat::Assessment a;
  for (int i = 0; i < calls; ++i) {
    const auto t0 = Clock::now();
    const h2rat::Status s = m.assess(kReminders[i % 6], a);
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    if (!s) std::fprintf(stderr, "assess: %s\n", s.message()), std::exit(1);
  }
  return ms;
}

double quantile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5))];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"h2rat_monitor_bench: Monitor::assess latency with the frame already encoded"};
  std::string model_path, image_path = std::string(H2RAT_SOURCE_DIR) + "/tests/vision/images/cup_on_table.png";
  h2rat_cli::EncoderFlags encoder;
  int calls = 10000;
  double seconds = 30;
  bool allow = false;
  app.add_option("--model", model_path, "the H2R-AT model")->required();
  app.add_option("--image", image_path, "the frame");
  h2rat_cli::add_encoder_flags(app, encoder);  // --threads 0 here means 1: the trunk gets one core
  app.add_option("--calls", calls, "assess() calls per measurement")->check(CLI::Range(10, 10000000));
  app.add_option("--seconds", seconds, "length of the streaming measurement (0 = skip it)")->check(CLI::Range(0.0, 3600.0));
  app.add_flag("--allow-trunk-mismatch", allow, "a model trained on another trunk");
  CLI11_PARSE(app, argc, argv);

  std::shared_ptr<const h2rat::Model> model;
  if (h2rat::Status s = h2rat::Model::load(model_path, model); !s) return std::fprintf(stderr, "%s\n", s.message()), 4;
  const cv::Mat frame = cv::imread(image_path, cv::IMREAD_COLOR);
  if (frame.empty()) return std::fprintf(stderr, "cannot read %s\n", image_path.c_str()), 3;
  h2rat::MonitorOptions o;
  o.encoder.trunk_path = encoder.trunk;
  if (!h2rat::parse_backend(encoder.backend, o.encoder.backend) ||
      !h2rat::parse_precision(encoder.precision, o.encoder.precision) ||
      !h2rat::parse_algorithm(encoder.algorithm, o.encoder.algorithm))
    return std::fprintf(stderr, "bad --backend, --precision or --algorithm\n"), 2;
  // the trunk gets one core, the reminders the other (this is a 2-core machine at most)
  o.encoder.threads = encoder.threads > 0 ? encoder.threads : 1;
  o.allow_trunk_mismatch = allow;
  std::unique_ptr<h2rat::Monitor> monitor;
  if (h2rat::Status s = h2rat::Monitor::open(model, o, monitor); !s) return std::fprintf(stderr, "%s\n", s.message()), 5;
  const h2rat::EncoderInfo& info = monitor->encoder_info();
  const h2rat::ModelDims& d = model->dims();
  std::printf("model: vocab %d, embed %d, hidden %d, attention %d; trunk %s %s %s (%s, %s), %d thread(s); %u "
              "hardware threads\n",
              d.vocab_size, d.embed_dim, d.hidden_dim, d.attention_dim, h2rat::backend_name(info.backend),
              h2rat::precision_name(info.precision), h2rat::algorithm_name(info.algorithm), info.isa.c_str(),
              info.convolution.c_str(), o.encoder.threads, std::thread::hardware_concurrency());
  monitor->push_frame(frame, 0.0);
  if (!monitor->wait_for_encoded(1, std::chrono::minutes(5))) return std::fprintf(stderr, "no frame encoded\n"), 1;
  std::printf("first frame encoded in %.0f ms\n", monitor->stats().last_encode_ms);
  time_calls(*monitor, 100);  // warm the caches
  report("assess, encoder idle:", time_calls(*monitor, calls));

  std::atomic<bool> stop{false};
  std::thread camera([&] {
    for (int i = 1; !stop; ++i) {
      monitor->push_frame(frame, i / 30.0);
      std::this_thread::sleep_for(std::chrono::milliseconds(33));  // a 30 fps camera
    }
  });
  report("assess, 30 fps frames arriving:", time_calls(*monitor, calls));
  stop = true;
  camera.join();
  const h2rat::MonitorStats st = monitor->stats();
  std::printf("frames: %llu pushed, %llu encoded, %llu dropped\n", static_cast<unsigned long long>(st.pushed),
              static_cast<unsigned long long>(st.encoded), static_cast<unsigned long long>(st.dropped));
  if (seconds <= 0) return 0;

  // Streaming: what a controller sees. Frames at 30 fps; a reminder every 100 ms, answered on the newest
  // encoded frame, whose age is from its push to the answer.
  stop = false;
  const h2rat::MonitorStats before = monitor->stats();
  const auto start = Clock::now();
  std::thread stream_camera([&] {
    for (int i = 1; !stop; ++i) {
      monitor->push_frame(frame, 1e6 + i / 30.0);
      std::this_thread::sleep_for(std::chrono::milliseconds(33));
    }
  });
  std::vector<double> ages;
  h2rat::Assessment a;
  for (int i = 0; std::chrono::duration<double>(Clock::now() - start).count() < seconds; ++i) {
    h2rat::FrameInfo seen;
    if (monitor->assess(kReminders[i % 6], a, &seen) && seen.timestamp >= 1e6) ages.push_back(seen.age_ms);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  stop = true;
  stream_camera.join();
  const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  const h2rat::MonitorStats after = monitor->stats();
  const double encoded = static_cast<double>(after.encoded - before.encoded);
  std::printf("streaming %.1f s at 30 fps: %.0f frames encoded = %.3f encoded frames/s (last encode %.0f ms); "
              "%zu answers on streamed frames, age of their frame median %.0f ms, p90 %.0f ms\n",
              elapsed, encoded, encoded / elapsed, after.last_encode_ms, ages.size(), quantile(ages, 0.5),
              quantile(ages, 0.9));
  return 0;
}
