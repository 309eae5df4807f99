// Shared by the trunk benchmarks: what machine this is, timing statistics, and PyTorch's time for the same
// weights (tools/trunk/reference_forward.py --benchmark), so every report puts engines side by side.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

namespace h2rat::bench {

struct Machine {
  std::string cpu;       // /proc/cpuinfo "model name"
  std::string simd;      // the x86 vector extensions the kernel reports (avx2, avx512f, amx_tile, ...)
  int logical_cpus = 0;
  double load_average = -1;  // 1-minute load: shared machines time slower under load
};

inline Machine describe_machine() {
  Machine m;
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line, flags;
  while (std::getline(cpuinfo, line)) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string key = line.substr(0, line.find_last_not_of(" \t", colon - 1) + 1);
    const std::string value = colon + 2 <= line.size() ? line.substr(colon + 2) : "";
    if (key == "model name" && m.cpu.empty()) m.cpu = value;
    if (key == "flags" && flags.empty()) flags = value;
  }
  std::istringstream words(flags);
  for (std::string w; words >> w;) {
    if (w == "avx2" || w == "fma" || w == "avx512f" || w == "avx512_bf16" || w == "avx512_vnni" ||
        w == "avx_vnni" || w == "amx_tile" || w == "amx_bf16" || w == "amx_int8") {
      m.simd += (m.simd.empty() ? "" : " ") + w;
    }
  }
  m.logical_cpus = static_cast<int>(std::thread::hardware_concurrency());
  std::ifstream load("/proc/loadavg");
  load >> m.load_average;
  return m;
}

// The machine's fields of a --json report (every trunk benchmark names them the same way).
inline void add_machine_json(nlohmann::json& j, const Machine& m) {
  j["cpu"] = m.cpu;
  j["simd"] = m.simd;
  j["logical_cpus"] = m.logical_cpus;
  j["load_average"] = m.load_average;
}

// Process CPU time (all threads): on a shared, overloaded machine wall time mostly measures the other users;
// CPU time per frame is what the engine itself spent.
inline double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

inline double median_of(std::vector<double> s) {
  std::sort(s.begin(), s.end());
  const std::size_t n = s.size();
  return n == 0 ? 0 : (n % 2 ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]));
}

struct Timing {
  std::vector<double> seconds;      // wall
  std::vector<double> cpu_seconds;  // process CPU time, all threads
  double cpu_median() const { return median_of(cpu_seconds); }
  double median() const { return median_of(seconds); }
  double min() const { return seconds.empty() ? 0 : *std::min_element(seconds.begin(), seconds.end()); }
  double max() const { return seconds.empty() ? 0 : *std::max_element(seconds.begin(), seconds.end()); }
};

// Times `rounds` calls of f after one warm-up call, with a progress line on stderr.
template <typename F>
Timing time_rounds(const std::string& label, int rounds, F&& f) {
  Timing t;
  std::fprintf(stderr, "%s: warm-up...", label.c_str());
  f();
  for (int i = 0; i < rounds; ++i) {
    std::fprintf(stderr, "\r%s: round %d/%d   ", label.c_str(), i + 1, rounds);
    const double cpu_start = process_cpu_seconds();
    const auto start = std::chrono::steady_clock::now();
    f();
    t.seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    t.cpu_seconds.push_back(process_cpu_seconds() - cpu_start);
  }
  std::fprintf(stderr, "\r%s: median %.3f s over %d rounds\n", label.c_str(), t.median(), rounds);
  return t;
}

// PyTorch (Debian's /usr/bin/python3, or $H2RAT_PYTHON) on the same weights, read from the original .h5.
// Returns false with a message when it cannot run.
inline bool time_pytorch(const std::string& h5, const std::string& manifest, int threads, int rounds,
                         Timing& out, std::string& engine, std::string& error) {
  const char* env = std::getenv("H2RAT_PYTHON");
  const std::string python = env && *env ? env : "/usr/bin/python3";
  const std::string command = python + " " + H2RAT_SOURCE_DIR + "/tools/trunk/reference_forward.py --weights '" +
                              h5 + "' --manifest '" + manifest + "' --threads " + std::to_string(threads) +
                              " --benchmark " + std::to_string(rounds);
  std::fprintf(stderr, "pytorch, %d thread(s): running %d rounds...\n", threads, rounds);
  std::FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) {
    error = "cannot run " + command;
    return false;
  }
  std::string text;
  char buffer[4096];
  while (std::fgets(buffer, sizeof(buffer), pipe)) text += buffer;
  const int rc = pclose(pipe);
  if (rc != 0) {
    error = "reference_forward.py failed (" + std::to_string(rc) + "): " + command;
    return false;
  }
  try {
    const nlohmann::json j = nlohmann::json::parse(text.substr(text.rfind('{')));
    engine = j.at("engine").get<std::string>();
    out.seconds = j.at("times_s").get<std::vector<double>>();
    out.cpu_seconds = j.at("cpu_times_s").get<std::vector<double>>();
  } catch (const std::exception& e) {
    error = std::string("cannot parse reference_forward.py output: ") + e.what() + ": " + text;
    return false;
  }
  return true;
}

}  // namespace h2rat::bench
