// h2rat_sim avoid --episodes N --seed S [--model M] [--json]
// Failure avoidance closed in the simulator (docs/avoidance.md). Episode i runs case i mod 16 on scene
// seed S + 2 (i div 16) + 1: the odd offsets, i.e. the TEST half of a dataset generated with --seed S
// (generate_command.cpp splits by seed: odd k test). At the reminder moment it renders the frame, takes a
// reminder from tools/reminders/generate.py (one call for the whole run, seeded), encodes the frame
// (h2rat::FrameEncoder), labels the regions with the scene entity classes, assesses, executes the recommended
// correction and judges the end state by the physics. Baselines on the same episodes: no correction, a random
// correction (seeded), the oracle correction of the true case.
//
// --intent-episodes M adds the intent cases: episode k runs intent case k mod 4 on seed S + 2 (k div 4) + 1 with
// the seed's default intended candidate, its reminder from tools/reminders/intent.py (one call for the run), its
// correction taken to the candidate the attention lands on, judged against what the person wanted; they are
// reported apart ("intent" in --json).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <h2rat/h2rat.h>
#include <h2rat/vision.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "command.h"
#include "sim/avoid/episode.h"
#include "sim/cases/sample.h"

namespace {

namespace fs = std::filesystem;
using namespace h2rat::sim;

struct AvoidArgs {
  long long episodes = 0, intent_episodes = 0, seed = 1000, reminder_seed = 9, random_seed = 1;
  std::string model, table, stand_in, details, python = "/usr/bin/python3", generator, intent_generator, shard, frames;
  std::vector<std::string> cache;
  bool json = false, baselines_only = false, allow_trunk_mismatch = false;
};

int usage_error(const std::string& m) {
  std::cerr << "h2rat_sim avoid: " << m << "\n";
  return 2;
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string default_tool(const char* script) {
  if (const char* env = std::getenv("H2RAT_TOOLS")) return (fs::path(env) / "reminders" / script).string();
  return (fs::path(H2RAT_TOOLS_DIR) / "reminders" / script).string();
}

// reminders[case][j]: one generator call for the whole run.
bool generate_reminders(const AvoidArgs& a, long per_case, std::map<std::string, std::vector<std::string>>& out) {
  std::error_code ec;
  const fs::path tsv = fs::temp_directory_path(ec) / ("h2rat-avoid-reminders-" + std::to_string(::getpid()) + ".tsv");
  const std::string cmd = shell_quote(a.python) + " " + shell_quote(a.generator.empty() ? default_tool("generate.py") : a.generator) +
                          " --all --per-case " + std::to_string(per_case) + " --seed " + std::to_string(a.reminder_seed) +
                          " --out " + shell_quote(tsv.string()) + " >/dev/null";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(tsv);
  std::string line;
  bool header = true;
  while (rc == 0 && std::getline(in, line)) {
    if (header) {
      header = false;
      continue;
    }
    const size_t tab = line.find('\t');
    if (tab != std::string::npos) out[line.substr(0, tab)].push_back(line.substr(tab + 1));
  }
  fs::remove(tsv, ec);
  if (rc != 0) std::cerr << "h2rat_sim avoid: the reminder generator failed (" << cmd << " exited with " << rc << ")\n";
  return rc == 0;
}

// The intent episodes' scene seed and case (episode k: intent case k mod 4 on S + 2 (k div 4) + 1).
const cases::CaseInfo& intent_case_of(long k) { return cases::intent_cases()[static_cast<size_t>(k % 4)]; }
std::uint32_t intent_seed_of(const AvoidArgs& a, long k) { return static_cast<std::uint32_t>(a.seed + 2 * (k / 4) + 1); }
std::string episode_name(const cases::CaseInfo& info, std::uint32_t seed) { return info.id + "-" + std::to_string(seed); }

// reminders["K-I1-1001"]: one reminder per intent episode of this shard, naming its intended candidate. Their
// truths (what `h2rat_sim render --truth` writes, the seed's default intent) go to a temporary directory that
// one call of intent.py --dir reads.
bool intent_reminders(const AvoidArgs& a, long shard, long shards, render::OffscreenRenderer& renderer,
                      std::map<std::string, std::string>& out) {
  std::error_code ec;
  const fs::path dir = fs::temp_directory_path(ec) / ("h2rat-avoid-intent-" + std::to_string(::getpid()));
  fs::create_directories(dir, ec);
  for (long k = 0; k < a.intent_episodes; ++k) {
    if ((a.episodes + k) % shards != shard) continue;
    const cases::CaseInfo& info = intent_case_of(k);
    const std::uint32_t seed = intent_seed_of(a, k);
    try {
      const cases::Sample s = cases::make_sample(info, seed, renderer);
      std::ofstream(dir / (episode_name(info, seed) + ".json")) << s.truth_json.dump() << "\n";
    } catch (const std::runtime_error&) {
      // no moment on this seed: the episode is skipped, it needs no reminder
    }
  }
  const fs::path tsv = dir / "reminders.tsv";
  const std::string cmd = shell_quote(a.python) + " " +
                          shell_quote(a.intent_generator.empty() ? default_tool("intent.py") : a.intent_generator) +
                          " --dir " + shell_quote(dir.string()) + " --seed " + std::to_string(a.reminder_seed) +
                          " --out " + shell_quote(tsv.string()) + " >/dev/null";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(tsv);
  std::string line;
  while (rc == 0 && std::getline(in, line)) {
    const size_t tab = line.find('\t');
    if (tab != std::string::npos) out[line.substr(0, tab)] = line.substr(tab + 1);
  }
  fs::remove_all(dir, ec);
  if (rc != 0) std::cerr << "h2rat_sim avoid: the intent reminder generator failed (" << cmd << " exited with " << rc << ")\n";
  return rc == 0;
}

// A correction table from its JSON file (what correction-table writes), checked as a model's is.
bool read_table(const std::string& path, h2rat::CorrectionTable& t, std::string& why) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return why = "cannot read '" + path + "'", false;
  std::ostringstream text;
  text << in.rdbuf();
  if (h2rat::Status s = h2rat::CorrectionTable::parse(text.str(), t); !s) return why = "'" + path + "': " + s.message(), false;
  return true;
}

// Maps names between a table (or model) and the simulator's catalogue; -1 where a name is unknown.
std::vector<int> map_names(const std::vector<std::string>& from, int (*index)(const std::string&)) {
  std::vector<int> m;
  for (const std::string& n : from) m.push_back(index(n));
  return m;
}

// The recommender: the model (frame -> features -> assess), or the documented truth stand-in.
class Recommender {
 public:
  bool open(const AvoidArgs& a, std::string& why) {
    stand_in_ = a.stand_in == "truth";
    if (!a.table.empty() && !read_table(a.table, table_, why)) return false;
    if (stand_in_) {
      if (a.table.empty()) return why = "--stand-in truth needs --table", false;
    } else {
      if (a.model.empty()) return why = "no model: give --model FILE (or --baselines-only, or --stand-in truth --table T)", false;
      if (h2rat::Status s = h2rat::Model::load(a.model, model_); !s) return why = s.message(), false;
      if (a.table.empty() && model_->corrections().empty())
        return why = "the model '" + a.model + "' has no correction table: embed one (tools/train/correction_table.py) or give --table", false;
      if (h2rat::Status s = h2rat::FrameEncoder::open(h2rat::EncoderOptions{}, encoder_); !s) return why = s.message(), false;
      if (h2rat::Status s = h2rat::check_trunk(*model_, *encoder_, a.allow_trunk_mismatch); !s) return why = s.message(), false;
      ws_ = std::make_unique<h2rat::Workspace>(model_);
      frame_ = std::make_unique<h2rat::EncodedFrame>(model_);
      features_.resize(h2rat::kFeatureCount);
      if (a.table.empty()) {
        model_entity_of_class_.assign(avoid::entity_classes().size(), -1);
        for (size_t e = 0; e < model_->entities().size(); ++e) {
          const int c = avoid::entity_class_index(model_->entities()[e]);
          if (c >= 0) model_entity_of_class_[static_cast<size_t>(c)] = static_cast<int>(e);
        }
        correction_of_model_ = map_names(model_->corrections(), avoid::correction_index);
      }
    }
    if (!a.table.empty()) {
      table_entity_of_class_.assign(avoid::entity_classes().size(), -1);
      for (size_t e = 0; e < table_.entities().size(); ++e) {
        const int c = avoid::entity_class_index(table_.entities()[e]);
        if (c >= 0) table_entity_of_class_[static_cast<size_t>(c)] = static_cast<int>(e);
      }
      correction_of_table_ = map_names(table_.corrections(), avoid::correction_index);
      use_table_ = true;
    }
    return true;
  }

