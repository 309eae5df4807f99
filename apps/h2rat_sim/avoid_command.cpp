// h2rat_sim avoid --episodes N --seed S [--model M] [--json]
// Failure avoidance closed in the simulator (docs/avoidance.md). Episode i runs case i mod 16 on scene
// seed S + 2 (i div 16) + 1: the odd offsets, i.e. the TEST half of a dataset generated with --seed S
// (generate_command.cpp splits by seed: odd k test). At the reminder moment it renders the frame, takes a
// reminder from tools/reminders/generate.py (one call for the whole run, seeded), encodes the frame
// (h2rat::FrameEncoder), labels the regions with the scene entity classes, assesses, executes the recommended
// correction and judges the end state by the physics. Baselines on the same episodes: no correction, a random
// correction (seeded), the oracle correction of the true case.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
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

namespace {

namespace fs = std::filesystem;
using namespace h2rat::sim;

struct AvoidArgs {
  long long episodes = 0, seed = 1000, reminder_seed = 9, random_seed = 1;
  std::string model, table, stand_in, details, python = "/usr/bin/python3", generator, shard, frames;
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

std::string default_generator() {
  if (const char* env = std::getenv("H2RAT_TOOLS")) return (fs::path(env) / "reminders" / "generate.py").string();
  return (fs::path(H2RAT_TOOLS_DIR) / "reminders" / "generate.py").string();
}

// reminders[case][j]: one generator call for the whole run.
bool generate_reminders(const AvoidArgs& a, long per_case, std::map<std::string, std::vector<std::string>>& out) {
  std::error_code ec;
  const fs::path tsv = fs::temp_directory_path(ec) / ("h2rat-avoid-reminders-" + std::to_string(::getpid()) + ".tsv");
  const std::string cmd = shell_quote(a.python) + " " + shell_quote(a.generator.empty() ? default_generator() : a.generator) +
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
    std::string error;
  };

