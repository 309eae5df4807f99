// h2rat_sim generate --out DIR --per-case N --seed S [--workers 2] [--with-intent] [--case ID ...]
// Writes a dataset in docs/dataset-format.md's layout: frames/<id>.png, truth/<id>.json, index.jsonl.
// With --with-intent (or an intent case named by --case) also the intent cases: one frame per (case, seed)
// and one sample per candidate the robot is not going for and the frame shows, each with its own truth
// (<id>-i<K>), all sharing the frame; truth/<id>.intents lists them and marks the job complete.
// Sample k of every case uses scene seed S + k; the split is by that seed (odd k: test), never by frame.
// Worker processes (fork, each with its own OSMesa context and worlds) take the next unclaimed sample from a
// counter in shared memory: the cases' costs differ, and a fixed share (every W-th sample) gave one worker all
// the odd cases, so that it ran alone for the last 15 of 33 minutes of a 12,160-sample run. A sample is
// complete once its truth file exists (written after its frame, renamed into place), so an interrupted run
// picks up where it stopped. index.jsonl is rewritten from the complete samples at the end.
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "command.h"
#include "sim/cases/sample.h"

namespace {

namespace fs = std::filesystem;
using namespace h2rat::sim;

struct GenerateArgs {
  std::string out;
  int per_case = 0;
  long long seed = 0;
  int workers = 2;
  bool with_intent = false;
  std::vector<std::string> only;
};

struct Job {
  const cases::CaseInfo* info;
  std::uint32_t seed;
  bool test;
  std::string id;  // the frame's; an intent job's samples are <id>-i<K>
};

std::vector<Job> jobs_for(const GenerateArgs& a) {
  std::vector<const cases::CaseInfo*> chosen;
  auto named = [&](const std::string& id) { return std::find(a.only.begin(), a.only.end(), id) != a.only.end(); };
  for (const cases::CaseInfo& c : cases::all_cases())
    if (a.only.empty() || named(c.id)) chosen.push_back(&c);
  for (const cases::CaseInfo& c : cases::intent_cases())
    if ((a.with_intent && a.only.empty()) || named(c.id)) chosen.push_back(&c);
  std::vector<Job> jobs;
  for (int k = 0; k < a.per_case; ++k) {
    for (const cases::CaseInfo* c : chosen) {
      const auto seed = static_cast<std::uint32_t>(a.seed + k);
      char id[64];
      std::snprintf(id, sizeof id, "%s-%010u", c->id.c_str(), seed);
      jobs.push_back({c, seed, k % 2 == 1, id});
    }
  }
  return jobs;
}

fs::path intents_file(const fs::path& dir, const Job& j) { return dir / "truth" / (j.id + ".intents"); }

bool complete(const fs::path& dir, const Job& j) {
  if (!fs::exists(dir / "frames" / (j.id + ".png"))) return false;
  return fs::exists(j.info->intent() ? intents_file(dir, j) : dir / "truth" / (j.id + ".json"));
}

// The candidates an intent job wrote samples for (its .intents file), in order.
std::vector<int> written_intents(const fs::path& dir, const Job& j) {
  std::vector<int> out;
  std::ifstream f(intents_file(dir, j));
  for (int k; f >> k;) out.push_back(k);
  return out;
}

std::string intent_sample_id(const Job& j, int k) { return j.id + "-i" + std::to_string(k); }

bool write_atomic(const fs::path& path, const std::string& data) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    f << data;
    if (!f) return false;
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  return !ec;
}

// The next job index, shared by the workers (an anonymous shared mapping made before the fork; a lock-free
// atomic works across processes).
struct JobCounter {
  std::atomic<std::size_t> next{0};
};
static_assert(std::atomic<std::size_t>::is_always_lock_free, "the job counter must be lock-free to be shared");