  struct Answer {
    int type = -1;
    int entity = -1;  // simulator class index
    int correction = -1;  // simulator catalogue index
    float probability = 0;
    int candidate = -1;  // intent cases: the candidate the attention lands on (avoid::attended_candidate)
    std::string error;
  };

  Answer recommend(const avoid::Moment& m, int true_type, const std::string& reminder) {
    Answer out;
    if (stand_in_) {
      out.type = true_type;
      out.entity = m.truth_entity;
      from_table(out);
      std::array<float, h2rat::kNumRegions> truth{};
      std::copy(m.truth.attention.begin(), m.truth.attention.end(), truth.begin());
      out.candidate = avoid::attended_candidate(truth, m.candidate_maps);
      return out;
    }
    if (h2rat::Status s = encoder_->encode(m.frame, features_.data()); !s) return out.error = s.message(), out;
    if (h2rat::Status s = ws_->encode(features_.data(), features_.size(), *frame_); !s) return out.error = s.message(), out;
    // After encode (it clears them): the label of every region, in the model's entity indices.
    for (int r = 0; r < h2rat::kNumRegions; ++r) {
      const int c = m.labels[static_cast<size_t>(r)];
      frame_->region_entity[static_cast<size_t>(r)] = static_cast<std::int16_t>(
          c < 0 || use_table_ ? -1 : model_entity_of_class_[static_cast<size_t>(c)]);
    }
    h2rat::Assessment a;
    if (h2rat::Status s = ws_->assess(*frame_, reminder, a); !s) return out.error = s.message(), out;
    out.type = static_cast<int>(a.type);
    out.candidate = avoid::attended_candidate(a.attention, m.candidate_maps);
    if (use_table_) {
      out.entity = avoid::attended_class(a.attention, m.labels);
      from_table(out);
    } else {
      out.entity = a.attended_entity < 0 ? -1 : avoid::entity_class_index(model_->entities()[static_cast<size_t>(a.attended_entity)]);
      out.correction = a.correction < 0 ? -1 : correction_of_model_[static_cast<size_t>(a.correction)];
      out.probability = a.correction_probability;
    }
    return out;
  }

