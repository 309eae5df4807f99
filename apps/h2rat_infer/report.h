// Turning an Assessment into what h2rat_infer prints: one JSON object (--json, --batch) or a short text.
// Reusable by anything that answers like h2rat_infer (the same schema everywhere): give it the Assessment and
// an AnswerContext.
//
// One box convention: every box printed or drawn is in the input frame's pixels (h2rat::region_box); the JSON
// also carries the 448x448 ones under "box_448".
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "h2rat/h2rat.h"
#include "h2rat/labels.h"
#include "h2rat/vision.h"

namespace h2rat_infer {

struct Timings {
  double encode_ms = 0;  // trunk + the head's frame half (V, W_I V); 0 when the frame came from the cache
  double assess_ms = 0;  // the reminder path only
};

inline std::array<std::int16_t, h2rat::kNumRegions> no_labels() {
  std::array<std::int16_t, h2rat::kNumRegions> l;
  l.fill(-1);
  return l;
}

// What an answer says besides the Assessment itself.
struct AnswerContext {
  std::string model_path;    // the model file that answered
  std::string model_sha256;  // its SHA-256 (h2rat::Model::sha256)
  h2rat::EncoderInfo encoder;
  Timings timings;
  int frame_width = h2rat::kFrameSize, frame_height = h2rat::kFrameSize;  // the input frame's size
  std::vector<std::string> warnings;  // also printed on stderr
  // Entity labels, when the request gave some (--labels, "labels" in a batch line): without them the JSON's
  // "labels" and "attended_share" are null.
  bool labelled = false;
  std::string labels_source;
  h2rat::LabelReport label_report;
  std::array<std::int16_t, h2rat::kNumRegions> region_entity = no_labels();
};

// The context of an answer on a frame of width x height by the model loaded from model_path; the caller adds
// the warnings (frame_warnings, reminder_warnings) and the labels.
AnswerContext answer_context(const std::string& model_path, const h2rat::Model& model,
                             const h2rat::EncoderInfo& encoder, const Timings& timings, int width, int height);

// {"type", "probabilities", "attention"[196], "attention_layer1"[196], "frame_size": {"width", "height"},
//  "focus": [{"row", "col", "weight", "box" (input frame px), "box_448"}], "correction", "correction_probability",
//  "correction_text", "attended_entity", "attended_share", "labels", "tokens", "unknown_words", "dropped_bytes",
//  "warnings",
//  "model": {"path", "sha256"}, "timing_ms", "backend", "precision", "isa"} (the README's schema).
nlohmann::json assessment_json(const h2rat::Model& model, const h2rat::Assessment& a, const AnswerContext& c);

// Serialises without throwing on odd bytes (tokens come from arbitrary input): invalid UTF-8 is replaced.
std::string dump_line(const nlohmann::json& j);

// The human-readable answer (the warnings are not in it: h2rat_infer prints them on stderr).
std::string assessment_text(const h2rat::Model& model, const h2rat::Assessment& a, const AnswerContext& c);

// The correction's name, or "" when the assessment has none.
std::string correction_name(const h2rat::Model& model, const h2rat::Assessment& a);
// What a correction of the shipped catalogue asks the robot to do ("pick the water cup, not the empty cup or
// the bottle"); "" for a name the catalogue does not have.
std::string correction_description(const std::string& name);
// The attended entity's name ("" for none) and its share of the layer-2 attention over the regions it labels.
std::string attended_entity_name(const h2rat::Model& model, const h2rat::Assessment& a);
double attended_share(const h2rat::Assessment& a, const AnswerContext& c);

// The focus region's box in the input frame's pixels {x0, y0, x1, y1}, x1 and y1 exclusive.
std::array<int, 4> frame_box(const h2rat::FocusRegion& f, const AnswerContext& c);

// Warnings about the reminder: cut to 32 words, words the model does not know (named), none known at all.
std::vector<std::string> reminder_warnings(const h2rat::Assessment& a);

}  // namespace h2rat_infer