JobCounter* make_shared_counter() {
  void* p = mmap(nullptr, sizeof(JobCounter), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  return p == MAP_FAILED ? nullptr : new (p) JobCounter;
}

// An intent job's samples: the case run once per candidate the robot is not going for and the frame shows
// (the same physics, so the same frame, which is checked), each truth written, then the .intents list that
// completes the job. A candidate the frame does not show (hidden behind the arm: no pixel, an empty map) gets
// no sample: there is nowhere to look, and a training pair with an empty truth has no attention target.
void write_intent_samples(const fs::path& dir, const Job& j, const cases::Sample& first,
                          render::OffscreenRenderer& renderer) {
  const nlohmann::json& candidates = first.truth_json["candidates"];
  const int n = static_cast<int>(candidates.size());
  const int robot = first.truth_json["robot_target"];
  std::string list;
  for (int k = 0; k < n; ++k) {
    if (k == robot || candidates[static_cast<size_t>(k)].value("target_pixels", 0) == 0) continue;
    cases::SampleOptions o;
    o.intent = std::to_string(k);
    cases::Sample s = cases::make_sample(*j.info, j.seed, renderer, o);
    if (cv::norm(s.frame, first.frame, cv::NORM_INF) != 0)
      throw std::runtime_error(j.id + ": the frame differs for --intent " + o.intent);
    s.truth_json["split"] = j.test ? "test" : "train";
    const fs::path truth = dir / "truth" / (intent_sample_id(j, k) + ".json");
    if (!write_atomic(truth, s.truth_json.dump() + "\n")) throw std::runtime_error("cannot write " + truth.string());
    list += std::to_string(k) + "\n";
  }
  if (!write_atomic(intents_file(dir, j), list)) throw std::runtime_error("cannot write " + intents_file(dir, j).string());
}

// One worker: claims jobs from `counter` until none is left; reports one byte per finished job ('+' done,
// '!' failed) on `report`.
int worker(const fs::path& dir, const std::vector<Job>& jobs, JobCounter& counter, int report) {
  render::OffscreenRenderer renderer;
  for (size_t i = counter.next.fetch_add(1); i < jobs.size(); i = counter.next.fetch_add(1)) {
    const Job& j = jobs[i];
    if (complete(dir, j)) continue;
    char status = '+';
    try {
      cases::Sample s = cases::make_sample(*j.info, j.seed, renderer);
      std::vector<unsigned char> png;
      cv::imencode(".png", s.frame, png);
      const fs::path frame = dir / "frames" / (j.id + ".png");
      if (!write_atomic(frame, std::string(png.begin(), png.end()))) throw std::runtime_error("cannot write " + frame.string());
      if (j.info->intent()) {
        write_intent_samples(dir, j, s, renderer);
      } else {
        s.truth_json["split"] = j.test ? "test" : "train";
        const fs::path truth = dir / "truth" / (j.id + ".json");
        if (!write_atomic(truth, s.truth_json.dump() + "\n")) throw std::runtime_error("cannot write " + truth.string());
      }
    } catch (const std::exception& e) {
      status = '!';
      std::ofstream(dir / "failures.log", std::ios::app) << j.id << "\t" << e.what() << "\n";
    }
    if (write(report, &status, 1) != 1) return 1;
  }
  return 0;
}

void progress(long done, long total, long failed, double seconds, long fresh) {
  const int width = 40;
  const int filled = total ? static_cast<int>(width * done / total) : width;
  const double rate = seconds > 0 ? fresh / seconds : 0;
  const double eta = rate > 0 ? (total - done) / rate : 0;
  std::fprintf(stderr, "\r[%s%s] %ld/%ld  %.2f samples/s  ETA %dm%02ds  failed %ld ", std::string(filled, '#').c_str(),
               std::string(width - filled, '.').c_str(), done, total, rate, static_cast<int>(eta) / 60,
               static_cast<int>(eta) % 60, failed);
  std::fflush(stderr);
}

int write_index(const fs::path& dir, const std::vector<Job>& jobs, long& written) {
  std::string index;
  written = 0;
  for (const Job& j : jobs) {
    if (!complete(dir, j)) continue;
    std::vector<std::string> ids;
    if (j.info->intent()) {
      for (int k : written_intents(dir, j)) ids.push_back(intent_sample_id(j, k));
    } else {
      ids.push_back(j.id);
    }
    for (const std::string& id : ids) {
      nlohmann::json line = {{"id", id}, {"case", j.info->id}, {"type", h2rat::type_name(j.info->type)},
                             {"split", j.test ? "test" : "train"}, {"frame", "frames/" + j.id + ".png"},
                             {"truth", "truth/" + id + ".json"}, {"scenario", scene::scenario_name(j.info->scenario)},
                             {"seed", j.seed}};
      index += line.dump() + "\n";
      ++written;
    }
  }
  return write_atomic(dir / "index.jsonl", index) ? 0 : 1;
}

int run_generate(const GenerateArgs& a) {
  if (a.per_case < 1) {
    std::cerr << "h2rat_sim generate: --per-case must be at least 1\n";
    return 2;
  }
  if (a.seed < 0 || a.seed + a.per_case > 0xffffffffLL) {
    std::cerr << "h2rat_sim generate: --seed + --per-case must stay within 0..4294967295\n";
    return 2;
  }
  if (a.workers < 1 || a.workers > 64) {
    std::cerr << "h2rat_sim generate: --workers must be in 1..64\n";
    return 2;
  }
  for (const std::string& id : a.only) {
    try {
      cases::find_case(id);
    } catch (const std::invalid_argument& e) {
      std::cerr << "h2rat_sim generate: --case: " << e.what() << "\n";
      return 2;
    }
  }
  const fs::path dir(a.out);
  std::error_code ec;
  fs::create_directories(dir / "frames", ec);
  fs::create_directories(dir / "truth", ec);
  if (ec || !fs::is_directory(dir / "truth")) {
    std::cerr << "h2rat_sim generate: cannot create '" << a.out << "': " << ec.message() << "\n";
    return 1;
  }
  const std::vector<Job> jobs = jobs_for(a);
  long done = 0;
  for (const Job& j : jobs) done += complete(dir, j);
  const long already = done;
  JobCounter* counter = make_shared_counter();
  if (!counter) {
    std::cerr << "h2rat_sim generate: mmap: " << std::strerror(errno) << "\n";
    return 1;
  }
  int pipes[2];
  if (pipe(pipes) != 0) {
    std::cerr << "h2rat_sim generate: pipe: " << std::strerror(errno) << "\n";
    return 1;
  }
  std::fflush(nullptr);
  std::vector<pid_t> children;
  for (int w = 0; w < a.workers; ++w) {
    const pid_t pid = fork();
    if (pid < 0) {
      std::cerr << "h2rat_sim generate: fork: " << std::strerror(errno) << "\n";
      return 1;
    }
    if (pid == 0) {  // the child: no OSMesa context was made before the fork
      close(pipes[0]);
      _exit(worker(dir, jobs, *counter, pipes[1]));
    }
    children.push_back(pid);
  }
  close(pipes[1]);
  const auto start = std::chrono::steady_clock::now();
  long failed = 0, fresh = 0;
  progress(done, static_cast<long>(jobs.size()), failed, 0, 0);
  char c;
  while (read(pipes[0], &c, 1) == 1) {
    ++done;
    ++fresh;
    if (c == '!') ++failed;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    progress(done, static_cast<long>(jobs.size()), failed, s, fresh);
  }
  close(pipes[0]);
  int status = 0;
  bool workers_ok = true;
  for (pid_t pid : children) {
    waitpid(pid, &status, 0);
    workers_ok = workers_ok && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  }
  munmap(counter, sizeof(JobCounter));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr, "\n");
  long written = 0;
  if (write_index(dir, jobs, written) != 0) {
    std::cerr << "h2rat_sim generate: cannot write index.jsonl\n";
    return 1;
  }
  std::cout << nlohmann::json{{"samples", written}, {"requested", jobs.size()}, {"already_complete", already},
                              {"generated", fresh - failed}, {"failed", failed}, {"seconds", seconds},
                              {"samples_per_second", seconds > 0 ? (fresh - failed) / seconds : 0.0},
                              {"workers", a.workers}}
                   .dump()
            << "\n";
  if (failed) std::cerr << "h2rat_sim generate: " << failed << " samples failed, see " << (dir / "failures.log") << "\n";
  return workers_ok && failed == 0 ? 0 : 1;
}

void add_generate(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("generate", "Write a dataset of abnormal executions (frames, attention truth, index)");
  auto args = std::make_shared<GenerateArgs>();
  cmd->add_option("--out", args->out, "dataset directory (created; resumed if it holds samples)")->required();
  cmd->add_option("--per-case", args->per_case, "samples per case (sixteen cases)")->required();
  cmd->add_option("--seed", args->seed, "first scene seed; sample k uses seed + k")->required();
  cmd->add_option("--workers", args->workers, "worker processes (default 2: both cores)");
  cmd->add_option("--case", args->only, "only these cases (repeatable; an intent case too)");
  cmd->add_flag("--with-intent", args->with_intent,
                "also the intent cases (K-I1 K-I2 F-I1 F-I2): one frame per seed, one sample per candidate the "
                "robot is not going for and the frame shows");
  cmd->callback([args, &exit_code] { exit_code = run_generate(*args); });
}

const h2rat::sim_cli::Registrar registrar(add_generate);

}  // namespace