  std::string describe() const {
    if (stand_in_) return "stand-in: true type + human-truth attention + table";
    return std::string("model") + (use_table_ ? " + --table" : " (its own correction table)");
  }

 private:
  void from_table(Answer& out) const {
    const int e = out.entity < 0 ? -1 : table_entity_of_class_[static_cast<size_t>(out.entity)];
    const int c = table_.recommend(static_cast<h2rat::AbnormalType>(out.type), e, &out.probability);
    if (c < 0) return;
    out.correction = correction_of_table_[static_cast<size_t>(c)];
  }

  bool stand_in_ = false, use_table_ = false;
  h2rat::CorrectionTable table_;
  std::vector<int> table_entity_of_class_, correction_of_table_, model_entity_of_class_, correction_of_model_;
  std::shared_ptr<const h2rat::Model> model_;
  std::unique_ptr<h2rat::FrameEncoder> encoder_;
  std::unique_ptr<h2rat::Workspace> ws_;
  std::unique_ptr<h2rat::EncodedFrame> frame_;
  std::vector<float> features_;
};

// Outcomes of (case, seed, correction) runs kept between runs of the command (the simulation is
// deterministic): the baselines of a long run can be computed once, before the model exists. The key
// carries kExecutorVersion: bump it whenever the cases, the catalogue or the executor change.
// avoid-3: K-P2's moment comes while the cup is still held; place_within_reach keeps the cup right of the plate.
// The intent cases' outcomes are keyed by their intended candidate too (the judge's task depends on it); the
// sixteen's outcomes did not change with them, so the version stays.
constexpr const char* kExecutorVersion = "avoid-3";

// A content fingerprint of a file (the engine's SHA-256, hex; "" for no file): answers are keyed by what the
// model and table files hold, not their names or sizes (two trainings of one architecture have the same size).
std::string file_fingerprint(const std::string& path) {
  if (path.empty()) return "";
  std::string hex;
  return h2rat::sha256_file(path, hex) ? hex : std::string("unreadable");
}

class OutcomeCache {
 public:
  bool open(const std::vector<std::string>& paths, std::string& why) {
    for (const std::string& path : paths) {
      std::ifstream in(path);
      std::string line;
      while (std::getline(in, line)) {
        try {
          const nlohmann::json j = nlohmann::json::parse(line);
          if (j.contains("answer")) {
            answers_[j.at("key").get<std::string>()] = j.at("answer");
            continue;
          }
          avoid::Outcome o;
          o.corrected = j.at("corrected").get<bool>();
          o.judgement.success = j.at("success").get<bool>();
          o.judgement.reason = j.at("reason").get<std::string>();
          o.plan_error = j.value("plan_error", "");
          entries_[j.at("key").get<std::string>()] = o;
        } catch (const std::exception&) {
          // A line cut short by an interrupted run: ignored (the run is simply done again).
        }
      }
    }
    if (!paths.empty()) {
      out_.open(paths.front(), std::ios::app);
      if (!out_) return why = "cannot append to --cache '" + paths.front() + "'", false;
    }
    return true;
  }
  static std::string key(const std::string& case_id, std::uint32_t seed, const std::string& correction) {
    return std::string(kExecutorVersion) + "|" + case_id + "|" + std::to_string(seed) + "|" + correction;
  }
  const avoid::Outcome* find(const std::string& k) const {
    const auto it = entries_.find(k);
    return it == entries_.end() ? nullptr : &it->second;
  }
  void put(const std::string& k, const avoid::Outcome& o) {
    entries_[k] = o;
    if (out_) {
      out_ << nlohmann::json{{"key", k}, {"corrected", o.corrected}, {"success", o.judgement.success},
                             {"reason", o.judgement.reason}, {"plan_error", o.plan_error}}
                  .dump()
           << std::endl;
    }
  }
  size_t size() const { return entries_.size(); }
  // A recommender's answers (keyed by recommender, model and table files, case, seed, reminder).
  const nlohmann::json* find_answer(const std::string& k) const {
    const auto it = answers_.find(k);
    return it == answers_.end() ? nullptr : &it->second;
  }
  void put_answer(const std::string& k, const nlohmann::json& answer) {
    answers_[k] = answer;
    if (out_) out_ << nlohmann::json{{"key", k}, {"answer", answer}}.dump() << std::endl;
  }

