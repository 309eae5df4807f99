// h2rat_eval: scores a model on a dataset directory (docs/dataset-format.md) the way the model card reports it:
// type accuracy and the 4x4 confusion, the paper's attention-transfer measure (P-R over tau, accuracy at
// tau = 0.5, per type), with the border filter off and on, against a uniform and an all-objects reference map.
//
//   h2rat_eval DIR [--model M.safetensors] [--split test|train|all] [--features TAG | --encode]
//                  [--backend B --precision P --threads N --trunk T.onnx] [--border R]
//                  [--plot PR.png] [--json] [--reminders FILE.tsv [--frames-per-reminder N]]
//                  [--recurrent fp32|fp16|bf16|int8|auto] [--ablate [--ablate-seed S]]
//
// --ablate: the language ablation (ablation.h): each pair is also scored with the reminder "stop" and with a
// reminder of another case of the same scene, at the headline border; the JSON gains "ablation".
//
// --recurrent (default auto): the form of the LSTM's recurrent weights; when it is not fp32 every assessment is
// also made by an fp32 copy of the model and the two are compared (same type, attention L1 over the regions).
//
// Features: the cache DIR/features/<tag> made with the model's trunk (the one matching --backend/--precision
// when given), else the frames are encoded now with the engine's FrameEncoder.
// Reminders: DIR/pairs.tsv (made by tools/train/make_pairs.py when missing), or with --reminders every
// reminder of FILE.tsv (columns case, reminder) on the frames of its case in DIR.
// --reminders without DIR: fresh frames of every case are rendered first by the simulator on seeds no dataset
// of ours uses (`h2rat_sim generate --seed --fresh-seed --per-case --fresh-per-case`, run as a separate program:
// the engine's tools never link the simulator), then scored as `DIR --split all`.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core/utils/logger.hpp>

#include "ablation.h"
#include "attention_metric.h"
#include "cli_support.h"
#include "dataset.h"
#include "encoder_cli.h"
#include "figure.h"
#include "h2rat/h2rat.h"
#include "h2rat/vision.h"
#include "pr_plot.h"
#include "progress.h"

namespace {

using h2rat::Status;
using h2rat::StatusCode;
using json = nlohmann::json;
using namespace h2rat_data;
using namespace h2rat_eval;

struct Options {
  std::string dir, model = "models/h2rat-jaco.safetensors", split = "test", features;
  std::string plot, reminders, figure, figure_intent;
  h2rat_cli::EncoderFlags encoder;
  int border_ring = -1, frames_per_reminder = 0;
  // Fresh frames for --reminders without DIR (seeds far from the datasets': generate uses --seed 1000).
  long long fresh_seed = 7000000;
  int fresh_per_case = 6;
  std::string fresh_dir, simulator;
  bool encode = false, json_out = false, allow_mismatch = false, ablate = false;
  std::uint32_t ablate_seed = 1;
  h2rat::Recurrent recurrent = h2rat::Recurrent::automatic;
};

int fail(const Status& s) { return h2rat_cli::report_failure("h2rat_eval", s); }

std::string tools_dir() {
  if (const char* env = std::getenv("H2RAT_TOOLS")) return env;
  return H2RAT_TOOLS_DIR;
}

// Where the features of a frame come from: the cache, or the encoder run now.
class FeatureSource {
 public:
  Status open(const Options& o, const h2rat::Model& model, const std::vector<std::string>& frames) {
    const bool explicit_encoder = o.encoder.explicit_choice();
    if (!o.features.empty()) return open_cache(o, model, o.features, frames);
    if (o.encode || explicit_encoder) {
      if (Status s = open_encoder(o, model); !s) return s;
      if (o.encode) return Status::Ok();
      const std::string tag = h2rat_cli::cache_tag(encoder_->info());
      if (open_cache(o, model, tag, frames)) encoder_.reset();
      return Status::Ok();
    }
    for (const std::string& tag : cache_tags(o.dir))  // any cache of the model's trunk that holds every frame
      if (open_cache(o, model, tag, frames)) return Status::Ok();
    return open_encoder(o, model);
  }
  Status features(const std::string& dir, const std::string& frame, float* out) {
    if (!encoder_) return cache_.read(frame, out);
    cv::Mat image;
    if (Status s = h2rat_cli::read_frame(dir + "/" + frame, image); !s) return s;
    return encoder_->encode(image, out);
  }
  std::string describe() const {
    if (!encoder_) return "cache " + cache_.info().tag + " (" + cache_.info().isa + ")";
    const h2rat::EncoderInfo& i = encoder_->info();
    return "encoder " + h2rat_cli::cache_tag(i) + " (" + i.isa + ")";
  }

