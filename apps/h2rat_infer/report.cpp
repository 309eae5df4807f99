#include "report.h"

#include <cstdio>

namespace h2rat_infer {

using nlohmann::json;

std::string correction_name(const h2rat::Model& model, const h2rat::Assessment& a) {
  const auto& names = model.corrections();
  if (a.correction < 0 || a.correction >= static_cast<int>(names.size())) return "";
  return names[a.correction];
}

json assessment_json(const h2rat::Model& model, const h2rat::Assessment& a, const Timings& t,
                     const h2rat::EncoderInfo& encoder) {
  json j;
  j["type"] = h2rat::type_name(a.type);
  json probs = json::object();
  for (int i = 0; i < h2rat::kNumTypes; ++i)
    probs[h2rat::type_name(static_cast<h2rat::AbnormalType>(i))] = a.probabilities[i];
  j["probabilities"] = probs;
  j["attention"] = std::vector<float>(a.attention.begin(), a.attention.end());
  j["attention_layer1"] = std::vector<float>(a.attention_layer1.begin(), a.attention_layer1.end());
  json focus = json::array();
  for (int i = 0; i < a.focus_count; ++i) {
    const h2rat::FocusRegion& f = a.focus[i];
    focus.push_back({{"row", f.row}, {"col", f.col}, {"weight", f.weight},
                     {"box", {f.box[0], f.box[1], f.box[2], f.box[3]}}});
  }
  j["focus"] = focus;
  const std::string correction = correction_name(model, a);
  j["correction"] = correction.empty() ? json(nullptr) : json(correction);
  json tokens = json::array(), unknown = json::array();
  for (int i = 0; i < a.token_count; ++i) {
    tokens.push_back(a.tokens[i].text);
    if (a.tokens[i].unknown) unknown.push_back(a.tokens[i].text);
  }
  j["tokens"] = tokens;
  j["unknown_words"] = unknown;
  j["timing_ms"] = {{"encode", t.encode_ms}, {"assess", t.assess_ms}};
  j["backend"] = h2rat::backend_name(encoder.backend);
  j["precision"] = h2rat::precision_name(encoder.precision);
  j["algorithm"] = h2rat::algorithm_name(encoder.algorithm);
  j["recurrent"] = h2rat::recurrent_name(model.recurrent());  // the form of W_hh that ran (never "auto")
  j["reminder_kernel"] = h2rat::reminder_kernel();
  j["isa"] = encoder.isa;
  return j;
}

std::string dump_line(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

namespace {
std::string format(const char* fmt, double a, double b = 0, double c = 0, double d = 0) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), fmt, a, b, c, d);
  return buf;
}
}  // namespace

std::string assessment_text(const h2rat::Model& model, const h2rat::Assessment& a, const Timings& t,
                            const h2rat::EncoderInfo& encoder, int frame_width, int frame_height) {
  std::string s = std::string(h2rat::type_name(a.type)) +
                  format(" (p = %.2f)", a.probabilities[static_cast<int>(a.type)]) + "   [";
  for (int i = 0; i < h2rat::kNumTypes; ++i) {
    if (i) s += ", ";
    s += std::string(h2rat::type_name(static_cast<h2rat::AbnormalType>(i))) + format(" %.2f", a.probabilities[i]);
  }
  s += "]\n";
  if (a.focus_count > 0) {
    const h2rat::FocusRegion& f = a.focus[0];
    const double sx = frame_width / double(h2rat::kFrameSize), sy = frame_height / double(h2rat::kFrameSize);
    s += format("attention: region row %.0f col %.0f (weight %.2f)", f.row, f.col, f.weight);
    s += format(", box x %.0f..%.0f y %.0f..%.0f", f.box[0] * sx, f.box[2] * sx, f.box[1] * sy, f.box[3] * sy);
    s += format(" px of the %.0fx%.0f frame\n", frame_width, frame_height);
    s += "           next:";
    for (int i = 1; i < a.focus_count; ++i)
      s += format(" (%.0f,%.0f) %.2f", a.focus[i].row, a.focus[i].col, a.focus[i].weight);
    s += format("   [row, col of the 14x14 grid; border ring %.0f off]\n", a.border);
  }
  const std::string correction = correction_name(model, a);
  if (!correction.empty()) {
    s += "correction: " + correction + format(" (p = %.2f", a.correction_probability);
    if (a.attended_entity >= 0 && a.attended_entity < static_cast<int>(model.entities().size()))
      s += ", attended thing: " + model.entities()[a.attended_entity];
    s += ")\n";
  } else if (model.corrections().empty()) {
    s += "correction: none (the model has no correction table)\n";
  } else {
    s += "correction: none (the frame has no entity labels to name the attended thing)\n";
  }
  s += "tokens:";
  for (int i = 0; i < a.token_count; ++i) s += std::string(" ") + a.tokens[i].text + (a.tokens[i].unknown ? "?" : "");
  if (a.unknown_count > 0) s += format("   (%.0f unknown, marked ?)", a.unknown_count);
  if (a.truncated) s += format("   (reminder cut to its first %.0f words)", a.token_count);
  s += "\n";
  s += format("timing: encode %.1f ms, assess %.3f ms", t.encode_ms, t.assess_ms) + " (" +
       h2rat::backend_name(encoder.backend) + " " + h2rat::precision_name(encoder.precision) + " " +
       h2rat::algorithm_name(encoder.algorithm) + ", " + encoder.isa + ")\n";
  return s;
}

}  // namespace h2rat_infer