 private:
  std::map<std::string, avoid::Outcome> entries_;
  std::map<std::string, nlohmann::json> answers_;
  std::ofstream out_;
};

// One episode's outcomes by name: from the cache, or simulated once (and put there).
class EpisodeOutcomes {
 public:
  EpisodeOutcomes(OutcomeCache& cache, std::string case_key, std::uint32_t seed)
      : cache_(cache), case_key_(std::move(case_key)), seed_(seed) {}
  const avoid::Outcome& get(const std::string& name, const std::function<avoid::Outcome()>& simulate) {
    auto it = got_.find(name);
    if (it != got_.end()) return it->second;
    const std::string k = OutcomeCache::key(case_key_, seed_, name);
    if (const avoid::Outcome* hit = cache_.find(k)) return got_.emplace(name, *hit).first->second;
    it = got_.emplace(name, simulate()).first;
    cache_.put(k, it->second);
    return it->second;
  }

 private:
  OutcomeCache& cache_;
  std::string case_key_;
  std::uint32_t seed_;
  std::map<std::string, avoid::Outcome> got_;
};

struct Tally {
  long n = 0, model = 0, none = 0, random = 0, oracle = 0;
  nlohmann::json json(bool with_model) const {
    auto rate = [this](long k) { return n ? static_cast<double>(k) / n : 0.0; };
    nlohmann::json j = {{"episodes", n}, {"none", rate(none)}, {"random", rate(random)}, {"oracle", rate(oracle)}};
    if (with_model) j["avoidance_rate"] = rate(model);
    return j;
  }
};

// {key: f(tally)} for every key of a tally map (an empty object when there is none).
template <class F>
nlohmann::json per_key(const std::map<std::string, Tally>& tallies, F f) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [k, t] : tallies) j[k] = f(t);
  return j;
}

std::string correction_name(int c) { return c < 0 ? std::string("none") : avoid::correction_names()[static_cast<size_t>(c)]; }

void progress(long done, long total, long avoided, double seconds) {
  const int width = 30;
  const int filled = total ? static_cast<int>(width * done / total) : width;
  std::fprintf(stderr, "\r[%s%s] %ld/%ld episodes, %ld avoided, %.1f s/episode ", std::string(filled, '#').c_str(),
               std::string(width - filled, '.').c_str(), done, total, avoided, done ? seconds / done : 0.0);
  std::fflush(stderr);
}

// The moment's frame, region labels and truth entity: rendered, or read from --frames DIR where an earlier run
// wrote them (<case>-<seed>.png, lossless, and .json); written there when the directory is given.
const avoid::Moment* moment_of(avoid::Episode& ep, render::OffscreenRenderer& renderer, const std::string& dir,
                               avoid::Moment& stored) {
  const std::string stem = dir.empty() ? "" : (fs::path(dir) / (ep.info().id + "-" + std::to_string(ep.seed()))).string();
  if (!stem.empty() && fs::is_regular_file(stem + ".json") && fs::is_regular_file(stem + ".png")) {
    try {
      std::ifstream in(stem + ".json");
      const nlohmann::json j = nlohmann::json::parse(in);
      stored.frame = cv::imread(stem + ".png", cv::IMREAD_COLOR);
      const auto labels = j.at("labels").get<std::vector<int>>();
      if (!stored.frame.empty() && labels.size() == stored.labels.size()) {
        for (size_t r = 0; r < labels.size(); ++r) stored.labels[r] = static_cast<std::int16_t>(labels[r]);
        stored.truth_entity = j.at("truth_entity").get<int>();
        return &stored;
      }
    } catch (const std::exception&) {
      // unreadable: rendered again below
    }
  }
  const avoid::Moment& m = ep.moment(&renderer);
  if (!stem.empty()) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    cv::imwrite(stem + ".png", m.frame);
    std::ofstream out(stem + ".json");
    out << nlohmann::json{{"labels", std::vector<int>(m.labels.begin(), m.labels.end())}, {"truth_entity", m.truth_entity}}.dump()
        << "\n";
  }
  return &m;
}

