// Turning an Assessment into what h2rat_infer prints: one JSON object (--json, --batch) or a short text.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "h2rat/h2rat.h"
#include "h2rat/vision.h"

namespace h2rat_infer {

struct Timings {
  double encode_ms = 0;  // trunk + the head's frame half (V, W_I V); 0 when the frame came from the cache
  double assess_ms = 0;  // the reminder path only
};

// {"type", "probabilities", "attention"[196], "attention_layer1"[196], "focus"[...], "correction", "tokens",
//  "unknown_words", "timing_ms", "backend", "precision", "isa"} (the schema of the README).
nlohmann::json assessment_json(const h2rat::Model& model, const h2rat::Assessment& a, const Timings& t,
                               const h2rat::EncoderInfo& encoder);

// Serialises without throwing on odd bytes (tokens come from arbitrary input): invalid UTF-8 is replaced.
std::string dump_line(const nlohmann::json& j);

// The human-readable answer; frame_width/height scale the focus box back to the original frame.
std::string assessment_text(const h2rat::Model& model, const h2rat::Assessment& a, const Timings& t,
                            const h2rat::EncoderInfo& encoder, int frame_width, int frame_height);

// The correction's name, or "" when the assessment has none.
std::string correction_name(const h2rat::Model& model, const h2rat::Assessment& a);

}  // namespace h2rat_infer