 private:
  Status open_cache(const Options& o, const h2rat::Model& model, const std::string& tag,
                    const std::vector<std::string>& frames) {
    if (Status s = cache_.open(o.dir, tag); !s) return s;
    if (cache_.info().trunk_sha256 != model.trunk_sha256() && !o.allow_mismatch)
      return Status::Error(StatusCode::trunk_mismatch, "cache %s was made with trunk %.12s..., the model was "
                           "trained on %.12s...", tag.c_str(), cache_.info().trunk_sha256.c_str(),
                           model.trunk_sha256().c_str());
    for (const std::string& f : frames)
      if (!cache_.has(f))
        return Status::Error(StatusCode::not_found, "cache %s lacks frame %s: run h2rat_extract %s", tag.c_str(),
                             f.c_str(), o.dir.c_str());
    return Status::Ok();
  }
  Status open_encoder(const Options& o, const h2rat::Model& model) {
    if (Status s = h2rat_cli::open_encoder(o.encoder, encoder_); !s) return s;
    return h2rat::check_trunk(model, *encoder_, o.allow_mismatch);
  }

  FeatureCacheReader cache_;
  std::unique_ptr<h2rat::FrameEncoder> encoder_;
};

// One evaluation condition (border off or on): the confusion and the attention metric.
struct Condition {
  int border = 0;
  Confusion confusion;
  AttentionMetric attention;
};

json summary_json(const AttentionSummary& s) {
  return {{"attention_accuracy", s.accuracy()}, {"precision", s.precision[kTauHalf]},
          {"recall", s.recall[kTauHalf]}, {"samples", s.samples}};
}

json condition_json(const Condition& c) {
  const AttentionSummary all = c.attention.overall();
  json j = {{"border", c.border}, {"type_accuracy", c.confusion.accuracy()}, {"attention_accuracy", all.accuracy()},
            {"precision", all.precision[kTauHalf]}, {"recall", all.recall[kTauHalf]}};
  json per_type = json::object(), confusion = json::array();
  for (int t = 0; t < h2rat::kNumTypes; ++t) {
    const AttentionSummary& s = c.attention.type_summary(t);
    json row = json::array();
    for (int p = 0; p < h2rat::kNumTypes; ++p) row.push_back(c.confusion.count(t, p));
    confusion.push_back(row);
    if (s.samples == 0) continue;
    json e = summary_json(s);
    e["type_accuracy"] = c.confusion.type_accuracy(t);
    per_type[h2rat::type_name(static_cast<h2rat::AbnormalType>(t))] = e;
  }
  j["per_type"] = per_type;
  j["confusion"] = confusion;
  return j;
}

json reference_json(const AttentionMetric& m) {
  json j = summary_json(m.overall());
  json per_type = json::object();
  for (int t = 0; t < h2rat::kNumTypes; ++t)
    if (m.type_summary(t).samples > 0)
      per_type[h2rat::type_name(static_cast<h2rat::AbnormalType>(t))] = summary_json(m.type_summary(t));
  j["per_type"] = per_type;
  return j;
}

json curve_json(const AttentionMetric& m) {
  json j = json::object();
  auto one = [](const AttentionSummary& s) {
    return json{{"precision", std::vector<double>(s.precision.begin(), s.precision.end())},
                {"recall", std::vector<double>(s.recall.begin(), s.recall.end())}};
  };
  j["overall"] = one(m.overall());
  for (int t = 0; t < h2rat::kNumTypes; ++t)
    if (m.type_summary(t).samples > 0) j[h2rat::type_name(static_cast<h2rat::AbnormalType>(t))] = one(m.type_summary(t));
  return j;
}

void print_condition(const char* title, const Condition& c) {
  const AttentionSummary all = c.attention.overall();
  std::printf("%s (border ring %d): type accuracy %.4f, attention accuracy %.4f (P %.4f, R %.4f)\n", title, c.border,
              c.confusion.accuracy(), all.accuracy(), all.precision[kTauHalf], all.recall[kTauHalf]);
  std::printf("  %-24s %6s %8s %9s %7s %7s   confusion (rows truth, cols predicted)\n", "type", "n", "type acc",
              "attn acc", "P", "R");
  for (int t = 0; t < h2rat::kNumTypes; ++t) {
    const AttentionSummary& s = c.attention.type_summary(t);
    std::printf("  %-24s %6d %8.4f %9.4f %7.4f %7.4f  ", h2rat::type_name(static_cast<h2rat::AbnormalType>(t)),
                c.confusion.type_total(t), c.confusion.type_accuracy(t), s.accuracy(), s.precision[kTauHalf],
                s.recall[kTauHalf]);
    for (int p = 0; p < h2rat::kNumTypes; ++p) std::printf(" %5d", c.confusion.count(t, p));
    std::printf("\n");
  }
}

Status build_pairs(const Options& o, const std::vector<Sample>& samples, const std::vector<bool>& selected,
                   std::vector<Pair>& pairs) {
  pairs.clear();
  if (o.reminders.empty()) {
    std::vector<Pair> all;
    if (Status s = load_pairs(o.dir, samples, tools_dir(), all); !s) return s;
    for (Pair& p : all)
      if (selected[p.sample]) pairs.push_back(std::move(p));
    return Status::Ok();
  }
  std::vector<std::pair<std::string, std::string>> rows;
  if (Status s = load_reminders_by_case(o.reminders, rows); !s) return s;
  std::set<std::string> missing;
  for (const auto& [case_id, reminder] : rows) {
    int used = 0;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      if (!selected[i] || samples[i].case_id != case_id) continue;
      if (o.frames_per_reminder > 0 && used >= o.frames_per_reminder) break;
      pairs.push_back(Pair{i, "reminders-file", reminder});
      ++used;
    }
    if (used == 0) missing.insert(case_id);
  }
  if (!missing.empty())
    return Status::Error(StatusCode::invalid_argument, "%s: case %s has no frame in %s (split %s)",
                         o.reminders.c_str(), missing.begin()->c_str(), o.dir.c_str(), o.split.c_str());
  return Status::Ok();
}