// The recommender's answer for one episode. Kept in the cache too, so that shards' runs can be summed up by
// one more run.
Recommender::Answer cached_answer(Recommender& recommender, OutcomeCache& cache, const std::string& key,
                                  const avoid::Moment& m, int true_type, const std::string& reminder) {
  Recommender::Answer ans;
  if (const nlohmann::json* hit = cache.find_answer(key)) {
    ans.type = hit->at("type").get<int>();
    ans.entity = hit->at("entity").get<int>();
    ans.correction = hit->at("correction").get<int>();
    ans.probability = hit->at("probability").get<float>();
    ans.candidate = hit->value("candidate", -1);
    return ans;
  }
  ans = recommender.recommend(m, true_type, reminder);
  if (!ans.error.empty()) throw std::runtime_error("assess: " + ans.error);
  nlohmann::json j = {{"type", ans.type}, {"entity", ans.entity}, {"correction", ans.correction},
                      {"probability", ans.probability}};
  if (!m.candidate_maps.empty()) j["candidate"] = ans.candidate;
  cache.put_answer(key, j);
  return ans;
}

void count(Tally& t, bool model_ok, bool none_ok, bool random_ok, bool oracle_ok) {
  ++t.n;
  t.model += model_ok;
  t.none += none_ok;
  t.random += random_ok;
  t.oracle += oracle_ok;
}

// What the whole run shares: arguments, the cache, the recommender and its reminders, the renderer.
struct Run {
  const AvoidArgs& a;
  bool with_model;
  OutcomeCache& cache;
  Recommender& recommender;
  render::OffscreenRenderer& renderer;
  std::string model_print, table_print;
  std::string answer_key(const std::string& episode, std::uint32_t seed, const std::string& reminder) const {
    return std::string(kExecutorVersion) + "|answer|" + recommender.describe() + "|" + model_print + "|" + table_print +
           "|" + episode + "|" + std::to_string(seed) + "|" + reminder;
  }
};

// Standard episode i: case i mod 16 on seed S + 2 (i div 16) + 1.
void standard_episode(Run& run, long i, const std::map<std::string, std::vector<std::string>>& reminders,
                      bool with_details, nlohmann::json& d, std::map<std::string, Tally*>& tallies) {
  const AvoidArgs& a = run.a;
  const cases::CaseInfo& info = cases::all_cases()[static_cast<size_t>(i % 16)];
  const long j = i / 16;
  const auto seed = static_cast<std::uint32_t>(a.seed + 2 * j + 1);
  d = {{"episode", i}, {"case", info.id}, {"seed", seed}};
  avoid::Episode ep(info, seed);
  // The frame, its labels and the truth are needed for the recommendation (and the details' truth entity).
  avoid::Moment stored;
  const avoid::Moment* m = nullptr;
  if (run.with_model || with_details) m = moment_of(ep, run.renderer, a.frames, stored);
  std::mt19937 rng(static_cast<std::uint32_t>(a.random_seed * 1000003 + i));
  const int random = static_cast<int>(rng() % static_cast<std::uint32_t>(avoid::correction_names().size()));
  const int oracle = avoid::oracle_correction(info.id);
  EpisodeOutcomes outcomes(run.cache, info.id, seed);
  auto outcome = [&](int c) -> const avoid::Outcome& {
    return outcomes.get(correction_name(c), [&] { return ep.corrected(c); });
  };
  const bool none_ok = outcome(-1).judgement.success, random_ok = outcome(random).judgement.success,
             oracle_ok = outcome(oracle).judgement.success;
  bool model_ok = false;
  if (run.with_model) {
    const auto it = reminders.find(info.id);
    const std::string reminder = it == reminders.end() || it->second.empty() ? "" : it->second[static_cast<size_t>(j) % it->second.size()];
    const Recommender::Answer ans = cached_answer(run.recommender, run.cache, run.answer_key(info.id, seed, reminder), *m,
                                                  static_cast<int>(info.type), reminder);
    const avoid::Outcome& o = outcome(ans.correction);
    model_ok = o.judgement.success;
    d["reminder"] = reminder;
    d["predicted_type"] = ans.type < 0 ? "none" : h2rat::type_name(static_cast<h2rat::AbnormalType>(ans.type));
    d["attended_entity"] = ans.entity < 0 ? "none" : avoid::entity_classes()[static_cast<size_t>(ans.entity)];
    d["correction"] = correction_name(ans.correction);
    d["correction_probability"] = ans.probability;
    d["result"] = o.judgement.reason;
    if (!o.plan_error.empty()) d["plan_error"] = o.plan_error;
  }
  if (m) d["truth_entity"] = m->truth_entity < 0 ? "none" : avoid::entity_classes()[static_cast<size_t>(m->truth_entity)];
  d["none"] = {none_ok, outcome(-1).judgement.reason};
  d["random"] = {correction_name(random), random_ok, outcome(random).judgement.reason};
  d["oracle"] = {correction_name(oracle), oracle_ok, outcome(oracle).judgement.reason};
  if (!outcome(oracle).plan_error.empty()) d["oracle_plan_error"] = outcome(oracle).plan_error;
  d["oracle_steps"] = outcome(oracle).steps;
  for (const std::string& k : {std::string("all"), std::string("type:") + h2rat::type_name(info.type), "case:" + info.id})
    count(*tallies.at(k), model_ok, none_ok, random_ok, oracle_ok);
}

