// h2rat_infer: runs the engine on a camera frame from the command line.
//
//   h2rat_infer --image frame.png --reminder "your fingers won't close around that cup" [--json] [--overlay o.png]
//                 [--labels labels.json]          (entity labels: the answer then names a correction)
//   h2rat_infer --video clip.avi --at 3.2 --reminder "..." [--frames 3]
//   h2rat_infer --batch < requests.jsonl          (one {"image": ..., "reminder": ..., "labels": ...} per line)
//   h2rat_infer --image frame.png --dump-features features.npy     (no model needed)
//
// The model defaults to models/h2rat-jaco.safetensors (model_search.h), the trunk to the one
// third_party_weights/get-vgg16-trunk.sh exported. Exit codes: exit_codes.h (also in --help and the README).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <list>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli_support.h"
#include "commit.h"
#include "encoder_cli.h"
#include "exit_codes.h"
#include "frame_checks.h"
#include "h2rat/h2rat.h"
#include "h2rat/labels.h"
#include "h2rat/vision.h"
#include "labels_input.h"
#include "model_search.h"
#include "npy.h"
#include "overlay.h"
#include "report.h"
#include "video.h"

namespace h2rat_infer {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

struct Options {
  std::string image, video, reminder, model, overlay, dump_features, labels;
  h2rat_cli::EncoderFlags encoder;  // --trunk, --backend, --precision, --threads (shared with h2rat_extract)
  double at = 0;
  int frames = 1, border = -1;
  bool json = false, batch = false, allow_trunk_mismatch = false, version = false;
  bool reminder_given = false;
  h2rat::Recurrent recurrent = h2rat::Recurrent::automatic;  // --recurrent
};

constexpr const char* kExamples =
    "h2rat_infer --image out/frame.png --reminder \"your fingers won't close around that cup\" --labels out/labels.json\n"
    "h2rat_infer --image frame.png --reminder \"the cup is too far\" --json --overlay overlay.png\n"
    "h2rat_infer --video clip.mp4 --at 3.2 --reminder \"you are holding it upside down\" --frames 3\n"
    "h2rat_infer --batch < requests.jsonl   # {\"image\": \"a.png\", \"reminder\": \"...\", \"labels\": \"l.json\"} a line";

void add_options(CLI::App& app, Options& o) {
  auto* image = app.add_option("--image", o.image, "The camera frame (any image OpenCV reads: PNG, JPEG, 16-bit, grey...)");
  auto* video = app.add_option("--video", o.video, "A clip (any container OpenCV reads); use with --at");
  auto* at = app.add_option("--at", o.at, "Seconds into --video: the frame shown then is assessed")->check(CLI::NonNegativeNumber);
  auto* frames = app.add_option("--frames", o.frames,
                                "With --video: assess this many consecutive frames centred on --at and report the "
                                "mean of their probabilities and attention (1: the frame at --at)")
                     ->check(CLI::Range(1, 15));
  auto* reminder = app.add_option("--reminder", o.reminder, "What the person said, e.g. \"your fingers won't close around that cup\"");
  auto* labels = app.add_option("--labels", o.labels,
                                "Entity labels of the frame, so the answer names the attended thing and a correction: "
                                "the JSON `h2rat_sim render --labels` writes (an id image and its legend), or a JSON "
                                "list of {\"name\", \"box\": [x0, y0, x1, y1]} or {\"name\", \"polygon\": [[x, y], ...]} "
                                "in the frame's pixels (docs/dataset-format.md)");
  auto* batch = app.add_flag("--batch", o.batch,
                             "Read JSON lines {\"image\": PATH, \"reminder\": TEXT[, \"labels\": FILE or [...]]} on "
                             "stdin, write one JSON line per input (each distinct image is encoded once)");
  auto* json = app.add_flag("--json", o.json, "Print the answer as one JSON object (schema in the README)");
  auto* overlay = app.add_option("--overlay", o.overlay,
                                 "Write the frame with the attention, the focus boxes and a legend in a margin below "
                                 "it (PNG; the frame's pixels keep their coordinates)");
  app.add_option("--dump-features", o.dump_features,
                 "Write the frame's pool5 features to this float32 .npy, shape (14, 14, 512), region-major");
  app.add_option("--model", o.model, "The H2R-AT model (default: $H2RAT_MODEL if set, else models/h2rat-jaco.safetensors "
                                     "here, in the source tree and in the install prefix)");
  h2rat_cli::add_encoder_flags(app, o.encoder);
  app.add_option("--border", o.border, "Suppress this ring of edge regions (0 = off; -1 = the model's)")
      ->check(CLI::Range(-1, 6));
  app.add_flag("--allow-trunk-mismatch", o.allow_trunk_mismatch,
               "Run even if the trunk is not the one the model was trained on (answers are then meaningless)");
  h2rat_cli::add_recurrent_flag(app, o.recurrent);
  app.add_flag("--version", o.version,
               "Print the version, commit, backends and CPU instruction set of this build, and the model and trunk "
               "it would load");
  // Conflicts CLI11 can see; the rest are checked in validate().
  image->excludes(video);
  batch->excludes(image)->excludes(video)->excludes(reminder)->excludes(overlay)->excludes(labels);
  at->needs(video);
  video->needs(at);
  frames->needs(video);
  (void)json;
}

const std::string kFooter = std::string(kExitCodeHelp) +
                            "\nA reminder with no words (empty, blanks, punctuation) is a usage error (2); a long one "
                            "keeps its first 32 words; any bytes are accepted (invalid UTF-8 and NUL separate words). "
                            "A frame far smaller than 448x448 or mostly one colour is answered with a warning.";

int usage(const std::string& message) {
  std::fprintf(stderr, "h2rat_infer: %s (see --help)\n", message.c_str());
  return kExitUsage;
}

int fail(const char* what, const h2rat::Status& s) {
  std::fprintf(stderr, "h2rat_infer: %s: %s\n", what, s.message());
  return exit_code_for(s);
}

// Reads the frame as stored (16-bit and alpha kept: the encoder's preprocessing handles them).
int read_image(const std::string& path, cv::Mat& image, std::string* error = nullptr) {
  std::string message;
  if (const std::string problem = h2rat_cli::path_problem(path); !problem.empty()) {
    message = "cannot read image " + path + ": it " + problem;
  } else {
    try {
      image = cv::imread(path, cv::IMREAD_UNCHANGED);
      if (image.empty()) message = "cannot read image " + path + " (unreadable or not an image)";
    } catch (const cv::Exception& e) {
      message = "cannot read image " + path + ": " + e.err;
    }
  }
  if (message.empty()) return kExitOk;
  if (error) *error = message;
  else std::fprintf(stderr, "h2rat_infer: %s\n", message.c_str());
  return kExitUnreadableInput;
}

// The model, the trunk and a workspace: everything needed to answer reminders on frames.
struct Engine {
  std::string model_path;
  std::shared_ptr<const h2rat::Model> model;
  std::unique_ptr<h2rat::FrameEncoder> encoder;
  std::unique_ptr<h2rat::Workspace> workspace;
  std::vector<float> features = std::vector<float>(h2rat::kFeatureCount);
};

int load_model(const Options& o, Engine& e) {
  std::string path = o.model;
  if (path.empty()) {
    std::string searched;
    path = find_default_model(searched);
    if (path.empty()) {
      std::fprintf(stderr,
                   "h2rat_infer: no model at %s; pass --model FILE or set H2RAT_MODEL "
                   "(tools/train/train.py --out models/%s makes it)\n",
                   searched.c_str(), kDefaultModelName);
      return kExitBadModel;
    }
  }
  h2rat::LoadOptions load_options;
  load_options.recurrent = o.recurrent;
  const h2rat::Status s = h2rat::Model::load(path, e.model, load_options);
  if (!s) {
    std::fprintf(stderr, "h2rat_infer: cannot load the model %s: %s\n", path.c_str(), s.message());
    return kExitBadModel;  // missing or invalid: either way the model is what is wrong
  }
  e.model_path = path;
  e.workspace = std::make_unique<h2rat::Workspace>(e.model);
  return kExitOk;
}

int open_encoder(const Options& o, std::unique_ptr<h2rat::FrameEncoder>& encoder) {
  const h2rat::Status s = h2rat_cli::open_encoder(o.encoder, encoder);
  return s ? kExitOk : fail("cannot open the trunk", s);
}

// A reminder with no words is refused before the trunk is opened and the frame encoded (seconds): the
// tokenizer says so without the network.
int check_reminder(const Engine& e, const std::string& reminder) {
  h2rat::TokenizedReminder tokens;
  e.model->tokenize(reminder, tokens);
  if (tokens.count > 0) return kExitOk;
  std::fprintf(stderr, "h2rat_infer: assess: the reminder has no words\n");
  return kExitUsage;
}

int open_trunk(const Options& o, Engine& e) {
  if (int rc = open_encoder(o, e.encoder); rc != kExitOk) return rc;
  const h2rat::Status s = h2rat::check_trunk(*e.model, *e.encoder, o.allow_trunk_mismatch);
  if (!s) {
    std::fprintf(stderr, "h2rat_infer: %s (--allow-trunk-mismatch runs anyway)\n", s.message());
    return exit_code_for(s);
  }
  return kExitOk;
}

// Trunk + the head's frame half; fills `frame` and returns the time taken.
h2rat::Status encode_frame(Engine& e, const cv::Mat& image, h2rat::EncodedFrame& frame, double& ms) {
  const auto start = Clock::now();
  h2rat::Status s = e.encoder->encode(image, e.features.data());
  if (s) s = e.workspace->encode(e.features.data(), e.features.size(), frame);
  ms = ms_since(start);
  return s;
}

h2rat::Status assess(Engine& e, const h2rat::EncodedFrame& frame, const std::string& reminder, int border,
                     h2rat::Assessment& a, double& ms) {
  h2rat::AssessOptions ao;
  ao.border = border;
  const auto start = Clock::now();
  const h2rat::Status s = e.workspace->assess(frame, reminder, a, ao);
  ms = ms_since(start);
  return s;
}

// Warnings a person should see even with --json (on stderr, so stdout stays machine-readable; also in the
// JSON's "warnings").
void print_warnings(const std::vector<std::string>& warnings) {
  for (const std::string& w : warnings) std::fprintf(stderr, "h2rat_infer: warning: %s\n", w.c_str());
}

// The context of one answer: which model, which trunk, the frame's size and what is doubtful about it.
AnswerContext context_for(const Engine& e, const cv::Mat& frame) {
  AnswerContext c = answer_context(e.model_path, *e.model, e.encoder->info(), Timings{}, frame.cols, frame.rows);
  c.warnings = frame_warnings(frame);
  return c;
}

// Labels the encoded frame (after encode, which clears them) and records what labelling found in `c`.
h2rat::Status label_frame(const Engine& e, const LabelsInput& labels, h2rat::EncodedFrame& frame, AnswerContext& c) {
  c.labelled = true;
  c.labels_source = labels.source;
  if (e.model->entities().empty()) {
    c.warnings.push_back("the model has no correction table: the labels of " + labels.source + " are not used");
    return h2rat::Status::Ok();
  }
  const h2rat::Status s = apply_labels(labels, c.frame_width, c.frame_height, frame, c.label_report);
  if (!s) return s;
  c.region_entity = frame.region_entity;
  if (!c.label_report.unknown_names.empty()) {
    std::string names;
    for (const std::string& n : c.label_report.unknown_names) names += (names.empty() ? "'" : ", '") + n + "'";
    std::string known;
    for (const std::string& n : e.model->entities()) known += (known.empty() ? "" : ", ") + n;
    c.warnings.push_back("the model's correction table does not know " + names + " (those pixels label nothing; it "
                         "knows " + known + ")");
  }
  if (c.label_report.labelled_regions == 0)
    c.warnings.push_back("no region of the frame got a label from " + labels.source + ": no correction");
  return h2rat::Status::Ok();
}

// Mean of several frames' assessments (--video --frames N): probabilities and both attention maps are
// averaged, the type and focus regions recomputed from the means; tokens and correction come from `centre`.
h2rat::Assessment mean_assessment(const std::vector<h2rat::Assessment>& all, int centre) {
  h2rat::Assessment m = all[centre];
  const float n = static_cast<float>(all.size());
  m.probabilities.fill(0.f);
  m.attention.fill(0.f);
  m.attention_layer1.fill(0.f);
  for (const h2rat::Assessment& a : all) {
    for (int i = 0; i < h2rat::kNumTypes; ++i) m.probabilities[i] += a.probabilities[i] / n;
    for (int r = 0; r < h2rat::kNumRegions; ++r) {
      m.attention[r] += a.attention[r] / n;
      m.attention_layer1[r] += a.attention_layer1[r] / n;
    }
  }
  int best = 0;
  for (int i = 1; i < h2rat::kNumTypes; ++i)
    if (m.probabilities[i] > m.probabilities[best]) best = i;
  m.type = static_cast<h2rat::AbnormalType>(best);
  m.focus_count = h2rat::focus_regions(m.attention, m.focus);
  return m;
}

int write_overlay(const Options& o, const Engine& e, const cv::Mat& image, const h2rat::Assessment& a) {
  bool ok = false;
  try {
    ok = cv::imwrite(o.overlay, render_overlay(image, a, overlay_text(*e.model, a, o.reminder)));
  } catch (const cv::Exception& ex) {
    std::fprintf(stderr, "h2rat_infer: cannot write the overlay %s: %s\n", o.overlay.c_str(), ex.err.c_str());
    return kExitFailure;
  }
  if (!ok) {
    std::fprintf(stderr, "h2rat_infer: cannot write the overlay %s (bad directory or extension?)\n", o.overlay.c_str());
    return kExitFailure;
  }
  return kExitOk;
}

int dump_features(const Options& o, const cv::Mat& image, h2rat::FrameEncoder& encoder) {
  std::vector<float> features(h2rat::kFeatureCount);
  const auto start = Clock::now();
  if (h2rat::Status s = encoder.encode(image, features.data()); !s) return fail("cannot encode the frame", s);
  const double ms = ms_since(start);
  const std::vector<int> shape{h2rat::kGridSize, h2rat::kGridSize, h2rat::kFeatureChannels};
  if (h2rat::Status s = write_npy_float32(o.dump_features, shape, features.data()); !s)
    return fail("cannot write the features", s);
  const h2rat::EncoderInfo& info = encoder.info();
  std::fprintf(stderr, "h2rat_infer: wrote %s (14x14x512 float32) in %.0f ms with %s %s (%s), trunk %.12s\n",
               o.dump_features.c_str(), ms, h2rat::backend_name(info.backend),
               h2rat::precision_name(info.precision), info.isa.c_str(), info.trunk_sha256.c_str());
  return kExitOk;
}

// --image or --video with --reminder: one answer.
int run_single(const Options& o) {
  std::vector<cv::Mat> images;
  int centre = 0;
  if (!o.video.empty()) {
    VideoFrames v;
    if (h2rat::Status s = read_video_frames(o.video, o.at, o.frames, v); !s) return fail("video", s);
    images = std::move(v.frames);
    centre = v.centre;
    std::fprintf(stderr, "h2rat_infer: %s at %.3f s = frame %d (%.3g fps); assessing frames %d..%d\n",
                 o.video.c_str(), o.at, v.first_index + v.centre, v.fps, v.first_index,
                 v.first_index + static_cast<int>(images.size()) - 1);
  } else {
    images.resize(1);
    if (int rc = read_image(o.image, images[0]); rc != kExitOk) return rc;
  }
  if (!o.reminder_given) {
    if (o.dump_features.empty()) return usage("nothing to do: give --reminder TEXT (or --dump-features OUT.npy)");
    std::unique_ptr<h2rat::FrameEncoder> encoder;  // features only: no model needed
    if (int rc = open_encoder(o, encoder); rc != kExitOk) return rc;
    return dump_features(o, images[centre], *encoder);
  }
  LabelsInput labels;
  if (!o.labels.empty())
    if (h2rat::Status s = read_labels(o.labels, labels); !s) return fail("cannot use the labels", s);
  Engine e;
  if (int rc = load_model(o, e); rc != kExitOk) return rc;
  if (int rc = check_reminder(e, o.reminder); rc != kExitOk) return rc;
  if (int rc = open_trunk(o, e); rc != kExitOk) return rc;
  if (!o.dump_features.empty())
    if (int rc = dump_features(o, images[centre], *e.encoder); rc != kExitOk) return rc;

  const cv::Mat& shown = images[centre];
  AnswerContext c = context_for(e, shown);
  h2rat::EncodedFrame frame(e.model);
  std::vector<h2rat::Assessment> all(images.size());
  for (std::size_t i = 0; i < images.size(); ++i) {
    double encode_ms = 0, assess_ms = 0;
    if (h2rat::Status s = encode_frame(e, images[i], frame, encode_ms); !s) return fail("cannot encode the frame", s);
    if (!o.labels.empty()) {
      // One label file for every frame of a --frames window: the things barely move in half a second.
      AnswerContext per_frame = c;
      if (h2rat::Status s = label_frame(e, labels, frame, per_frame); !s) return fail("cannot use the labels", s);
      if (static_cast<int>(i) == centre) c = per_frame;
    }
    if (h2rat::Status s = assess(e, frame, o.reminder, o.border, all[i], assess_ms); !s) {
      std::fprintf(stderr, "h2rat_infer: %s\n", s.message());
      return exit_code_for(s);
    }
    c.timings.encode_ms += encode_ms / images.size();  // per frame
    c.timings.assess_ms += assess_ms / images.size();
  }
  const h2rat::Assessment a = images.size() == 1 ? all[0] : mean_assessment(all, centre);
  const std::vector<std::string> reminder = reminder_warnings(a);
  c.warnings.insert(c.warnings.end(), reminder.begin(), reminder.end());
  print_warnings(c.warnings);
  if (o.json) std::printf("%s\n", dump_line(assessment_json(*e.model, a, c)).c_str());
  else std::printf("%s", assessment_text(*e.model, a, c).c_str());
  if (!o.overlay.empty()) {
    if (int rc = write_overlay(o, e, shown, a); rc != kExitOk) return rc;
    if (!o.json) std::printf("overlay: %s\n", o.overlay.c_str());
  }
  return kExitOk;
}

// An encoded frame of a batch, with what its answers need to know about the image.
struct CachedFrame {
  h2rat::EncodedFrame frame;
  int width = 0, height = 0;
  std::vector<std::string> warnings;  // frame_warnings of the image
};

// Encoded frames by path, so a batch encodes each distinct frame once. Bounded (the oldest is dropped) so a
// long stream of distinct frames does not grow without end.
class FrameCache {
 public:
  static constexpr std::size_t kCapacity = 64;
  CachedFrame* find(const std::string& path) {
    auto it = index_.find(path);
    return it == index_.end() ? nullptr : &it->second->second;
  }
  CachedFrame& insert(const std::string& path, CachedFrame frame) {
    if (entries_.size() == kCapacity) {
      index_.erase(entries_.front().first);
      entries_.pop_front();
    }
    entries_.emplace_back(path, std::move(frame));
    index_[path] = std::prev(entries_.end());
    return entries_.back().second;
  }

