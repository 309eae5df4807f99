// h2rat_monitor_bench: the reminder-to-assessment latency of h2rat::Monitor on the real trunk, with the frame
// already encoded: median, p90 and p99 of N assess() calls, first with the encoder idle, then while a camera
// thread keeps pushing frames (so the encoder thread is busy on another core, as in a controller).
//
//   h2rat_monitor_bench --model M.safetensors [--image frame.png] [--calls 10000] [--allow-trunk-mismatch]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>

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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"h2rat_monitor_bench: Monitor::assess latency with the frame already encoded"};
  std::string model_path, image_path = std::string(H2RAT_SOURCE_DIR) + "/tests/vision/images/cup_on_table.png";
  std::string backend = "auto";
  int calls = 10000;
  bool allow = false;
  app.add_option("--model", model_path, "the H2R-AT model")->required();
  app.add_option("--image", image_path, "the frame");
  app.add_option("--backend", backend, "auto, opencv or onednn")->check(CLI::IsMember({"auto", "opencv", "onednn"}));
  app.add_option("--calls", calls, "assess() calls per measurement")->check(CLI::Range(10, 10000000));
  app.add_flag("--allow-trunk-mismatch", allow, "a model trained on another trunk");
  CLI11_PARSE(app, argc, argv);

  std::shared_ptr<const h2rat::Model> model;
  if (h2rat::Status s = h2rat::Model::load(model_path, model); !s) return std::fprintf(stderr, "%s\n", s.message()), 4;
  const cv::Mat frame = cv::imread(image_path, cv::IMREAD_COLOR);
  if (frame.empty()) return std::fprintf(stderr, "cannot read %s\n", image_path.c_str()), 3;
  h2rat::MonitorOptions o;
  h2rat::parse_backend(backend, o.encoder.backend);
  o.encoder.threads = 1;  // the trunk gets one core, the reminders the other (this is a 2-core machine at most)
  o.allow_trunk_mismatch = allow;
  std::unique_ptr<h2rat::Monitor> monitor;
  if (h2rat::Status s = h2rat::Monitor::open(model, o, monitor); !s) return std::fprintf(stderr, "%s\n", s.message()), 5;
  const h2rat::EncoderInfo& info = monitor->encoder_info();
  const h2rat::ModelDims& d = model->dims();
  std::printf("model: vocab %d, embed %d, hidden %d, attention %d; trunk %s %s (%s); %u hardware threads\n",
              d.vocab_size, d.embed_dim, d.hidden_dim, d.attention_dim, h2rat::backend_name(info.backend),
              h2rat::precision_name(info.precision), info.isa.c_str(), std::thread::hardware_concurrency());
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
  return 0;
}