// Intent episode k: intent case k mod 4 on seed S + 2 (k div 4) + 1, the seed's default intended candidate.
// Its corrections take a candidate: the oracle the intended one, the random baseline one drawn (seeded) from
// the candidates the robot is not going for (the robot already goes for its own; asked for it, nothing would
// change), the model the one its attention lands on when it names the case's type (else its table's correction).
void intent_episode(Run& run, long k, const std::map<std::string, std::string>& reminders, nlohmann::json& d,
                    std::map<std::string, Tally*>& tallies) {
  const AvoidArgs& a = run.a;
  const cases::CaseInfo& info = intent_case_of(k);
  const std::uint32_t seed = intent_seed_of(a, k);
  d = {{"intent_episode", k}, {"case", info.id}, {"seed", seed}};
  avoid::Episode ep(info, seed);
  const avoid::Moment& m = ep.moment(run.with_model ? &run.renderer : nullptr);
  const std::vector<cases::Candidate>& candidates = m.result.candidates;
  const int robot = m.result.robot_target, intended = m.intended;
  std::vector<int> others;
  for (int c = 0; c < static_cast<int>(candidates.size()); ++c)
    if (c != robot) others.push_back(c);
  std::mt19937 rng(static_cast<std::uint32_t>(a.random_seed * 1000003 + 500009 + k));
  const int random = others[rng() % others.size()];
  // Outcomes by correction, for this intended candidate (the judge's task depends on it).
  EpisodeOutcomes outcomes(run.cache, info.id + "@" + candidates[static_cast<size_t>(intended)].entity, seed);
  auto to = [&](int c) -> const avoid::Outcome& {
    return outcomes.get("to:" + candidates[static_cast<size_t>(c)].entity, [&] { return ep.to_candidate(c); });
  };
  auto corrected = [&](int c) -> const avoid::Outcome& {
    return outcomes.get(correction_name(c), [&] { return ep.corrected(c); });
  };
  auto entity = [&](int c) { return c < 0 ? std::string("none") : candidates[static_cast<size_t>(c)].entity; };
  const avoid::Outcome& none = corrected(-1);
  const avoid::Outcome& oracle = to(intended);
  const avoid::Outcome& rand = to(random);
  bool model_ok = false;
  if (run.with_model) {
    const auto it = reminders.find(episode_name(info, seed));
    const std::string reminder = it == reminders.end() ? "" : it->second;
    const Recommender::Answer ans = cached_answer(run.recommender, run.cache, run.answer_key(info.id, seed, reminder), m,
                                                  static_cast<int>(info.type), reminder);
    const bool by_candidate = ans.type == static_cast<int>(info.type) && ans.candidate >= 0;
    const avoid::Outcome& o = by_candidate ? to(ans.candidate) : corrected(ans.correction);
    model_ok = o.judgement.success;
    d["reminder"] = reminder;
    d["predicted_type"] = ans.type < 0 ? "none" : h2rat::type_name(static_cast<h2rat::AbnormalType>(ans.type));
    d["attended_candidate"] = entity(ans.candidate);
    d["correction"] = by_candidate ? "to:" + entity(ans.candidate) : correction_name(ans.correction);
    d["result"] = o.judgement.reason;
    if (!o.plan_error.empty()) d["plan_error"] = o.plan_error;
  }
  d["robot_target"] = entity(robot);
  d["intended"] = entity(intended);
  d["none"] = {none.judgement.success, none.judgement.reason};
  d["random"] = {"to:" + entity(random), rand.judgement.success, rand.judgement.reason};
  d["oracle"] = {"to:" + entity(intended), oracle.judgement.success, oracle.judgement.reason};
  if (!oracle.plan_error.empty()) d["oracle_plan_error"] = oracle.plan_error;
  // What the judge read where the oracle failed (simulated in this run; a cached outcome keeps only its reason).
  if (!oracle.judgement.success && !oracle.judgement.measured.is_null()) d["oracle_measured"] = oracle.judgement.measured;
  d["oracle_steps"] = oracle.steps;
  for (const std::string& key : {std::string("intent"), "intent:" + info.id})
    count(*tallies.at(key), model_ok, none.judgement.success, rand.judgement.success, oracle.judgement.success);
}