// The h2rat_sim to run: --simulator, $H2RAT_SIM, beside this program (installed), its build-tree sibling, PATH.
std::string find_simulator(const Options& o) {
  namespace fs = std::filesystem;
  if (!o.simulator.empty()) return o.simulator;
  if (const char* env = std::getenv("H2RAT_SIM")) return env;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec)
    for (const fs::path& p : {self.parent_path() / "h2rat_sim", self.parent_path().parent_path() / "h2rat_sim" / "h2rat_sim"})
      if (fs::is_regular_file(p, ec)) return p.string();
  return "h2rat_sim";
}

// The simulator program as a file: a path with a slash as given, else the first match on $PATH ("" if none).
std::string resolve_program(const std::string& name) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (name.find('/') != std::string::npos) return fs::is_regular_file(name, ec) ? name : "";
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  for (std::size_t start = 0; start <= dirs.size();) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const fs::path candidate = fs::path(dirs.substr(start, end - start)) / name;
    if (end > start && fs::is_regular_file(candidate, ec)) return candidate.string();
    start = end + 1;
  }
  return "";
}

// SHA-256 of a file's bytes (the engine's own, as h2rat_extract hashes frames), "" if unreadable: the identity
// of the simulator build that rendered a fresh directory. A rebuilt simulator may render other frames for the
// same seeds (a case's moment rule changed, say), and scoring frames left by an older build would be silently
// wrong.
std::string file_fingerprint(const std::string& path) {
  std::string hex;
  return h2rat::sha256_file(path, hex) ? hex : std::string();
}

