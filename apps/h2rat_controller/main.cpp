// h2rat_controller: the engine inside a robot controller, end to end.
//
//   h2rat_controller --scenario kitchen --seed 1 --model M.safetensors [--script reminders.txt]
//
// The main thread is the controller: it runs the simulated arm through the nominal task (physics, real
// motors) and, every --frame-interval of simulated time, renders the robot camera's 448x448 frame and pushes
// it to an h2rat::Monitor (which keeps the newest one encoded on its own thread). A second thread takes
// reminders, one per line, from stdin or from --script ("SECONDS<TAB>reminder": asked once the simulation
// reaches SECONDS), asks the Monitor and prints the assessment with the frame it was made on, while the arm
// keeps moving. At the end it prints the reminder-to-assessment latency (median over every reminder asked
// --repeats times; the frame is already encoded, so this is the reminder path only).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <mutex>
#include <poll.h>
#include <sstream>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli_support.h"
#include "h2rat/monitor.h"
#include "sim/render/renderer.h"
#include "sim/cases/nominal.h"
#include "sim/scene/scene_view.h"

namespace {

using Clock = std::chrono::steady_clock;
namespace sim = h2rat::sim;

struct Options {
  std::string scenario = "kitchen", model, trunk, script, backend = "auto", precision = "auto";
  long long seed = 1;
  double frame_interval = 0.1;
  int repeats = 200, threads = 0;
  bool allow_trunk_mismatch = false;
};

struct ScriptLine {
  double at = 0;  // simulated seconds; < 0: at once (stdin)
  std::string reminder;
};

std::vector<ScriptLine> read_script(const std::string& path, std::string& error) {
  std::ifstream in(path);
  std::vector<ScriptLine> lines;
  if (!in) {
    error = "cannot read the script " + path;
    return lines;
  }
  std::string text;
  for (int n = 1; std::getline(in, text); ++n) {
    if (text.empty() || text[0] == '#') continue;
    const std::size_t tab = text.find('\t');
    ScriptLine l;
    try {
      if (tab == std::string::npos) throw std::invalid_argument("no tab");
      l.at = std::stod(text.substr(0, tab));
    } catch (const std::exception&) {
      error = path + ":" + std::to_string(n) + ": expected SECONDS<TAB>reminder";
      return {};
    }
    l.reminder = text.substr(tab + 1);
    lines.push_back(l);
  }
  return lines;
}

// Shared between the controller loop and the reminder thread.
struct Shared {
  std::atomic<double> sim_time{0.0};
  std::atomic<bool> done{false};
  std::mutex print_mutex;
  std::vector<double> latencies_ms;  // reminder thread only
};

void print_assessment(h2rat::Monitor& monitor, Shared& shared, const std::string& reminder, double latency_ms,
                      const h2rat::Assessment& a, const h2rat::FrameInfo& seen) {
  const h2rat::Model& model = monitor.model();
  std::lock_guard<std::mutex> lock(shared.print_mutex);
  std::printf("[sim %.2f s] \"%s\"\n  -> %s (p = %.2f), focus row %d col %d (box x %d..%d y %d..%d)", shared.sim_time.load(),
              reminder.c_str(), h2rat::type_name(a.type), a.probabilities[static_cast<int>(a.type)], a.focus[0].row,
              a.focus[0].col, a.focus[0].box[0], a.focus[0].box[2], a.focus[0].box[1], a.focus[0].box[3]);
  if (a.correction >= 0 && a.correction < static_cast<int>(model.corrections().size()))
    std::printf(", correction %s", model.corrections()[a.correction].c_str());
  std::printf("\n     on frame #%llu (sim %.2f s, pushed %.0f ms before), answered in %.3f ms\n",
              static_cast<unsigned long long>(seen.sequence), seen.timestamp, seen.age_ms, latency_ms);
  std::fflush(stdout);
}

// One reminder: the first call is the latency reported for it; `repeats` more calls on the same frame give
// the latency distribution (the Monitor's frame may change in between: that is the real use).
void ask(h2rat::Monitor& monitor, Shared& shared, const std::string& reminder, int repeats) {
  h2rat::Assessment a;
  h2rat::FrameInfo seen;
  if (!monitor.wait_for_encoded(1, std::chrono::minutes(2))) {
    std::fprintf(stderr, "h2rat_controller: no frame encoded yet after 2 minutes\n");
    return;
  }
  auto start = Clock::now();
  const h2rat::Status s = monitor.assess(reminder, a, &seen);
  const double first_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  if (!s) {
    std::lock_guard<std::mutex> lock(shared.print_mutex);
    std::fprintf(stderr, "h2rat_controller: \"%s\": %s\n", reminder.c_str(), s.message());
    return;
  }
  shared.latencies_ms.push_back(first_ms);
  print_assessment(monitor, shared, reminder, first_ms, a, seen);
  h2rat::Assessment again;
  for (int i = 0; i < repeats; ++i) {
    start = Clock::now();
    monitor.assess(reminder, again);
    shared.latencies_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
  }
}

// Reads stdin without blocking the end of the run: polls so it can stop when the simulation is over.
bool read_stdin_line(Shared& shared, std::string& line) {
  static std::string buffer;
  while (true) {
    const std::size_t nl = buffer.find('\n');
    if (nl != std::string::npos) {
      line = buffer.substr(0, nl);
      buffer.erase(0, nl + 1);
      return true;
    }
    if (shared.done) return false;
    pollfd p{0, POLLIN, 0};
    const int r = ::poll(&p, 1, 100);
    if (r <= 0) continue;
    char chunk[4096];
    const ssize_t n = ::read(0, chunk, sizeof(chunk));
    if (n <= 0) return false;
    buffer.append(chunk, static_cast<std::size_t>(n));
  }
}

void reminder_loop(h2rat::Monitor& monitor, Shared& shared, const std::vector<ScriptLine>* script, int repeats) {
  if (script) {
    for (const ScriptLine& l : *script) {
      while (!shared.done && shared.sim_time.load() < l.at) std::this_thread::sleep_for(std::chrono::milliseconds(2));
      ask(monitor, shared, l.reminder, repeats);
    }
    return;
  }
  std::string line;
  while (read_stdin_line(shared, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) ask(monitor, shared, line, repeats);
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5))];
}