// {"episodes", "skipped", ["avoidance_rate"], "baselines", "per_case" (or "per_type" too), ...}
nlohmann::json summary(const Tally& all, const std::map<std::string, Tally>& per_type,
                       const std::map<std::string, Tally>& per_case, long skipped, bool with_model) {
  auto rate = [](long k, long n) { return n ? static_cast<double>(k) / n : 0.0; };
  nlohmann::json out;
  if (with_model) out["avoidance_rate"] = rate(all.model, all.n);
  // The model's rate per key, or (baselines only) each key's baselines.
  auto headline = [&](const Tally& t) { return with_model ? nlohmann::json(rate(t.model, t.n)) : t.json(false); };
  out["per_type"] = per_key(per_type, headline);
  out["per_case"] = per_key(per_case, headline);
  out["baselines"] = {{"none", rate(all.none, all.n)}, {"random", rate(all.random, all.n)}, {"oracle", rate(all.oracle, all.n)}};
  out["episodes"] = all.n;
  out["skipped"] = skipped;
  if (with_model) {
    auto baselines = [](const Tally& t) { return t.json(false); };
    out["baselines_per_type"] = per_key(per_type, baselines);
    out["baselines_per_case"] = per_key(per_case, baselines);
  }
  return out;
}

void print_table(const char* title, const Tally& all, const std::vector<const std::map<std::string, Tally>*>& groups,
                 bool with_model) {
  auto rate = [](long k, long n) { return n ? static_cast<double>(k) / n : 0.0; };
  std::printf("%-24s %9s %9s %9s %9s %9s\n", title, "episodes", with_model ? "avoided" : "", "none", "random", "oracle");
  auto row = [&](const std::string& k, const Tally& t) {
    std::printf("%-24s %9ld %9s %9.3f %9.3f %9.3f\n", k.c_str(), t.n,
                with_model ? std::to_string(rate(t.model, t.n)).substr(0, 5).c_str() : "", rate(t.none, t.n),
                rate(t.random, t.n), rate(t.oracle, t.n));
  };
  row("all", all);
  for (const auto* tallies : groups)
    for (const auto& [k, t] : *tallies) row(k, t);
}

int run_avoid(const AvoidArgs& a) {
  if (a.episodes < 0 || a.episodes > 100000) return usage_error("--episodes must be in 0..100000");
  if (a.intent_episodes < 0 || a.intent_episodes > 100000) return usage_error("--intent-episodes must be in 0..100000");
  if (a.episodes + a.intent_episodes < 1) return usage_error("no episodes: give --episodes N and/or --intent-episodes M");
  const long per_case = (a.episodes + 15) / 16, per_intent_case = (a.intent_episodes + 3) / 4;
  if (a.seed < 0 || a.seed + 2 * std::max(per_case, per_intent_case) + 1 > 0xffffffffLL)
    return usage_error("--seed + 2 x episodes per case must stay within 0..4294967295");
  if (!a.stand_in.empty() && a.stand_in != "truth") return usage_error("--stand-in: only 'truth' is known");
  long shard = 0, shards = 1;
  if (!a.shard.empty()) {
    char slash = 0;
    std::istringstream in(a.shard);
    if (!(in >> shard >> slash >> shards) || slash != '/' || shards < 1 || shard < 0 || shard >= shards || !in.eof())
      return usage_error("--shard must be K/N with 0 <= K < N");
  }
  OutcomeCache cache;
  {
    std::string why;
    if (!cache.open(a.cache, why)) return usage_error(why);
  }
  const bool with_model = !a.baselines_only;
  Recommender recommender;
  std::string why;
  if (with_model && !recommender.open(a, why)) {
    std::cerr << "h2rat_sim avoid: " << why << "\n";
    return 2;
  }
  render::OffscreenRenderer renderer;
  std::map<std::string, std::vector<std::string>> reminders;
  std::map<std::string, std::string> intent_reminders_of;
  const bool words = with_model && a.stand_in.empty();
  if (words && a.episodes > 0 && !generate_reminders(a, per_case, reminders)) return 1;
  if (words && a.intent_episodes > 0 && !intent_reminders(a, shard, shards, renderer, intent_reminders_of)) return 1;
  std::ofstream details;
  if (!a.details.empty()) {
    details.open(a.details);
    if (!details) return usage_error("cannot write --details '" + a.details + "'");
  }
  Run run{a, with_model, cache, recommender, renderer, with_model ? file_fingerprint(a.model) : "",
          with_model ? file_fingerprint(a.table) : ""};
  Tally all, intent_all;
  std::map<std::string, Tally> per_type, per_case_tally, intent_per_case;
  std::map<std::string, Tally*> tallies = {{"all", &all}, {"intent", &intent_all}};
  for (const cases::CaseInfo& c : cases::all_cases()) {
    tallies["case:" + c.id] = &per_case_tally[c.id];
    tallies[std::string("type:") + h2rat::type_name(c.type)] = &per_type[h2rat::type_name(c.type)];
  }
  // Only the cases that have episodes are reported.
  for (const cases::CaseInfo& c : cases::intent_cases()) tallies["intent:" + c.id] = &intent_per_case[c.id];
  long skipped = 0, intent_skipped = 0;
  const long total = a.episodes + a.intent_episodes, mine = (total + shards - 1 - shard) / shards;
  const auto start = std::chrono::steady_clock::now();
  progress(0, mine, 0, 0);
  for (long i = 0; i < total; ++i) {
    if (i % shards != shard) continue;
    const bool intent = i >= a.episodes;
    nlohmann::json d;
    try {
      if (intent) intent_episode(run, i - a.episodes, intent_reminders_of, d, tallies);
      else standard_episode(run, i, reminders, static_cast<bool>(details), d, tallies);
    } catch (const std::exception& e) {
      ++(intent ? intent_skipped : skipped);
      d["skipped"] = e.what();
    }
    if (details) details << d.dump() << std::endl;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const long done = all.n + intent_all.n + skipped + intent_skipped;
    progress(done, mine, with_model ? all.model + intent_all.model : all.oracle + intent_all.oracle, s);
  }
  std::fprintf(stderr, "\n");
  for (auto* m : {&per_type, &per_case_tally, &intent_per_case})
    for (auto it = m->begin(); it != m->end();) it = it->second.n ? std::next(it) : m->erase(it);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const long judged = all.n + skipped + intent_all.n + intent_skipped;
  nlohmann::json out = summary(all, per_type, per_case_tally, skipped, with_model);
  out["seeds"] = "case i mod 16 on seed " + std::to_string(a.seed) + " + 2*(i div 16) + 1 (a dataset's odd, test offsets)";
  out["recommender"] = with_model ? recommender.describe() : "none (--baselines-only)";
  out["seconds_per_episode"] = judged ? seconds / static_cast<double>(judged) : 0.0;
  if (!a.cache.empty()) out["cache"] = a.cache.front();
  if (shards > 1) out["shard"] = a.shard;
  if (a.intent_episodes > 0) {
    nlohmann::json in = summary(intent_all, {}, intent_per_case, intent_skipped, with_model);
    in.erase("per_type");
    if (in.contains("baselines_per_type")) in.erase("baselines_per_type");
    in["seeds"] = "intent case k mod 4 on seed " + std::to_string(a.seed) +
                  " + 2*(k div 4) + 1, the seed's default intended candidate";
    in["random"] = "a candidate other than the robot's target, uniform, seeded";
    out["intent"] = in;
  }
  if (a.json) {
    std::cout << out.dump() << "\n";
    return 0;
  }
  if (a.episodes > 0) print_table("standard", all, {&per_type, &per_case_tally}, with_model);
  if (a.intent_episodes > 0) print_table("intent", intent_all, {&intent_per_case}, with_model);
  std::printf("%ld + %ld intent skipped (no reminder moment), %.2f s per episode, recommender: %s\n", skipped,
              intent_skipped, out["seconds_per_episode"].get<double>(), out["recommender"].get<std::string>().c_str());
  return 0;
}