// A fresh directory made by another simulator build is emptied and re-rendered when it is our default one,
// and refused when the user named it (we do not delete what we did not make).
Status check_fresh_stamp(const std::string& dir, const std::string& fingerprint, bool default_dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(fs::path(dir) / "index.jsonl", ec) && !fs::exists(fs::path(dir) / "truth", ec)) return Status::Ok();
  std::string stamped;
  std::ifstream(fs::path(dir) / "simulator.fingerprint") >> stamped;
  if (stamped == fingerprint) return Status::Ok();
  if (!default_dir)
    return Status::Error(StatusCode::invalid_argument,
                         "--fresh-dir %s holds frames rendered by another simulator build (fingerprint '%s', this "
                         "one '%s'): give a new --fresh-dir or remove that one",
                         dir.c_str(), stamped.c_str(), fingerprint.c_str());
  std::fprintf(stderr, "h2rat_eval: %s was rendered by another simulator build; rendering it anew\n", dir.c_str());
  for (const char* name : {"frames", "truth", "features", "index.jsonl", "failures.log", "pairs.tsv", "simulator.fingerprint"})
    fs::remove_all(fs::path(dir) / name, ec);
  return Status::Ok();
}

// Renders frames of every case on seeds from `fresh_seed` into a dataset directory (kept and reused: generate
// resumes) and points `o` at it. Two seeds more than `fresh_per_case` per case, and each reminder scored on at
// most `fresh_per_case` of them: a few episodes of some cases never reach their reminder moment (generate
// logs them), and every case should still get its full count.
Status render_fresh_frames(Options& o) {
  namespace fs = std::filesystem;
  if (o.fresh_per_case < 1) return Status::Error(StatusCode::invalid_argument, "--fresh-per-case must be at least 1");
  const bool default_dir = o.fresh_dir.empty();
  if (default_dir) {
    std::error_code ec;
    fs::path tmp = fs::temp_directory_path(ec);
    if (ec) tmp = "/tmp";
    o.fresh_dir = (tmp / ("h2rat-eval-fresh-" + std::to_string(o.fresh_seed) + "x" + std::to_string(o.fresh_per_case))).string();
  }
  const std::string simulator = find_simulator(o);
  const std::string fingerprint = file_fingerprint(resolve_program(simulator));
  if (fingerprint.empty())
    std::fprintf(stderr, "h2rat_eval: warning: cannot read %s to fingerprint it; frames already in %s are reused "
                 "as they are\n", simulator.c_str(), o.fresh_dir.c_str());
  else if (Status s = check_fresh_stamp(o.fresh_dir, fingerprint, default_dir); !s)
    return s;
  const std::string cmd = shell_quote(simulator) + " generate --out " + shell_quote(o.fresh_dir) +
                          " --per-case " + std::to_string(o.fresh_per_case + 2) + " --seed " +
                          std::to_string(o.fresh_seed) + " 1>&2";
  std::fprintf(stderr, "h2rat_eval: rendering fresh frames: %s\n", cmd.c_str());
  const int rc = std::system(cmd.c_str());
  // generate exits 1 when a few samples found no reminder moment; the index then lists the others.
  std::error_code ec;
  if (rc != 0 && !fs::is_regular_file(fs::path(o.fresh_dir) / "index.jsonl", ec))
    return Status::Error(StatusCode::io_error, "the simulator could not render fresh frames (%s exited with %d); "
                         "set --simulator or $H2RAT_SIM, or give a dataset directory", cmd.c_str(), rc);
  if (!fingerprint.empty()) std::ofstream(fs::path(o.fresh_dir) / "simulator.fingerprint") << fingerprint << "\n";
  o.dir = o.fresh_dir;
  o.split = "all";
  if (o.frames_per_reminder == 0) o.frames_per_reminder = o.fresh_per_case;
  return Status::Ok();
}