int run(const Options& o) {
  std::vector<ScriptLine> script;
  if (!o.script.empty()) {
    std::string error;
    script = read_script(o.script, error);
    if (!error.empty()) return std::fprintf(stderr, "h2rat_controller: %s\n", error.c_str()), 2;
  }
  std::shared_ptr<const h2rat::Model> model;
  if (h2rat::Status s = h2rat::Model::load(o.model, model); !s)
    return std::fprintf(stderr, "h2rat_controller: cannot load the model %s: %s\n", o.model.c_str(), s.message()), 4;
  h2rat::MonitorOptions mo;
  mo.encoder.trunk_path = o.trunk;
  mo.encoder.threads = o.threads;
  h2rat::parse_backend(o.backend, mo.encoder.backend);
  h2rat::parse_precision(o.precision, mo.encoder.precision);
  mo.allow_trunk_mismatch = o.allow_trunk_mismatch;
  std::unique_ptr<h2rat::Monitor> monitor;
  if (h2rat::Status s = h2rat::Monitor::open(model, mo, monitor); !s)
    return std::fprintf(stderr, "h2rat_controller: %s\n", s.message()), 5;
  const h2rat::EncoderInfo& info = monitor->encoder_info();
  std::fprintf(stderr, "h2rat_controller: %s seed %lld, trunk on %s %s (%s); reminders from %s\n", o.scenario.c_str(),
               o.seed, h2rat::backend_name(info.backend), h2rat::precision_name(info.precision), info.isa.c_str(),
               o.script.empty() ? "stdin (one per line)" : o.script.c_str());

  Shared shared;
  std::thread reminders(reminder_loop, std::ref(*monitor), std::ref(shared), o.script.empty() ? nullptr : &script,
                        o.repeats);
  sim::render::OffscreenRenderer renderer;
  long frames = 0;
  double render_ms = 0;
  const auto run_start = Clock::now();
  sim::cases::Judgement judgement;
  try {
    sim::cases::TaskRunOptions run;
    run.frame_interval = o.frame_interval;
    run.on_frame = [&](const sim::World& world, const sim::scene::SceneLayout& layout) {
      const auto t0 = Clock::now();
      const sim::scene::RenderedView view = sim::scene::render_view(world, layout, renderer, 448, 448);
      render_ms += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      const double t = frames * o.frame_interval;
      monitor->push_frame(view.color, t);  // returns at once: the Monitor encodes on its own thread
      shared.sim_time = t;
      ++frames;
    };
    judgement = sim::cases::run_nominal(sim::scene::parse_scenario(o.scenario), static_cast<std::uint32_t>(o.seed), run);
  } catch (const std::exception& e) {
    shared.done = true;
    reminders.join();
    return std::fprintf(stderr, "h2rat_controller: simulation: %s\n", e.what()), 1;
  }
  shared.sim_time = 1e300;  // scripted reminders after the end are asked now
  shared.done = true;
  reminders.join();
  const double wall_s = std::chrono::duration<double>(Clock::now() - run_start).count();
  const h2rat::MonitorStats st = monitor->stats();
  std::printf("task: %s (%s)\n", judgement.success ? "done" : "failed", judgement.reason.c_str());
  std::printf("frames: %ld rendered (%.0f ms each), %llu encoded (last %.0f ms), %llu dropped; %.1f s wall\n", frames,
              frames ? render_ms / frames : 0.0, static_cast<unsigned long long>(st.encoded), st.last_encode_ms,
              static_cast<unsigned long long>(st.dropped), wall_s);
  const std::vector<double>& l = shared.latencies_ms;
  if (!l.empty())
    std::printf("reminder -> assessment (frame already encoded): median %.4f ms, p90 %.4f ms, max %.4f ms over %zu "
                "calls\n", percentile(l, 0.5), percentile(l, 0.9), percentile(l, 1.0), l.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"h2rat_controller: a simulated JACO arm doing its task while h2rat answers reminders"};
  h2rat_cli::setup_help(app,
                        "printf '1.0\\tyour fingers will not close around that cup\\n' > reminders.txt\n"
                        "h2rat_controller --scenario kitchen --seed 1 --model models/h2rat-jaco.safetensors --script reminders.txt",
                        "Exit codes: 0 ok, 1 simulation failure, 2 usage, 4 bad model, 5 trunk missing/invalid/mismatched.");
  Options o;
  app.add_option("--scenario", o.scenario, "kitchen or factory")->check(CLI::IsMember({"kitchen", "factory"}));
  app.add_option("--seed", o.seed, "scene seed")->check(CLI::Range(0LL, 4294967295LL));
  app.add_option("--model", o.model, "the H2R-AT model (.safetensors)")->required();
  app.add_option("--trunk", o.trunk, "the VGG16 trunk ONNX (default: as h2rat_infer)");
  app.add_option("--backend", o.backend, "auto, opencv or onednn")->check(CLI::IsMember({"auto", "opencv", "onednn"}));
  app.add_option("--precision", o.precision, "auto, fp32, bf16 or int8")
      ->check(CLI::IsMember({"auto", "fp32", "bf16", "int8"}));
  app.add_option("--threads", o.threads, "trunk threads (0 = all cores)")->check(CLI::NonNegativeNumber);
  app.add_option("--script", o.script, "reminders as SECONDS<TAB>TEXT lines (default: stdin, asked at once)");
  app.add_option("--frame-interval", o.frame_interval, "simulated seconds between camera frames")
      ->check(CLI::Range(0.01, 10.0));
  app.add_option("--repeats", o.repeats, "extra assess() calls per reminder, for the latency statistics")
      ->check(CLI::Range(0, 100000));
  app.add_flag("--allow-trunk-mismatch", o.allow_trunk_mismatch, "run with a model trained on another trunk");
  if (const int rc = h2rat_cli::parse(app, argc, argv, "h2rat_controller"); rc >= 0) return rc;
  return run(o);
}