  Answer recommend(const avoid::Moment& m, int true_type, const std::string& reminder) {
    Answer out;
    if (stand_in_) {
      out.type = true_type;
      out.entity = m.truth_entity;
      from_table(out);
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

int run_avoid(const AvoidArgs& a) {
  if (a.episodes < 1 || a.episodes > 100000) return usage_error("--episodes must be in 1..100000");
  const long per_case = (a.episodes + 15) / 16;
  if (a.seed < 0 || a.seed + 2 * per_case + 1 > 0xffffffffLL) return usage_error("--seed + 2 x episodes/16 must stay within 0..4294967295");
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
  std::map<std::string, std::vector<std::string>> reminders;
  if (with_model && !a.stand_in.size() && !generate_reminders(a, per_case, reminders)) return 1;
  std::ofstream details;
  if (!a.details.empty()) {
    details.open(a.details);
    if (!details) return usage_error("cannot write --details '" + a.details + "'");
  }
  const std::string model_print = with_model ? file_fingerprint(a.model) : "",
                    table_print = with_model ? file_fingerprint(a.table) : "";
  const auto& cases_list = cases::all_cases();
  const int corrections = static_cast<int>(avoid::correction_names().size());
  render::OffscreenRenderer renderer;
  Tally all;
  std::map<std::string, Tally> per_type, per_case_tally;
  long skipped = 0;
  const auto start = std::chrono::steady_clock::now();
  progress(0, (a.episodes + shards - 1 - shard) / shards, 0, 0);
  for (long i = 0; i < a.episodes; ++i) {
    if (i % shards != shard) continue;
    const cases::CaseInfo& info = cases_list[static_cast<size_t>(i % 16)];
    const long j = i / 16;
    const auto seed = static_cast<std::uint32_t>(a.seed + 2 * j + 1);
    nlohmann::json d = {{"episode", i}, {"case", info.id}, {"seed", seed}};
    try {
      avoid::Episode ep(info, seed);
      // The frame, its labels and the truth are needed for the recommendation (and the details' truth entity).
      avoid::Moment stored;
      const avoid::Moment* m = nullptr;
      if (with_model || details) m = moment_of(ep, renderer, a.frames, stored);
      std::mt19937 rng(static_cast<std::uint32_t>(a.random_seed * 1000003 + i));
      const int random = static_cast<int>(rng() % static_cast<std::uint32_t>(corrections));
      const int oracle = avoid::oracle_correction(info.id);
      std::map<int, avoid::Outcome> outcomes;
      auto name = [](int c) { return c < 0 ? std::string("none") : avoid::correction_names()[static_cast<size_t>(c)]; };
      auto outcome = [&](int c) -> const avoid::Outcome& {
        auto it = outcomes.find(c);
        if (it == outcomes.end()) {
          const std::string k = OutcomeCache::key(info.id, seed, name(c));
          if (const avoid::Outcome* hit = cache.find(k)) {
            it = outcomes.emplace(c, *hit).first;
          } else {
            it = outcomes.emplace(c, ep.corrected(c)).first;
            cache.put(k, it->second);
          }
        }
        return it->second;
      };
      const bool none_ok = outcome(-1).judgement.success, random_ok = outcome(random).judgement.success,
                 oracle_ok = outcome(oracle).judgement.success;
      bool model_ok = false;
      if (with_model) {
        const auto& rs = reminders[info.id];
        const std::string reminder = rs.empty() ? "" : rs[static_cast<size_t>(j) % rs.size()];
        // The model's answer is kept in the cache too, so that shards' runs can be summed up by one more run.
        const std::string answer_key = std::string(kExecutorVersion) + "|answer|" + recommender.describe() + "|" +
                                       model_print + "|" + table_print + "|" + info.id + "|" + std::to_string(seed) + "|" +
                                       reminder;
        Recommender::Answer ans;
        if (const nlohmann::json* hit = cache.find_answer(answer_key)) {
          ans.type = hit->at("type").get<int>();
          ans.entity = hit->at("entity").get<int>();
          ans.correction = hit->at("correction").get<int>();
          ans.probability = hit->at("probability").get<float>();
        } else {
          ans = recommender.recommend(*m, static_cast<int>(info.type), reminder);
          if (!ans.error.empty()) throw std::runtime_error("assess: " + ans.error);
          cache.put_answer(answer_key, {{"type", ans.type}, {"entity", ans.entity}, {"correction", ans.correction},
                                        {"probability", ans.probability}});
        }
        const avoid::Outcome& o = outcome(ans.correction);
        model_ok = o.judgement.success;
        d["reminder"] = reminder;
        d["predicted_type"] = ans.type < 0 ? "none" : h2rat::type_name(static_cast<h2rat::AbnormalType>(ans.type));
        d["attended_entity"] = ans.entity < 0 ? "none" : avoid::entity_classes()[static_cast<size_t>(ans.entity)];
        d["correction"] = name(ans.correction);
        d["correction_probability"] = ans.probability;
        d["result"] = o.judgement.reason;
        if (!o.plan_error.empty()) d["plan_error"] = o.plan_error;
      }
      if (m) d["truth_entity"] = m->truth_entity < 0 ? "none" : avoid::entity_classes()[static_cast<size_t>(m->truth_entity)];
      d["none"] = {none_ok, outcome(-1).judgement.reason};
      d["random"] = {name(random), random_ok, outcome(random).judgement.reason};
      d["oracle"] = {name(oracle), oracle_ok, outcome(oracle).judgement.reason};
      if (!outcome(oracle).plan_error.empty()) d["oracle_plan_error"] = outcome(oracle).plan_error;
      d["oracle_steps"] = outcome(oracle).steps;
      for (Tally* t : {&all, &per_type[h2rat::type_name(info.type)], &per_case_tally[info.id]}) {
        ++t->n;
        t->model += model_ok;
        t->none += none_ok;
        t->random += random_ok;
        t->oracle += oracle_ok;
      }
    } catch (const std::exception& e) {
      ++skipped;
      d["skipped"] = e.what();
    }
    if (details) details << d.dump() << std::endl;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    progress(all.n + skipped, (a.episodes + shards - 1 - shard) / shards, with_model ? all.model : all.oracle, s);
  }
  std::fprintf(stderr, "\n");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  auto rate = [](long k, long n) { return n ? static_cast<double>(k) / n : 0.0; };
  nlohmann::json out;
  if (with_model) out["avoidance_rate"] = rate(all.model, all.n);
  // The model's rate per key, or (baselines only) each key's baselines.
  auto headline = [&](const Tally& t) { return with_model ? nlohmann::json(rate(t.model, t.n)) : t.json(false); };
  out["per_type"] = per_key(per_type, headline);
  out["per_case"] = per_key(per_case_tally, headline);
  out["baselines"] = {{"none", rate(all.none, all.n)}, {"random", rate(all.random, all.n)}, {"oracle", rate(all.oracle, all.n)}};
  out["episodes"] = all.n;
  out["skipped"] = skipped;
  out["seeds"] = "case i mod 16 on seed " + std::to_string(a.seed) + " + 2*(i div 16) + 1 (a dataset's odd, test offsets)";
  out["recommender"] = with_model ? recommender.describe() : "none (--baselines-only)";
  out["seconds_per_episode"] = all.n + skipped ? seconds / static_cast<double>(all.n + skipped) : 0.0;
  if (!a.cache.empty()) out["cache"] = a.cache.front();
  if (shards > 1) out["shard"] = a.shard;
  if (with_model) {
    auto baselines = [](const Tally& t) { return t.json(false); };
    out["baselines_per_type"] = per_key(per_type, baselines);
    out["baselines_per_case"] = per_key(per_case_tally, baselines);
  }
  if (a.json) {
    std::cout << out.dump() << "\n";
  } else {
    std::printf("%-24s %9s %9s %9s %9s %9s\n", "", "episodes", with_model ? "avoided" : "", "none", "random", "oracle");
    auto row = [&](const std::string& k, const Tally& t) {
      std::printf("%-24s %9ld %9s %9.3f %9.3f %9.3f\n", k.c_str(), t.n,
                  with_model ? std::to_string(rate(t.model, t.n)).substr(0, 5).c_str() : "", rate(t.none, t.n),
                  rate(t.random, t.n), rate(t.oracle, t.n));
    };
    row("all", all);
    for (const auto* tallies : {&per_type, &per_case_tally})
      for (const auto& [k, t] : *tallies) row(k, t);
    std::printf("%ld skipped (no reminder moment), %.2f s per episode, recommender: %s\n", skipped,
                out["seconds_per_episode"].get<double>(), out["recommender"].get<std::string>().c_str());
  }
  return 0;
}

void add_avoid(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("avoid", "Failure avoidance: assess at the reminder moment, correct, judge (docs/avoidance.md)");
  auto args = std::make_shared<AvoidArgs>();
  cmd->add_option("--episodes", args->episodes, "episodes (case i mod 16)")->required();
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