int run(Options o) {
  if (o.dir.empty())
    if (Status s = render_fresh_frames(o); !s) return fail(s);
  std::shared_ptr<const h2rat::Model> model;
  h2rat::LoadOptions load_options;
  load_options.recurrent = o.recurrent;
  if (Status s = h2rat::Model::load(o.model, model, load_options); !s) return fail(s);
  // A compact W_hh is also compared with fp32, pair by pair: the same type? how far does the attention move?
  std::shared_ptr<const h2rat::Model> model32;
  if (model->recurrent() != h2rat::Recurrent::fp32) {
    h2rat::LoadOptions fp32;
    fp32.recurrent = h2rat::Recurrent::fp32;
    if (Status s = h2rat::Model::load(o.model, model32, fp32); !s) return fail(s);
  }
  std::vector<Sample> samples;
  if (Status s = load_index(o.dir, samples); !s) return fail(s);
  std::vector<bool> selected(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) selected[i] = o.split == "all" || samples[i].split == o.split;
  std::vector<Pair> pairs;
  if (Status s = build_pairs(o, samples, selected, pairs); !s) return fail(s);
  if (pairs.empty())
    return fail(Status::Error(StatusCode::invalid_argument, "%s: no reminder-frame pairs in split %s", o.dir.c_str(),
                              o.split.c_str()));
  // Group the pairs by frame: each frame is encoded (V, W_I V) once for all its reminders.
  std::map<std::string, std::vector<std::size_t>> by_frame;
  std::vector<std::string> frame_order;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    Sample& s = samples[pairs[k].sample];
    if (s.attention.empty())
      if (Status st = load_truth(o.dir, s); !st) return fail(st);
    auto [it, fresh] = by_frame.try_emplace(s.frame);
    if (fresh) frame_order.push_back(s.frame);
    it->second.push_back(k);
  }
  FeatureSource source;
  if (Status s = source.open(o, *model, frame_order); !s) return fail(s);
  LanguageAblation ablation;
  std::vector<std::string> swapped;
  if (o.ablate) swapped = shuffled_reminders(samples, pairs, o.ablate_seed);
  int unswapped = 0;  // pairs whose scene has no other case to draw a reminder from

  Condition off, on;
  off.border = 0;
  on.border = o.border_ring >= 0 ? o.border_ring : (model->default_border() > 0 ? model->default_border() : 1);
  // The headline numbers are those of the model's default border (what the engine does unless told otherwise).
  const Condition* primary_condition = model->default_border() == on.border ? &on : &off;
  AttentionMetric uniform, objects;
  bool objects_available = true;
  std::array<float, h2rat::kNumRegions> uniform_attention{}, objects_attention{};
  uniform_map(uniform_attention.data());

  h2rat::Workspace ws(model);
  h2rat::EncodedFrame frame(model);
  h2rat::Assessment a;
  std::unique_ptr<h2rat::Workspace> ws32;
  std::unique_ptr<h2rat::EncodedFrame> frame32;
  if (model32) {
    ws32 = std::make_unique<h2rat::Workspace>(model32);
    frame32 = std::make_unique<h2rat::EncodedFrame>(model32);
  }
  h2rat::Assessment a32;
  struct VsFp32 {
    int assessments = 0, same_type = 0;
    double attention_l1 = 0, attention_layer1_l1 = 0, mean_l1 = 0, probability = 0;
  } vs32;
  std::vector<float> features(h2rat::kFeatureCount);
  int skipped = 0;
  std::string first_skip;
  // --figure: per type, the first pair the model types right (else the first of that type).
  std::array<FigureRow, h2rat::kNumTypes> figure_rows{};
  std::array<int, h2rat::kNumTypes> figure_state{};  // 0 none, 1 a wrong one, 2 a right one
  // --figure-intent: the first intent frame's first pair of each of its first two samples (two candidates).
  std::vector<FigureRow> intent_rows;
  std::string intent_frame, intent_first_sample;
  h2rat_progress::Bar bar("evaluating", pairs.size(), "pairs");
  std::size_t done = 0;
  for (const std::string& f : frame_order) {
    if (Status s = source.features(o.dir, f, features.data()); !s) return fail(s);
    if (Status s = ws.encode(features.data(), features.size(), frame); !s) return fail(s);
    if (ws32)
      if (Status s = ws32->encode(features.data(), features.size(), *frame32); !s) return fail(s);
    for (std::size_t k : by_frame[f]) {
      const Sample& s = samples[pairs[k].sample];
      bool usable = true;
      for (Condition* c : {&off, &on}) {
        h2rat::AssessOptions opt;
        opt.border = c->border;
        if (Status st = ws.assess(frame, pairs[k].reminder, a, opt); !st) {
          usable = false;  // e.g. a reminder with no word at all: reported, not scored
          if (first_skip.empty()) first_skip = pairs[k].reminder + ": " + st.message();
          break;
        }
        if (ws32 && ws32->assess(*frame32, pairs[k].reminder, a32, opt)) {
          double l1 = 0, l1_first = 0;
          for (int r = 0; r < h2rat::kNumRegions; ++r) {
            l1 += std::fabs(double(a.attention[r]) - a32.attention[r]);
            l1_first += std::fabs(double(a.attention_layer1[r]) - a32.attention_layer1[r]);
          }
          for (int t = 0; t < h2rat::kNumTypes; ++t)
            vs32.probability = std::max(vs32.probability, std::fabs(double(a.probabilities[t]) - a32.probabilities[t]));
          ++vs32.assessments;
          vs32.same_type += a.type == a32.type;
          vs32.attention_l1 = std::max(vs32.attention_l1, l1);
          vs32.attention_layer1_l1 = std::max(vs32.attention_layer1_l1, l1_first);
          vs32.mean_l1 += l1;
        }
        c->confusion.add(s.type, a.type);
        c->attention.add(s.type, s.attention.data(), a.attention.data());
        if (o.ablate && c == primary_condition) ablation.add(Wording::own, s, a.type, a.attention.data());
        const int t = static_cast<int>(s.type);
        const int state = a.type == s.type ? 2 : 1;
        if (!o.figure.empty() && c == primary_condition && state > figure_state[t]) {
          figure_state[t] = state;
          FigureRow& row = figure_rows[t];
          row.frame_path = o.dir + "/" + s.frame;
          row.label = std::string(h2rat::type_name(s.type)) + " (" + s.case_id + ", " + s.id + "): answered " +
                      h2rat::type_name(a.type);
          row.reminder = pairs[k].reminder;
          std::copy(a.attention.begin(), a.attention.end(), row.robot.begin());
          std::copy(s.attention.begin(), s.attention.end(), row.human.begin());
        }
        if (!o.figure_intent.empty() && c == primary_condition && is_intent_case(s.case_id) && intent_rows.size() < 2 &&
            (intent_frame.empty() || (intent_frame == s.frame && intent_first_sample != s.id))) {
          intent_frame = s.frame;
          if (intent_first_sample.empty()) intent_first_sample = s.id;
          FigureRow row;
          row.frame_path = o.dir + "/" + s.frame;
          row.label = s.id + ": answered " + h2rat::type_name(a.type) + " (truth " + h2rat::type_name(s.type) +
                      "); truth = the candidate named";
          row.reminder = pairs[k].reminder;
          std::copy(a.attention.begin(), a.attention.end(), row.robot.begin());
          std::copy(s.attention.begin(), s.attention.end(), row.human.begin());
          intent_rows.push_back(row);
        }
      }
      if (usable && o.ablate) {
        h2rat::AssessOptions opt;
        opt.border = primary_condition->border;
        if (Status st = ws.assess(frame, kNeutralReminder, a, opt); !st) return fail(st);
        ablation.add(Wording::neutral, s, a.type, a.attention.data());
        if (swapped[k].empty()) {
          ++unswapped;
        } else if (ws.assess(frame, swapped[k], a, opt)) {
          ablation.add(Wording::shuffled, s, a.type, a.attention.data());
        } else {
          ++unswapped;  // a drawn reminder that has no word the model knows
        }
      }
      if (!usable) {
        ++skipped;
      } else {
        uniform.add(s.type, s.attention.data(), uniform_attention.data());
        std::vector<std::array<int, 4>> boxes;
        for (const Box& b : s.objects) boxes.push_back(b.box);
        if (s.has_objects && all_objects_map(boxes, objects_attention.data()))
          objects.add(s.type, s.attention.data(), objects_attention.data());
        else
          objects_available = false;
      }
      bar.update(++done);
    }
  }
  bar.finish();
  if (skipped) std::fprintf(stderr, "h2rat_eval: %d pairs not scored (first: %s)\n", skipped, first_skip.c_str());
  const Condition& primary = *primary_condition;
  json recurrent = {{"ran", h2rat::recurrent_name(model->recurrent())}, {"kernel", h2rat::reminder_kernel()},
                    {"choice", model->recurrent_choice()}};
  if (vs32.assessments) {
    recurrent["vs_fp32"] = {{"assessments", vs32.assessments}, {"same_type", vs32.same_type},
                            {"max_attention_l1", vs32.attention_l1},
                            {"max_attention_layer1_l1", vs32.attention_layer1_l1},
                            {"mean_attention_l1", vs32.mean_l1 / vs32.assessments},
                            {"max_probability_difference", vs32.probability}};
  }
  if (!o.figure.empty()) {
    std::vector<FigureRow> rows;
    for (int t = 0; t < h2rat::kNumTypes; ++t)
      if (figure_state[t]) rows.push_back(figure_rows[t]);
    if (Status s = draw_attention_figure(o.figure, rows); !s) return fail(s);
  }
  if (!o.figure_intent.empty()) {
    if (intent_rows.size() < 2)
      return fail(Status::Error(StatusCode::invalid_argument,
                                "--figure-intent: no intent frame with pairs for two candidates in split %s",
                                o.split.c_str()));
    if (Status s = draw_attention_figure(o.figure_intent, intent_rows); !s) return fail(s);
  }

  if (!o.plot.empty()) {
    static const int colors[4][3] = {{200, 90, 30}, {40, 140, 40}, {30, 30, 200}, {160, 40, 160}};
    std::vector<Curve> curves;
    for (int t = 0; t < h2rat::kNumTypes; ++t) {
      Curve c{h2rat::type_name(static_cast<h2rat::AbnormalType>(t)), primary.attention.type_summary(t), {}, false};
      for (int i = 0; i < 3; ++i) c.color_bgr[i] = colors[t][i];
      curves.push_back(c);
    }
    curves.push_back(Curve{"all types", primary.attention.overall(), {0, 0, 0}, false});
    if (objects_available) curves.push_back(Curve{"ref: all objects", objects.overall(), {150, 150, 150}, true});
    curves.push_back(Curve{"ref: uniform", uniform.overall(), {120, 120, 120}, true});
    char title[200];
    std::snprintf(title, sizeof title, "H2R-AT attention transfer, %zu pairs, split %s, border %d", pairs.size() - skipped,
                  o.split.c_str(), primary.border);
    if (Status s = draw_pr_curves(o.plot, title, curves); !s) return fail(s);
  }

  if (o.json_out) {
    json j = condition_json(primary);
    j["border_filter"] = {{"off", condition_json(off)}, {"on", condition_json(on)}};
    j["reference"] = {{"uniform", reference_json(uniform)},
                      {"all_objects", objects_available ? reference_json(objects) : json(nullptr)}};
    std::vector<double> taus;
    for (int k = 0; k < kTauSteps; ++k) taus.push_back(tau_at(k));
    j["pr_curve"] = {{"tau", taus}, {"per_type", curve_json(primary.attention)}};
    j["pairs"] = pairs.size() - skipped;
    j["skipped_pairs"] = skipped;
    j["frames"] = frame_order.size();
    j["split"] = o.split;
    j["features"] = source.describe();
    j["model"] = o.model;
    j["recurrent"] = recurrent;
    if (o.ablate) {
      j["ablation"] = ablation.to_json();
      j["ablation"]["seed"] = o.ablate_seed;
      j["ablation"]["border"] = primary.border;
      j["ablation"]["shuffled_unavailable"] = unswapped;
    }
    std::printf("%s\n", j.dump(1).c_str());
    return 0;
  }
  std::printf("h2rat_eval %s: split %s, %zu pairs on %zu frames, features from %s, model %s\n", o.dir.c_str(),
              o.split.c_str(), pairs.size() - skipped, frame_order.size(), source.describe().c_str(), o.model.c_str());
  std::printf("reminder path: %s kernel, recurrent weights %s (%s)\n", h2rat::reminder_kernel(),
              h2rat::recurrent_name(model->recurrent()), model->recurrent_choice().c_str());
  if (vs32.assessments)
    std::printf("  against fp32 on the same %d assessments (both border conditions): same type %d, attention L1 "
                "max %.3g (layer 1: %.3g), mean %.3g; probabilities max |diff| %.3g\n",
                vs32.assessments, vs32.same_type, vs32.attention_l1, vs32.attention_layer1_l1,
                vs32.mean_l1 / vs32.assessments, vs32.probability);
  print_condition("border filter off", off);
  print_condition("border filter on ", on);
  const AttentionSummary u = uniform.overall();
  std::printf("reference uniform map:     attention accuracy %.4f (P %.4f, R %.4f)\n", u.accuracy(),
              u.precision[kTauHalf], u.recall[kTauHalf]);
  if (objects_available) {
    const AttentionSummary b = objects.overall();
    std::printf("reference all-objects map: attention accuracy %.4f (P %.4f, R %.4f)\n", b.accuracy(),
                b.precision[kTauHalf], b.recall[kTauHalf]);
  } else {
    std::printf("reference all-objects map: unavailable (the truth lacks 'objects' boxes)\n");
  }
  if (o.ablate) {
    ablation.print();
    if (unswapped) std::printf("  (%d pairs had no other case's reminder to swap in)\n", unswapped);
  }
  if (!o.plot.empty()) std::printf("P-R curves: %s\n", o.plot.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
  CLI::App app{"Scores an H2R-AT model on a dataset directory (type accuracy, attention transfer, references)"};
  h2rat_cli::setup_help(
      app,
      "h2rat_sim generate --out data/sim --per-case 20 --seed 1000 && h2rat_extract data/sim   # make DIR first\n"
      "h2rat_eval data/sim --model models/h2rat-jaco.safetensors\n"
      "h2rat_eval --reminders ../shared/reference/dev-reminders.tsv   # fresh simulator frames, no DIR needed");
  Options o;
  app.add_option("DIR", o.dir, "Dataset directory (docs/dataset-format.md)");
  app.add_option("--model", o.model, "Model file (h2rat safetensors)");
  app.add_option("--split", o.split, "Which samples: test (default), train or all")
      ->check(CLI::IsMember({"test", "train", "all"}));
  app.add_option("--features", o.features, "Use this feature cache of DIR/features (e.g. onednn-bf16)");
  app.add_flag("--encode", o.encode, "Encode the frames now instead of reading a cache");
  h2rat_cli::add_encoder_flags(app, o.encoder);
  app.add_option("--border", o.border_ring, "Ring width for the 'border filter on' condition (-1: the model's "
                 "default, or 1 when that is 0); the same option as h2rat_infer's --border")->check(CLI::Range(-1, 6));
  app.add_option("--border-ring", o.border_ring, "old name of --border")->check(CLI::Range(-1, 6))->group("");
  app.add_option("--plot", o.plot, "Write the P-R curves over tau to this PNG");
  app.add_flag("--json", o.json_out, "Print the results as JSON");
  app.add_option("--figure", o.figure, "Write a picture like the paper's Figure 3 (per type: frame, robot and "
                 "human attention) to this PNG");
  app.add_option("--figure-intent", o.figure_intent, "Write the same picture for the first intent frame: one row "
                 "per reminder, for two reminders naming two different candidates of that one frame");
  app.add_option("--reminders", o.reminders, "Score every reminder of this TSV (columns case, reminder) on the "
                 "frames of its case");
  app.add_option("--frames-per-reminder", o.frames_per_reminder, "With --reminders: at most N frames per reminder "
                 "(0 = all)")->check(CLI::NonNegativeNumber);
  app.add_option("--fresh-seed", o.fresh_seed, "--reminders without DIR: first scene seed of the fresh frames")
      ->check(CLI::Range(0LL, 4000000000LL));
  app.add_option("--fresh-per-case", o.fresh_per_case, "--reminders without DIR: fresh frames per case (each reminder is scored on this many)")
      ->check(CLI::Range(1, 1000));
  app.add_option("--fresh-dir", o.fresh_dir, "--reminders without DIR: where the fresh frames go (default: a "
                 "directory in $TMPDIR named after the seed; reused while the simulator build is the same, re-rendered "
                 "after it changes; a named directory from another build is refused)");
  app.add_option("--simulator", o.simulator, "The h2rat_sim program for fresh frames (default: $H2RAT_SIM, then "
                 "beside h2rat_eval, then PATH)");
  app.add_flag("--allow-trunk-mismatch", o.allow_mismatch, "Evaluate even if the features come from another trunk");
  app.add_flag("--ablate", o.ablate, "The language ablation: also score every pair with the reminder \"stop\" and "
               "with a reminder of another case of the same scene (seeded), for all, standard and intent cases");
  app.add_option("--ablate-seed", o.ablate_seed, "Seed of the --ablate draw of another case's reminder (default 1)");
  h2rat_cli::add_recurrent_flag(app, o.recurrent);
  app.set_version_flag("--version", std::string("h2rat_eval ") + h2rat::version() +
                                        h2rat_cli::reminder_path_version(o.recurrent));
  if (const int rc = h2rat_cli::parse(app, argc, argv, "h2rat_eval"); rc >= 0) return rc;
  if (o.dir.empty() && o.reminders.empty()) {
    std::fprintf(stderr, "h2rat_eval: give a dataset directory (see --help)\n");
    return 2;
  }
  return run(o);
}
