// h2rat_infer: runs the engine on a camera frame from the command line.
//
//   h2rat_infer --image frame.png --reminder "your fingers won't close around that cup" [--json] [--overlay o.png]
//   h2rat_infer --video clip.avi --at 3.2 --reminder "..." [--frames 3]
//   h2rat_infer --batch < requests.jsonl          (one {"image": ..., "reminder": ...} per line)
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

#include "encoder_cli.h"
#include "exit_codes.h"
#include "h2rat/h2rat.h"
#include "h2rat/vision.h"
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
  std::string image, video, reminder, model, overlay, dump_features;
  h2rat_cli::EncoderFlags encoder;  // --trunk, --backend, --precision, --threads (shared with h2rat_extract)
  double at = 0;
  int frames = 1, border = -1;
  bool json = false, batch = false, allow_trunk_mismatch = false;
  bool reminder_given = false;
  h2rat::Recurrent recurrent = h2rat::Recurrent::automatic;  // --recurrent
};

void add_options(CLI::App& app, Options& o) {
  auto* image = app.add_option("--image", o.image, "The camera frame (any image OpenCV reads: PNG, JPEG, 16-bit, grey...)");
  auto* video = app.add_option("--video", o.video, "A clip (any container OpenCV reads); use with --at");
  auto* at = app.add_option("--at", o.at, "Seconds into --video: the frame shown then is assessed")->check(CLI::NonNegativeNumber);
  auto* frames = app.add_option("--frames", o.frames,
                                "With --video: assess this many consecutive frames centred on --at and report the "
                                "mean of their probabilities and attention (default 1: the frame at --at)")
                     ->check(CLI::Range(1, 15));
  auto* reminder = app.add_option("--reminder", o.reminder, "What the person said, e.g. \"your fingers won't close around that cup\"");
  auto* batch = app.add_flag("--batch", o.batch,
                             "Read JSON lines {\"image\": PATH, \"reminder\": TEXT} on stdin, write one JSON line per "
                             "input (each distinct image is encoded once)");
  auto* json = app.add_flag("--json", o.json, "Print the answer as one JSON object (schema in the README)");
  auto* overlay = app.add_option("--overlay", o.overlay, "Write the frame with the attention heat map and focus box (PNG)");
  app.add_option("--dump-features", o.dump_features,
                 "Write the frame's pool5 features to this float32 .npy, shape (14, 14, 512), region-major");
  app.add_option("--model", o.model, "The H2R-AT model (default: $H2RAT_MODEL if set, else models/h2rat-jaco.safetensors "
                                     "here, in the source tree and in the install prefix)");
  h2rat_cli::add_encoder_flags(app, o.encoder);
  app.add_option("--border", o.border, "Suppress this ring of edge regions (0 = off; default: the model's)")
      ->check(CLI::Range(0, 6));
  app.add_flag("--allow-trunk-mismatch", o.allow_trunk_mismatch,
               "Run even if the trunk is not the one the model was trained on (answers are then meaningless)");
  h2rat_cli::add_recurrent_flag(app, o.recurrent);
  app.set_version_flag("--version", std::string("h2rat_infer ") + h2rat::version() +
                                        h2rat_cli::reminder_path_version(o.recurrent) + "\n" +
                                        h2rat::trunk_capabilities());
  // Conflicts CLI11 can see; the rest are checked in validate().
  image->excludes(video);
  batch->excludes(image)->excludes(video)->excludes(reminder)->excludes(overlay);
  at->needs(video);
  video->needs(at);
  frames->needs(video);
  (void)json;
  app.footer(std::string(kExitCodeHelp) +
             "\nA reminder with no words (empty, blanks, punctuation) is a usage error (2); a long one keeps its "
             "first 32 words; any bytes are accepted (invalid UTF-8 and NUL separate words).");
}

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
  try {
    image = cv::imread(path, cv::IMREAD_UNCHANGED);
    if (image.empty()) message = "cannot read image " + path + " (missing, unreadable or not an image)";
  } catch (const cv::Exception& e) {
    message = "cannot read image " + path + ": " + e.err;
  }
  if (message.empty()) return kExitOk;
  if (error) *error = message;
  else std::fprintf(stderr, "h2rat_infer: %s\n", message.c_str());
  return kExitUnreadableInput;
}