void add_avoid(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("avoid", "Failure avoidance: assess at the reminder moment, correct, judge (docs/avoidance.md)");
  auto args = std::make_shared<AvoidArgs>();
  cmd->add_option("--episodes", args->episodes, "standard episodes (case i mod 16)");
  cmd->add_option("--intent-episodes", args->intent_episodes,
                  "intent episodes (intent case k mod 4, the seed's default intended candidate), reported apart");
  cmd->add_option("--seed", args->seed, "dataset seed S: episodes use S + 2j + 1, the test half (default 1000)");
  cmd->add_option("--model", args->model, "model file with a correction table (or give --table)");
  cmd->add_option("--table", args->table, "correction table JSON used instead of the model's");
  cmd->add_option("--stand-in", args->stand_in,
                  "'truth': true type + human-truth attention instead of a model (development only)");
  cmd->add_flag("--baselines-only", args->baselines_only, "no recommender: only none / random / oracle");
  cmd->add_option("--reminder-seed", args->reminder_seed, "seed of the reminder generator (default 9)");
  cmd->add_option("--random-seed", args->random_seed, "seed of the random-correction baseline (default 1)");
  cmd->add_option("--details", args->details, "one JSON line per episode");
  cmd->add_option("--python", args->python, "interpreter for the reminder generator (default /usr/bin/python3)");
  cmd->add_option("--generator", args->generator, "reminder generator script (default tools/reminders/generate.py)");
  cmd->add_option("--intent-generator", args->intent_generator,
                  "intent reminder script, run once with --dir (default tools/reminders/intent.py)");
  cmd->add_flag("--allow-trunk-mismatch", args->allow_trunk_mismatch, "only warn when the trunk is not the model's");
  cmd->add_flag("--json", args->json, "print the result as JSON");
  cmd->add_option("--cache", args->cache,
                  "JSONL of (case, seed, correction) outcomes: read (every file given), appended to (the first)");
  cmd->add_option("--frames", args->frames, "directory keeping each moment's frame and region labels between runs");
  cmd->add_option("--shard", args->shard, "K/N: only episodes i with i mod N = K (run N processes, one cache each)");
  cmd->callback([args, &exit_code] { exit_code = run_avoid(*args); });
}

const h2rat::sim_cli::Registrar registrar(add_avoid);

}  // namespace