 private:
  std::list<std::pair<std::string, CachedFrame>> entries_;
  std::map<std::string, std::list<std::pair<std::string, CachedFrame>>::iterator> index_;
};

nlohmann::json error_json(int line, int code, const std::string& message) {
  return {{"line", line}, {"error", message}, {"exit_code", code}};
}

// One request line -> one answer line (or an error line); returns the line's exit code.
int run_batch_line(Engine& e, FrameCache& cache, const Options& o, const std::string& text, int line) {
  auto emit = [](const nlohmann::json& j) { std::printf("%s\n", dump_line(j).c_str()); std::fflush(stdout); };
  auto failed = [&](int code, const std::string& message) {
    emit(error_json(line, code, message));
    return code;
  };
  nlohmann::json req;
  try {
    req = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& ex) {
    return failed(kExitUsage, std::string("not a JSON object: ") + ex.what());
  }
  if (!req.is_object() || !req.contains("image") || !req["image"].is_string() || !req.contains("reminder") ||
      !req["reminder"].is_string())
    return failed(kExitUsage, "expected {\"image\": PATH, \"reminder\": TEXT[, \"labels\": FILE or [...]]}");
  const std::string path = req["image"], reminder = req["reminder"];
  // "labels": a file (as --labels) or the labels themselves (a list of shapes, or an id-image object).
  LabelsInput labels;
  const bool labelled = req.contains("labels") && !req["labels"].is_null();
  if (labelled) {
    const nlohmann::json& l = req["labels"];
    const h2rat::Status s = l.is_string() ? read_labels(l.get<std::string>(), labels) : parse_labels(l, "", "inline", labels);
    if (!s) return failed(exit_code_for(s), std::string("cannot use the labels: ") + s.message());
  }
  Timings t;
  CachedFrame* cached = cache.find(path);
  if (!cached) {
    cv::Mat image;
    std::string error;
    if (read_image(path, image, &error) != kExitOk) return failed(kExitUnreadableInput, error);
    CachedFrame fresh{h2rat::EncodedFrame(e.model), image.cols, image.rows, frame_warnings(image)};
    if (h2rat::Status s = encode_frame(e, image, fresh.frame, t.encode_ms); !s) return failed(exit_code_for(s), s.message());
    cached = &cache.insert(path, std::move(fresh));
  }
  AnswerContext c = answer_context(e.model_path, *e.model, e.encoder->info(), t, cached->width, cached->height);
  c.warnings = cached->warnings;
  cached->frame.region_entity.fill(-1);  // a line's labels are its own
  if (labelled)
    if (h2rat::Status s = label_frame(e, labels, cached->frame, c); !s)
      return failed(exit_code_for(s), std::string("cannot use the labels: ") + s.message());
  h2rat::Assessment a;
  if (h2rat::Status s = assess(e, cached->frame, reminder, o.border, a, c.timings.assess_ms); !s)
    return failed(exit_code_for(s), s.message());
  const std::vector<std::string> reminder_w = reminder_warnings(a);
  c.warnings.insert(c.warnings.end(), reminder_w.begin(), reminder_w.end());
  nlohmann::json j = assessment_json(*e.model, a, c);
  j["line"] = line;
  j["truncated"] = a.truncated;
  emit(j);
  return kExitOk;
}

// --batch: the engine is opened once; a failed line answers with {"line", "error", "exit_code"} and the batch
// goes on; the process exits with the first failed line's code (0 when all succeeded).
int run_batch(const Options& o) {
  Engine e;
  if (int rc = load_model(o, e); rc != kExitOk) return rc;
  if (int rc = open_trunk(o, e); rc != kExitOk) return rc;
  FrameCache cache;
  std::string text;
  int line = 0, first_failure = kExitOk;
  while (std::getline(std::cin, text)) {
    ++line;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;  // blank lines separate nothing
    const int rc = run_batch_line(e, cache, o, text, line);
    if (rc != kExitOk && first_failure == kExitOk) first_failure = rc;
  }
  return first_failure;
}

// --version: this build, and what a plain run would load (without loading the trunk's 58 MB).
int print_version(const Options& o) {
  std::printf("h2rat_infer %s (commit %s)%s\n", h2rat::version(), H2RAT_GIT_COMMIT,
              h2rat_cli::reminder_path_version(o.recurrent).c_str());
  std::printf("%s\n", h2rat::trunk_capabilities().c_str());
  std::string model = o.model, searched;
  if (model.empty()) model = find_default_model(searched);
  std::shared_ptr<const h2rat::Model> m;
  h2rat::LoadOptions load_options;
  load_options.recurrent = o.recurrent;
  if (model.empty()) {
    std::printf("model: none found (searched %s)\n", searched.c_str());
  } else if (h2rat::Status s = h2rat::Model::load(model, m, load_options); !s) {
    std::printf("model: %s cannot be loaded: %s\n", model.c_str(), s.message());
  } else {
    std::printf("model: %s (SHA-256 %.12s, trained on trunk %.12s; recurrent weights %s)\n", model.c_str(),
                m->sha256().c_str(), m->trunk_sha256().c_str(), h2rat::recurrent_name(m->recurrent()));
  }
  std::string trunk;
  if (h2rat::Status s = h2rat::find_trunk(o.encoder.trunk, trunk); !s) std::printf("trunk: %s\n", s.message());
  else std::printf("trunk: %s\n", trunk.c_str());
  return kExitOk;
}

int run(Options& o) {
  if (o.version) return print_version(o);
  if (o.batch) return run_batch(o);
  if (o.image.empty() && o.video.empty()) return usage("give --image FRAME, --video CLIP --at SECONDS, or --batch");
  if (o.reminder_given && o.reminder.find_first_not_of(" \t\r\n") == std::string::npos)
    return usage("the reminder is empty");
  if (!o.reminder_given && (o.json || !o.overlay.empty())) return usage("--json and --overlay need --reminder");
  return run_single(o);
}

}  // namespace
}  // namespace h2rat_infer

int main(int argc, char** argv) {
  CLI::App app{"h2rat_infer: what is wrong (type), where (attention) and which correction, from a robot's camera "
               "frame and a person's reminder"};
  h2rat_cli::setup_help(app, h2rat_infer::kExamples, h2rat_infer::kFooter);
  h2rat_infer::Options options;
  h2rat_infer::add_options(app, options);
  // Our messages say what failed; OpenCV's own warnings (imread's "can't open/read file") only repeat them.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
  if (const int rc = h2rat_cli::parse(app, argc, argv, "h2rat_infer"); rc >= 0) return rc;
  options.reminder_given = app.count("--reminder") > 0;
  try {
    return h2rat_infer::run(options);
  } catch (const std::exception& e) {  // allocation failure and the like: say so rather than abort
    std::fprintf(stderr, "h2rat_infer: internal error: %s\n", e.what());
    return h2rat_infer::kExitFailure;
  }
}