// The model, the trunk and a workspace: everything needed to answer reminders on frames.
struct Engine {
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
  e.workspace = std::make_unique<h2rat::Workspace>(e.model);
  return kExitOk;
}

int open_encoder(const Options& o, std::unique_ptr<h2rat::FrameEncoder>& encoder) {
  const h2rat::Status s = h2rat_cli::open_encoder(o.encoder, encoder);
  return s ? kExitOk : fail("cannot open the trunk", s);
}

// Tries the reminder on an all-zero frame (the head only, microseconds) so a reminder with no words is
// refused before the trunk is opened and the frame encoded (seconds).
int check_reminder(Engine& e, const std::string& reminder, int border) {
  h2rat::EncodedFrame blank(e.model);
  std::fill(e.features.begin(), e.features.end(), 0.f);
  h2rat::Status s = e.workspace->encode(e.features.data(), e.features.size(), blank);
  h2rat::Assessment a;
  h2rat::AssessOptions ao;
  ao.border = border;
  if (s) s = e.workspace->assess(blank, reminder, a, ao);
  if (s) return kExitOk;
  std::fprintf(stderr, "h2rat_infer: %s\n", s.message());
  return exit_code_for(s);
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

// Warnings a person should see even with --json (on stderr, so stdout stays machine-readable).
void warn_about_reminder(const h2rat::Assessment& a) {
  if (a.truncated)
    std::fprintf(stderr, "h2rat_infer: warning: the reminder was cut to its first %d words\n", a.token_count);
  if (a.token_count > 0 && a.unknown_count == a.token_count)
    std::fprintf(stderr, "h2rat_infer: warning: no word of the reminder is in the model's vocabulary; the answer "
                         "rests on the frame alone\n");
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
  std::vector<int> order(h2rat::kNumRegions);
  for (int r = 0; r < h2rat::kNumRegions; ++r) order[r] = r;
  std::partial_sort(order.begin(), order.begin() + h2rat::kMaxFocus, order.end(),
                    [&](int a, int b) { return m.attention[a] > m.attention[b] || (m.attention[a] == m.attention[b] && a < b); });
  m.focus_count = h2rat::kMaxFocus;
  for (int i = 0; i < h2rat::kMaxFocus; ++i) {
    const int r = order[i], row = r / h2rat::kGridSize, col = r % h2rat::kGridSize;
    m.focus[i].row = row;
    m.focus[i].col = col;
    m.focus[i].weight = m.attention[r];
    m.focus[i].box = {col * h2rat::kRegionPixels, row * h2rat::kRegionPixels, (col + 1) * h2rat::kRegionPixels,
                      (row + 1) * h2rat::kRegionPixels};
  }
  return m;
}

int write_overlay(const Options& o, const Engine& e, const cv::Mat& image, const h2rat::Assessment& a) {
  char caption[200];
  std::snprintf(caption, sizeof(caption), "%s %.2f  \"%.60s\"", h2rat::type_name(a.type),
                a.probabilities[static_cast<int>(a.type)], o.reminder.c_str());
  (void)e;
  bool ok = false;
  try {
    ok = cv::imwrite(o.overlay, render_overlay(image, a, caption));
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
  Engine e;
  if (int rc = load_model(o, e); rc != kExitOk) return rc;
  if (int rc = check_reminder(e, o.reminder, o.border); rc != kExitOk) return rc;
  if (int rc = open_trunk(o, e); rc != kExitOk) return rc;
  if (!o.dump_features.empty())
    if (int rc = dump_features(o, images[centre], *e.encoder); rc != kExitOk) return rc;

  h2rat::EncodedFrame frame(e.model);
  std::vector<h2rat::Assessment> all(images.size());
  Timings t;
  for (std::size_t i = 0; i < images.size(); ++i) {
    double encode_ms = 0, assess_ms = 0;
    if (h2rat::Status s = encode_frame(e, images[i], frame, encode_ms); !s) return fail("cannot encode the frame", s);
    if (h2rat::Status s = assess(e, frame, o.reminder, o.border, all[i], assess_ms); !s) {
      std::fprintf(stderr, "h2rat_infer: %s\n", s.message());
      return exit_code_for(s);
    }
    t.encode_ms += encode_ms / images.size();  // per frame
    t.assess_ms += assess_ms / images.size();
  }
  const h2rat::Assessment a = images.size() == 1 ? all[0] : mean_assessment(all, centre);
  warn_about_reminder(a);
  const cv::Mat& shown = images[centre];
  if (o.json) std::printf("%s\n", dump_line(assessment_json(*e.model, a, t, e.encoder->info())).c_str());
  else std::printf("%s", assessment_text(*e.model, a, t, e.encoder->info(), shown.cols, shown.rows).c_str());
  if (!o.overlay.empty()) {
    if (int rc = write_overlay(o, e, shown, a); rc != kExitOk) return rc;
    if (!o.json) std::printf("overlay: %s\n", o.overlay.c_str());
  }
  return kExitOk;
}

// Encoded frames by path, so a batch encodes each distinct frame once. Bounded (the oldest is dropped) so a
// long stream of distinct frames does not grow without end.
class FrameCache {
 public:
  static constexpr std::size_t kCapacity = 64;
  const h2rat::EncodedFrame* find(const std::string& path) const {
    auto it = index_.find(path);
    return it == index_.end() ? nullptr : &it->second->second;
  }
  h2rat::EncodedFrame& insert(const std::string& path, h2rat::EncodedFrame frame) {
    if (entries_.size() == kCapacity) {
      index_.erase(entries_.front().first);
      entries_.pop_front();
    }
    entries_.emplace_back(path, std::move(frame));
    index_[path] = std::prev(entries_.end());
    return entries_.back().second;
  }

 private:
  std::list<std::pair<std::string, h2rat::EncodedFrame>> entries_;
  std::map<std::string, std::list<std::pair<std::string, h2rat::EncodedFrame>>::iterator> index_;
};

nlohmann::json error_json(int line, int code, const std::string& message) {
  return {{"line", line}, {"error", message}, {"exit_code", code}};
}

// One request line -> one answer line (or an error line); returns the line's exit code.
int run_batch_line(Engine& e, FrameCache& cache, const Options& o, const std::string& text, int line) {
  auto emit = [](const nlohmann::json& j) { std::printf("%s\n", dump_line(j).c_str()); std::fflush(stdout); };
  nlohmann::json req;
  try {
    req = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& ex) {
    emit(error_json(line, kExitUsage, std::string("not a JSON object: ") + ex.what()));
    return kExitUsage;
  }
  if (!req.is_object() || !req.contains("image") || !req["image"].is_string() || !req.contains("reminder") ||
      !req["reminder"].is_string()) {
    emit(error_json(line, kExitUsage, "expected {\"image\": PATH, \"reminder\": TEXT}"));
    return kExitUsage;
  }
  const std::string path = req["image"], reminder = req["reminder"];
  Timings t;
  const h2rat::EncodedFrame* frame = cache.find(path);
  if (!frame) {
    cv::Mat image;
    std::string error;
    if (read_image(path, image, &error) != kExitOk) {
      emit(error_json(line, kExitUnreadableInput, error));
      return kExitUnreadableInput;
    }
    h2rat::EncodedFrame encoded(e.model);
    if (h2rat::Status s = encode_frame(e, image, encoded, t.encode_ms); !s) {
      emit(error_json(line, exit_code_for(s), s.message()));
      return exit_code_for(s);
    }
    frame = &cache.insert(path, std::move(encoded));
  }
  h2rat::Assessment a;
  if (h2rat::Status s = assess(e, *frame, reminder, o.border, a, t.assess_ms); !s) {
    emit(error_json(line, exit_code_for(s), s.message()));
    return exit_code_for(s);
  }
  nlohmann::json j = assessment_json(*e.model, a, t, e.encoder->info());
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

int run(Options& o) {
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
  CLI::App app{"h2rat_infer: human-to-robot attention transfer on a camera frame"};
  h2rat_infer::Options options;
  h2rat_infer::add_options(app, options);
  // Our messages say what failed; OpenCV's own warnings (imread's "can't open/read file") only repeat them.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 returns 0 for --help/--version and its own non-zero codes otherwise; ours is 2 for usage.
    const int rc = app.exit(e);
    return rc == 0 ? h2rat_infer::kExitOk : h2rat_infer::kExitUsage;
  }
  options.reminder_given = app.count("--reminder") > 0;
  try {
    return h2rat_infer::run(options);
  } catch (const std::exception& e) {  // allocation failure and the like: say so rather than abort
    std::fprintf(stderr, "h2rat_infer: internal error: %s\n", e.what());
    return h2rat_infer::kExitFailure;
  }
}
