#include "report.h"

#include <cstdio>
#include <map>

namespace h2rat_infer {

using nlohmann::json;

namespace {

std::string format(const char* fmt, double a, double b = 0, double c = 0, double d = 0) {
  char buf[200];
  std::snprintf(buf, sizeof(buf), fmt, a, b, c, d);
  return buf;
}

json box_json(const std::array<int, 4>& b) { return json::array({b[0], b[1], b[2], b[3]}); }

int entity_regions(const h2rat::Assessment& a, const AnswerContext& c) {
  int n = 0;
  for (int r = 0; r < h2rat::kNumRegions; ++r) n += c.region_entity[r] == a.attended_entity ? 1 : 0;
  return n;
}

}  // namespace

AnswerContext answer_context(const std::string& model_path, const h2rat::Model& model,
                             const h2rat::EncoderInfo& encoder, const Timings& timings, int width, int height) {
  AnswerContext c;
  c.model_path = model_path;
  c.model_sha256 = model.sha256();
  c.encoder = encoder;
  c.timings = timings;
  c.frame_width = width;
  c.frame_height = height;
  return c;
}

std::string correction_name(const h2rat::Model& model, const h2rat::Assessment& a) {
  const auto& names = model.corrections();
  if (a.correction < 0 || a.correction >= static_cast<int>(names.size())) return "";
  return names[a.correction];
}

std::string correction_description(const std::string& name) {
  // The simulator's catalogue (src/sim/avoid/corrections.cpp), in words for the person reading the answer.
  static const std::map<std::string, std::string> text = {
      {"lift_instead_of_push", "grasp it from above and lift it, not sweep it from the side"},
      {"keep_cup_upright", "level the hand that holds the cup, then carry on"},
      {"keep_fingers_closed", "pick the object up again and hold it until over the destination"},
      {"regrasp_hand_rotated", "turn the hand round the object and grasp it again from above"},
      {"raise_elbow", "back to an elbow-up posture, wrist and forearm well above the table"},
      {"switch_to_water_cup", "the water cup, not the empty cup or the bottle"},
      {"switch_to_defective_gear", "the defective gear, not a good gear or an empty stretch of belt"},
      {"redirect_to_task_target", "take it to the task's place (the person, the red bin), or go for the task's object"},
      {"place_within_reach", "put the cup down inside the person's reach"},
      {"place_right_of_plate", "put the cup down to the right of the plate"},
      {"move_to_red_bin", "the defective gear goes into the red reject bin"},
  };
  const auto it = text.find(name);
  return it == text.end() ? "" : it->second;
}

std::string attended_entity_name(const h2rat::Model& model, const h2rat::Assessment& a) {
  if (a.attended_entity < 0 || a.attended_entity >= static_cast<int>(model.entities().size())) return "";
  return model.entities()[a.attended_entity];
}

double attended_share(const h2rat::Assessment& a, const AnswerContext& c) {
  if (a.attended_entity < 0) return 0;
  double mass = 0, total = 0;
  for (int r = 0; r < h2rat::kNumRegions; ++r) {
    total += a.attention[r];
    if (c.region_entity[r] == a.attended_entity) mass += a.attention[r];
  }
  return total > 0 ? mass / total : 0;
}

std::array<int, 4> frame_box(const h2rat::FocusRegion& f, const AnswerContext& c) {
  return h2rat::region_box(f.row, f.col, c.frame_width, c.frame_height);
}

std::vector<std::string> reminder_warnings(const h2rat::Assessment& a) {
  std::vector<std::string> w;
  if (a.truncated) w.push_back(format("the reminder was cut to its first %.0f words", a.token_count));
  if (a.dropped_bytes > 0)
    w.push_back("the reminder has " + std::to_string(a.dropped_bytes) +
                (a.dropped_bytes == 1 ? " byte that is" : " bytes that are") +
                " not valid UTF-8 (read as spaces between words)");
  if (a.token_count > 0 && a.unknown_count == a.token_count) {
    w.push_back("no word of the reminder is in the model's vocabulary; the answer rests on the frame alone");
  } else if (a.unknown_count > 0) {
    std::string words;
    for (int i = 0; i < a.token_count; ++i)
      if (a.tokens[i].unknown) words += (words.empty() ? "'" : ", '") + std::string(a.tokens[i].text) + "'";
    w.push_back("the model does not know " + std::string(a.unknown_count == 1 ? "the word " : "the words ") + words +
                " (read as <unk>: the answer does not use " + (a.unknown_count == 1 ? "it" : "them") + ")");
  }
  return w;
}

json assessment_json(const h2rat::Model& model, const h2rat::Assessment& a, const AnswerContext& c) {
  json j;
  j["type"] = h2rat::type_name(a.type);
  json probs = json::object();
  for (int i = 0; i < h2rat::kNumTypes; ++i)
    probs[h2rat::type_name(static_cast<h2rat::AbnormalType>(i))] = a.probabilities[i];
  j["probabilities"] = probs;
  j["attention"] = std::vector<float>(a.attention.begin(), a.attention.end());
  j["attention_layer1"] = std::vector<float>(a.attention_layer1.begin(), a.attention_layer1.end());
  j["frame_size"] = {{"width", c.frame_width}, {"height", c.frame_height}};
  json focus = json::array();
  for (int i = 0; i < a.focus_count; ++i) {
    const h2rat::FocusRegion& f = a.focus[i];
    focus.push_back({{"row", f.row}, {"col", f.col}, {"weight", f.weight}, {"box", box_json(frame_box(f, c))},
                     {"box_448", box_json(f.box)}});
  }
  j["focus"] = focus;
  const std::string correction = correction_name(model, a);
  j["correction"] = correction.empty() ? json(nullptr) : json(correction);
  j["correction_probability"] = correction.empty() ? json(nullptr) : json(a.correction_probability);
  const std::string text = correction_description(correction);
  j["correction_text"] = text.empty() ? json(nullptr) : json(text);
  const std::string entity = attended_entity_name(model, a);
  j["attended_entity"] = entity.empty() ? json(nullptr) : json(entity);
  j["attended_share"] = entity.empty() || !c.labelled ? json(nullptr) : json(attended_share(a, c));
  if (c.labelled) {
    j["labels"] = {{"source", c.labels_source},
                   {"labelled_regions", c.label_report.labelled_regions},
                   {"unknown_names", c.label_report.unknown_names}};
  } else {
    j["labels"] = nullptr;
  }
  json tokens = json::array(), unknown = json::array();
  for (int i = 0; i < a.token_count; ++i) {
    tokens.push_back(a.tokens[i].text);
    if (a.tokens[i].unknown) unknown.push_back(a.tokens[i].text);
  }
  j["tokens"] = tokens;
  j["unknown_words"] = unknown;
  j["dropped_bytes"] = a.dropped_bytes;
  j["warnings"] = c.warnings;
  j["model"] = {{"path", c.model_path}, {"sha256", c.model_sha256}};
  j["timing_ms"] = {{"encode", c.timings.encode_ms}, {"assess", c.timings.assess_ms}};
  j["backend"] = h2rat::backend_name(c.encoder.backend);
  j["precision"] = h2rat::precision_name(c.encoder.precision);
  j["algorithm"] = h2rat::algorithm_name(c.encoder.algorithm);
  j["recurrent"] = h2rat::recurrent_name(model.recurrent());  // the form of W_hh that ran (never "auto")
  j["reminder_kernel"] = h2rat::reminder_kernel();
  j["isa"] = c.encoder.isa;
  return j;
}

std::string dump_line(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

std::string assessment_text(const h2rat::Model& model, const h2rat::Assessment& a, const AnswerContext& c) {
  std::string s = std::string(h2rat::type_name(a.type)) +
                  format(" (p = %.2f)", a.probabilities[static_cast<int>(a.type)]) + "   [";
  for (int i = 0; i < h2rat::kNumTypes; ++i) {
    if (i) s += ", ";
    s += std::string(h2rat::type_name(static_cast<h2rat::AbnormalType>(i))) + format(" %.2f", a.probabilities[i]);
  }
  s += "]\n";
  if (a.focus_count > 0) {
    const h2rat::FocusRegion& f = a.focus[0];
    const std::array<int, 4> b = frame_box(f, c);
    s += format("attention: region row %.0f col %.0f (weight %.2f)", f.row, f.col, f.weight);
    s += format(", box x %.0f..%.0f y %.0f..%.0f", b[0], b[2], b[1], b[3]);
    s += format(" px of the %.0fx%.0f frame\n", c.frame_width, c.frame_height);
    s += "           next:";
    for (int i = 1; i < a.focus_count; ++i)
      s += format(" (%.0f,%.0f) %.2f", a.focus[i].row, a.focus[i].col, a.focus[i].weight);
    s += a.border > 0 ? format("   [row, col of the 14x14 grid; border ring of %.0f suppressed]\n", a.border)
                      : std::string("   [row, col of the 14x14 grid; no border filter]\n");
  }
  const std::string correction = correction_name(model, a);
  if (!correction.empty()) {
    const std::string text = correction_description(correction), entity = attended_entity_name(model, a);
    s += "correction: " + correction + format(" (p = %.2f)", a.correction_probability);
    if (!text.empty()) s += ": " + text;
    s += "\n";
    if (!entity.empty() && c.labelled)
      s += "            about the " + entity +
           format(" (the attended thing: %.0f %% of the attention, on its %.0f labelled regions)\n",
                  100 * attended_share(a, c), entity_regions(a, c));
    else if (!entity.empty())
      s += "            about the " + entity + " (the attended thing)\n";
  } else if (model.corrections().empty()) {
    s += "correction: none (the model has no correction table)\n";
  } else if (!c.labelled) {
    s += "correction: none (no entity labels: give --labels FILE to name the attended thing)\n";
  } else {
    s += "correction: none (no region of the frame carries a label the model knows)\n";
  }
  s += "tokens:";
  for (int i = 0; i < a.token_count; ++i) s += std::string(" ") + a.tokens[i].text + (a.tokens[i].unknown ? "?" : "");
  if (a.unknown_count > 0) s += format("   (%.0f unknown, marked ?)", a.unknown_count);
  if (a.truncated) s += format("   (reminder cut to its first %.0f words)", a.token_count);
  s += "\n";
  s += "model: " + c.model_path + " (SHA-256 " + c.model_sha256.substr(0, 12) + ")\n";
  s += format("timing: encode %.1f ms, assess %.3f ms", c.timings.encode_ms, c.timings.assess_ms) + " (" +
       h2rat::backend_name(c.encoder.backend) + " " + h2rat::precision_name(c.encoder.precision) + " " +
       h2rat::algorithm_name(c.encoder.algorithm) + ", " + c.encoder.isa + ")\n";
  return s;
}

}  // namespace h2rat_infer
