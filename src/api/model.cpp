// Model: loads and validates an h2rat safetensors file (docs/model-format.md) into immutable weights.
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <set>

#include <nlohmann/json.hpp>

#include "api/model_impl.h"
#include "io/safetensors.h"
#include "text/tokenizer.h"
#include "io/sha256.h"

namespace h2rat {
namespace {

using json = nlohmann::json;
using RowMajorMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

constexpr const char* kPrefix = "h2rat.";
constexpr int kMaxDim = 4096;               // d, k, E: keeps every tiled product on the stack (network.cpp)
constexpr int kMaxVocabulary = 1 << 20;
constexpr double kMaxInputTableBytes = 1024.0 * 1024.0 * 1024.0;  // 32 d V bytes
constexpr double kCorrectionRowTolerance = 1e-3;
// Trained heads have weights of magnitude below 100; with weights and frame features (Workspace::encode's
// bound) both within 1e6, every product and sum of the network stays far inside float's range.
constexpr double kMaxWeightMagnitude = 1e6;

constexpr const char* kKnownKeys[] = {"h2rat.format_version", "h2rat.vocabulary", "h2rat.classes",
                                      "h2rat.dims",           "h2rat.trunk_sha256", "h2rat.border",
                                      "h2rat.max_tokens",     "h2rat.correction_table"};

Status bad(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
Status bad(const char* fmt, ...) {
  char buffer[232];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buffer, sizeof(buffer), fmt, args);
  va_end(args);
  return Status::Error(StatusCode::bad_model, "model: %s", buffer);
}

// ---- metadata ----------------------------------------------------------------------------------------------

Status required(const std::map<std::string, std::string>& meta, const char* key, std::string& out) {
  auto it = meta.find(key);
  if (it == meta.end()) return bad("metadata key '%s' is missing", key);
  out = it->second;
  return Status::Ok();
}

Status parse_json(const char* key, const std::string& text, json& out) {
  try {
    out = json::parse(text);
  } catch (const json::exception& e) {
    return bad("metadata '%s' is not valid JSON: %.150s", key, e.what());
  }
  return Status::Ok();
}

// A decimal integer in [lo, hi], digits only (no sign, spaces or exponent).
Status parse_int(const char* key, const std::string& text, int lo, int hi, int& out) {
  if (text.empty() || text.size() > 9 || text.find_first_not_of("0123456789") != std::string::npos)
    return bad("metadata '%s' = '%.40s' is not a decimal integer", key, text.c_str());
  const long v = std::stol(text);
  if (v < lo || v > hi) return bad("metadata '%s' = %ld is outside [%d, %d]", key, v, lo, hi);
  out = static_cast<int>(v);
  return Status::Ok();
}

Status parse_names(const char* what, const json& j, std::vector<std::string>& out) {
  if (!j.is_array() || j.empty()) return bad("%s must be a non-empty JSON array of strings", what);
  std::set<std::string> seen;
  for (const json& item : j) {
    if (!item.is_string() || item.get<std::string>().empty())
      return bad("%s must contain only non-empty strings", what);
    const std::string name = item.get<std::string>();
    if (!seen.insert(name).second) return bad("%s lists '%.60s' twice", what, name.c_str());
    out.push_back(name);
  }
  return Status::Ok();
}

Status parse_dims(const std::string& text, ModelDims& dims) {
  json j;
  Status s = parse_json("h2rat.dims", text, j);
  if (!s) return s;
  if (!j.is_object()) return bad("metadata 'h2rat.dims' is not a JSON object");
  struct Field {
    const char* name;
    int* value;
    int lo, hi;
  };
  int layers = 0;  // the file says how many attention layers it has; this engine runs exactly two
  const Field fields[] = {{"vocab_size", &dims.vocab_size, 3, kMaxVocabulary},
                {"embed_dim", &dims.embed_dim, 1, kMaxDim},
                {"hidden_dim", &dims.hidden_dim, 1, kMaxDim},
                {"attention_dim", &dims.attention_dim, 1, kMaxDim},
                {"num_layers", &layers, nn::kAttentionLayers, nn::kAttentionLayers}};
  // The optional terms of the attention score: absent means 0 (the paper's network).
  const Field optional[] = {{"context_kernel", &dims.context_kernel, 0, 5}, {"position", &dims.position, 0, 1}};
  for (const auto& item : j.items()) {
    bool known = false;
    for (const Field& f : fields) known |= item.key() == f.name;
    for (const Field& f : optional) known |= item.key() == f.name;
    if (!known) return bad("metadata 'h2rat.dims' has unknown field '%.40s'", item.key().c_str());
  }
  for (const Field& f : optional) {
    if (!j.contains(f.name)) continue;
    if (!j[f.name].is_number_integer()) return bad("h2rat.dims %s must be an integer", f.name);
    const long long v = j[f.name].get<long long>();
    if (v < f.lo || v > f.hi) return bad("h2rat.dims %s = %lld is outside [%d, %d]", f.name, v, f.lo, f.hi);
    *f.value = static_cast<int>(v);
  }
  if (dims.context_kernel != 0 && dims.context_kernel != 3 && dims.context_kernel != 5)
    return bad("h2rat.dims context_kernel = %d: must be 0 (none), 3 or 5", dims.context_kernel);
  for (const Field& f : fields) {
    if (!j.contains(f.name) || !j[f.name].is_number_integer())
      return bad("metadata 'h2rat.dims' lacks the integer field '%s'", f.name);
    const long long v = j[f.name].get<long long>();
    if (v < f.lo || v > f.hi) return bad("h2rat.dims %s = %lld is outside [%d, %d]", f.name, v, f.lo, f.hi);
    *f.value = static_cast<int>(v);
  }
  return Status::Ok();
}

Status parse_vocabulary(const std::string& text, const ModelDims& dims, Model::Impl& m) {
  json j;
  Status s = parse_json("h2rat.vocabulary", text, j);
  if (!s) return s;
  if (!j.is_array()) return bad("metadata 'h2rat.vocabulary' is not a JSON array");
  std::vector<std::string> words;
  words.reserve(j.size());
  for (const json& w : j) {
    if (!w.is_string()) return bad("vocabulary entry %zu is not a string", words.size());
    words.push_back(w.get<std::string>());
  }
  if (static_cast<int>(words.size()) != dims.vocab_size)
    return bad("vocabulary has %zu words but h2rat.dims vocab_size is %d", words.size(), dims.vocab_size);
  // assign() also refuses words the tokenizer could never produce (a vocabulary built with other rules).
  s = m.vocabulary.assign(std::move(words));
  if (!s) return bad("vocabulary: %s", s.message());
  return Status::Ok();
}

Status parse_classes(const std::string& text) {
  json j;
  Status s = parse_json("h2rat.classes", text, j);
  if (!s) return s;
  bool same = j.is_array() && j.size() == kNumTypes;
  for (int i = 0; same && i < kNumTypes; ++i)
    same = j[i].is_string() && j[i].get<std::string>() == type_name(static_cast<AbnormalType>(i));
  if (!same)
    return bad("h2rat.classes must be exactly [\"wrong_action\", \"wrong_pose\", \"wrong_region\", "
               "\"wrong_spatial_relation\"]");
  return Status::Ok();
}

Status parse_sha256(const std::string& text, std::string& out) {
  if (text.size() != 64 || text.find_first_not_of("0123456789abcdef") != std::string::npos)
    return bad("h2rat.trunk_sha256 must be 64 lower-case hex digits");
  out = text;
  return Status::Ok();
}

// The model's table: exactly the three keys (a model file carries nothing it does not read), then the
// checks every correction table gets.
Status parse_correction_table(const std::string& text, Model::Impl& m) {
  json j;
  Status s = parse_json("h2rat.correction_table", text, j);
  if (!s) return s;
  if (!j.is_object() || j.size() != 3 || !j.contains("entities") || !j.contains("corrections") ||
      !j.contains("probabilities"))
    return bad("h2rat.correction_table must be an object with exactly entities, corrections, probabilities");
  if (!(s = CorrectionTable::parse(text, m.correction_table))) return bad("h2rat.%s", s.message());
  return Status::Ok();
}

Status parse_metadata(const std::map<std::string, std::string>& meta, Model::Impl& m) {
  for (const auto& kv : meta) {
    if (kv.first.compare(0, std::strlen(kPrefix), kPrefix) != 0) continue;
    bool known = false;
    for (const char* k : kKnownKeys) known |= kv.first == k;
    if (!known) return bad("unknown metadata key '%.60s' (h2rat.* keys are reserved)", kv.first.c_str());
  }
  std::string text;
  Status s;
  if (!(s = required(meta, "h2rat.format_version", text))) return s;
  if (text != std::to_string(kFormatVersion))
    return bad("format version '%.20s' is not supported (this build reads %d)", text.c_str(), kFormatVersion);
  if (!(s = required(meta, "h2rat.dims", text)) || !(s = parse_dims(text, m.weights.dims))) return s;
  if (!(s = required(meta, "h2rat.classes", text)) || !(s = parse_classes(text))) return s;
  if (!(s = required(meta, "h2rat.vocabulary", text)) || !(s = parse_vocabulary(text, m.weights.dims, m)))
    return s;
  if (!(s = required(meta, "h2rat.trunk_sha256", text)) || !(s = parse_sha256(text, m.trunk_sha256))) return s;
  auto it = meta.find("h2rat.border");
  if (it != meta.end() && !(s = parse_int("h2rat.border", it->second, 0, nn::kMaxBorder, m.border))) return s;
  it = meta.find("h2rat.max_tokens");
  if (it != meta.end() && !(s = parse_int("h2rat.max_tokens", it->second, 1, kMaxTokens, m.max_tokens)))
    return s;
  it = meta.find("h2rat.correction_table");
  if (it != meta.end() && !(s = parse_correction_table(it->second, m))) return s;
  m.metadata = meta;
  return Status::Ok();
}

// ---- tensors -----------------------------------------------------------------------------------------------

struct Expected {
  std::string name;
  std::vector<std::int64_t> shape;
};

std::vector<Expected> expected_tensors(const ModelDims& d) {
  const std::int64_t V = d.vocab_size, E = d.embed_dim, H = d.hidden_dim, K = d.attention_dim;
  std::vector<Expected> list = {
      {"embedding.weight", {V, E}},       {"lstm.weight_ih_l0", {4 * H, E}},
      {"lstm.weight_hh_l0", {4 * H, H}},  {"lstm.bias_ih_l0", {4 * H}},
      {"lstm.bias_hh_l0", {4 * H}},       {"image_proj.weight", {H, kFeatureChannels}},
      {"image_proj.bias", {H}},           {"answer.weight", {kNumTypes, H}},
      {"answer.bias", {kNumTypes}},
  };
  for (int l = 0; l < nn::kAttentionLayers; ++l) {
    const std::string p = "attention." + std::to_string(l) + ".";
    list.push_back({p + "image.weight", {K, H}});
    list.push_back({p + "reminder.weight", {K, H}});
    list.push_back({p + "reminder.bias", {K}});
    list.push_back({p + "score.weight", {1, K}});
    list.push_back({p + "score.bias", {1}});
    if (d.position) list.push_back({p + "position", {kNumRegions, K}});
    if (d.context_kernel) list.push_back({p + "context.weight", {1, K, d.context_kernel, d.context_kernel}});
  }
  return list;
}

std::string shape_text(const std::vector<std::int64_t>& shape) {
  std::string s = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? "," : "") + std::to_string(shape[i]);
  return s + "]";
}

Status check_tensors(const io::TensorFile& file, const ModelDims& dims) {
  const std::vector<Expected> expected = expected_tensors(dims);
  for (const io::Tensor& t : file.tensors) {
    bool known = false;
    for (const Expected& e : expected) known |= e.name == t.name;
    if (!known) return bad("unexpected tensor '%.80s'", t.name.c_str());
  }
  for (const Expected& e : expected) {
    const io::Tensor* t = file.find(e.name);
    if (!t) return bad("tensor '%s' is missing", e.name.c_str());
    if (t->shape != e.shape)
      return bad("tensor '%s' has shape %s, expected %s from h2rat.dims", e.name.c_str(),
                 shape_text(t->shape).c_str(), shape_text(e.shape).c_str());
    for (std::size_t i = 0; i < t->values.size(); ++i) {
      if (!std::isfinite(t->values[i]))
        return bad("tensor '%s' has a non-finite value (%f) at index %zu", e.name.c_str(),
                   static_cast<double>(t->values[i]), i);
      if (std::fabs(t->values[i]) > kMaxWeightMagnitude)
        return bad("tensor '%s' has the value %g at index %zu, beyond the %g a trained head's weights stay "
                   "within (products of such weights overflow float: the answer would be NaN)",
                   e.name.c_str(), static_cast<double>(t->values[i]), i, kMaxWeightMagnitude);
    }
  }
  return Status::Ok();
}

// Copies a row-major PyTorch tensor into a column-major Eigen matrix of the same [rows, cols].
nn::Matrix matrix(const io::TensorFile& file, const std::string& name) {
  const io::Tensor& t = *file.find(name);
  const Eigen::Index rows = t.shape[0], cols = t.shape.size() > 1 ? t.shape[1] : 1;
  return Eigen::Map<const RowMajorMatrix>(t.values.data(), rows, cols);
}

nn::Vector vector(const io::TensorFile& file, const std::string& name) {
  const io::Tensor& t = *file.find(name);
  return Eigen::Map<const nn::Vector>(t.values.data(), static_cast<Eigen::Index>(t.values.size()));
}

void assemble(const io::TensorFile& file, nn::Weights& w) {
  nn::build_input_table(file.find("embedding.weight")->values.data(),
                        file.find("lstm.weight_ih_l0")->values.data(), file.find("lstm.bias_ih_l0")->values.data(),
                        file.find("lstm.bias_hh_l0")->values.data(), w);
  nn::pack_recurrent(file.find("lstm.weight_hh_l0")->values.data(), w);
  nn::build_first_word_table(w);
  w.image_proj = matrix(file, "image_proj.weight");
  w.image_bias = vector(file, "image_proj.bias");
  for (int l = 0; l < nn::kAttentionLayers; ++l) {
    const std::string p = "attention." + std::to_string(l) + ".";
    nn::AttentionWeights& a = w.attention[l];
    a.image = matrix(file, p + "image.weight");
    a.reminder = matrix(file, p + "reminder.weight");
    a.reminder_bias = vector(file, p + "reminder.bias");
    a.score = vector(file, p + "score.weight");
    a.score_bias = file.find(p + "score.bias")->values[0];
    if (w.dims.position) a.position = matrix(file, p + "position").transpose();  // [196, k] -> [k, 196]
    if (w.dims.context_kernel) {
      // PyTorch's Conv2d weight [1, k, K, K] is row-major [k, K*K]: channel-major, then window row, column.
      const int window = w.dims.context_kernel * w.dims.context_kernel, k = w.dims.attention_dim;
      a.context = Eigen::Map<const RowMajorMatrix>(file.find(p + "context.weight")->values.data(), k, window)
                      .transpose();
    }
  }
  w.answer = matrix(file, "answer.weight");
  w.answer_bias = vector(file, "answer.bias");
  nn::prepare_attention(w);
}

// Puts W_hh in the requested form. For auto: each compact form, smallest first (int8, then bf16 and fp16, which
// read the same bytes, bf16 first as it widens with no instruction), is run beside fp32 on the seeded probe
// (nn::probe_recurrent); the first with the same type everywhere and attention within kRecurrentProbeL1 wins,
// fp32 if none. Deterministic: the probe is fixed, so a model file gets the same choice on every run of a kernel.
void choose_recurrent(Recurrent requested, Model::Impl& m) {
  nn::Weights& w = m.weights;
  if (requested != Recurrent::automatic) {
    if (requested != Recurrent::fp32) nn::pack_compact_recurrent(w, requested);
    w.precision = requested;
    m.recurrent_choice = std::string(recurrent_name(requested)) + " (asked for)";
    nn::keep_only_recurrent(w);
    return;
  }
  std::string why = "auto:";
  w.precision = Recurrent::fp32;
  // The portable kernel widens compact weights with scalar code: no form is faster there than fp32
  // (docs/benchmarks.md), so auto is fp32 on it.
  if (w.kernel == nn::Kernel::generic) {
    m.recurrent_choice = "auto: the generic kernel runs no compact form faster than fp32; runs fp32";
    nn::keep_only_recurrent(w);
    return;
  }
  for (Recurrent candidate : {Recurrent::int8, Recurrent::bf16, Recurrent::fp16}) {
    nn::pack_compact_recurrent(w, candidate);
    const nn::RecurrentProbe probe = nn::probe_recurrent(w, candidate);
    const bool keeps = probe.type_changes == 0 && probe.attention_l1 <= kRecurrentProbeL1;
    char line[160];
    std::snprintf(line, sizeof line, " %s attention L1 %.2g, %d of %d types changed (%s);", recurrent_name(candidate),
                  probe.attention_l1, probe.type_changes, probe.reminders, keeps ? "kept" : "no");
    why += line;
    if (keeps) {
      w.precision = candidate;
      break;
    }
  }
  m.recurrent_choice = why + " runs " + recurrent_name(w.precision);
  nn::keep_only_recurrent(w);
}

Status build(const io::TensorFile& file, const LoadOptions& options, std::string sha256,
             std::shared_ptr<const Model>& out) noexcept {
  try {
    auto impl = std::make_unique<Model::Impl>();
    Status s;
    if (!(s = parse_metadata(file.metadata, *impl))) return s;
    if (!(s = check_tensors(file, impl->weights.dims))) return s;
    const double table_bytes = 32.0 * impl->weights.dims.hidden_dim * impl->weights.dims.vocab_size;
    if (table_bytes > kMaxInputTableBytes)
      return bad("the LSTM input table would need %.0f MiB (limit 1024 MiB)", table_bytes / (1 << 20));
    if (static_cast<int>(options.recurrent) > static_cast<int>(Recurrent::automatic))
      return Status::Error(StatusCode::invalid_argument, "model: LoadOptions::recurrent %d is not a Recurrent value",
                           static_cast<int>(options.recurrent));
    assemble(file, impl->weights);
    choose_recurrent(options.recurrent, *impl);
    impl->sha256 = std::move(sha256);
    out = Model::Impl::make(std::move(impl));
    return Status::Ok();
  } catch (const std::bad_alloc&) {
    return Status::Error(StatusCode::bad_model, "model: out of memory while loading");
  } catch (const std::exception& e) {
    return Status::Error(StatusCode::internal, "model: unexpected error while loading: %.180s", e.what());
  }
}

}  // namespace

std::shared_ptr<const Model> Model::Impl::make(std::unique_ptr<Impl> impl) {
  std::shared_ptr<Model> model(new Model());
  model->impl_ = std::move(impl);
  return model;
}

Status Model::load_from_memory(const void* data, std::size_t size, std::shared_ptr<const Model>& out,
                               const LoadOptions& options) noexcept {
  io::TensorFile file;
  Status s = io::parse_safetensors(data, size, file);
  if (!s) return s;
  std::string sha256;
  try {
    sha256 = sha256_hex(data, size);
  } catch (const std::exception&) {
    return Status::Error(StatusCode::bad_model, "model: out of memory while loading");
  }
  return build(file, options, std::move(sha256), out);
}

Status Model::load(const std::string& path, std::shared_ptr<const Model>& out, const LoadOptions& options) noexcept {
  io::TensorFile file;
  Status s = io::read_safetensors(path, file);
  if (!s) return s;
  std::string sha256;
  if (s = sha256_file(path, sha256); !s) return s;
  s = build(file, options, std::move(sha256), out);
  if (!s) return Status::Error(s.code(), "%s (file %s)", s.message(), path.c_str());
  return s;
}

Model::Model() = default;
Model::~Model() = default;

const ModelDims& Model::dims() const noexcept { return impl_->weights.dims; }
Recurrent Model::recurrent() const noexcept { return impl_->weights.precision; }
const std::string& Model::recurrent_choice() const noexcept { return impl_->recurrent_choice; }
const char* reminder_kernel() noexcept { return nn::kernel_name(nn::cpu_kernel()); }
int Model::max_tokens() const noexcept { return impl_->max_tokens; }
const std::string& Model::trunk_sha256() const noexcept { return impl_->trunk_sha256; }
const std::string& Model::sha256() const noexcept { return impl_->sha256; }
int Model::default_border() const noexcept { return impl_->border; }
int Model::token_id(std::string_view token) const noexcept { return impl_->vocabulary.id(token); }
const std::vector<std::string>& Model::vocabulary() const noexcept { return impl_->vocabulary.words(); }
Status CorrectionTable::parse(std::string_view json_text, CorrectionTable& out) noexcept {
  try {
    CorrectionTable t;
    json j;
    Status s = parse_json("correction_table", std::string(json_text), j);
    if (!s) return s;
    if (!j.is_object() || !j.contains("entities") || !j.contains("corrections") || !j.contains("probabilities"))
      return bad("correction_table must be an object with entities, corrections and probabilities");
    if (!(s = parse_names("correction_table entities", j["entities"], t.entities_))) return s;
    if (!(s = parse_names("correction_table corrections", j["corrections"], t.corrections_))) return s;
    // region_entity holds entity indices as int16.
    if (t.entities_.size() > 32767) return bad("correction_table has more than 32767 entities");
    const std::size_t E = t.entities_.size(), C = t.corrections_.size();
    const json& p = j["probabilities"];
    if (!p.is_array() || p.size() != kNumTypes)
      return bad("correction_table probabilities must have %d rows (one per type)", kNumTypes);
    t.p_.reserve(kNumTypes * E * C);
    for (int type = 0; type < kNumTypes; ++type) {
      if (!p[type].is_array() || p[type].size() != E)
        return bad("correction_table probabilities[%d] must have %zu rows (one per entity)", type, E);
      for (std::size_t e = 0; e < E; ++e) {
        const json& row = p[type][e];
        if (!row.is_array() || row.size() != C)
          return bad("correction_table probabilities[%d][%zu] must have %zu values", type, e, C);
        double sum = 0;
        for (const json& v : row) {
          const double x = v.is_number() ? v.get<double>() : -1.0;
          if (!std::isfinite(x) || x < 0 || x > 1)
            return bad("correction_table probabilities[%d][%zu] has a value that is not in [0, 1]", type, e);
          sum += x;
          t.p_.push_back(static_cast<float>(x));
        }
        if (std::fabs(sum - 1.0) > kCorrectionRowTolerance)
          return bad("correction_table probabilities[%d][%zu] sums to %.6f, not 1", type, e, sum);
      }
    }
    out = std::move(t);
    return Status::Ok();
  } catch (const std::bad_alloc&) {
    return bad("out of memory reading a correction table");
  }
}

float CorrectionTable::probability(AbnormalType type, int entity, int correction) const noexcept {
  const int t = static_cast<int>(type), E = static_cast<int>(entities_.size()), C = static_cast<int>(corrections_.size());
  if (t < 0 || t >= kNumTypes || entity < 0 || entity >= E || correction < 0 || correction >= C) return 0.f;
  return p_[(static_cast<std::size_t>(t) * E + entity) * C + correction];
}

int CorrectionTable::recommend(AbnormalType type, int entity, float* probability_out) const noexcept {
  const int t = static_cast<int>(type), C = static_cast<int>(corrections_.size());
  int best = -1;
  float best_p = 0.f;
  if (C > 0 && t >= 0 && t < kNumTypes && entity >= 0 && entity < static_cast<int>(entities_.size())) {
    for (int c = 0; c < C; ++c) {
      const float p = probability(type, entity, c);
      if (best < 0 || p > best_p) {
        best = c;
        best_p = p;
      }
    }
  }
  if (probability_out) *probability_out = best_p;
  return best;
}

const CorrectionTable& Model::correction_table() const noexcept { return impl_->correction_table; }
const std::vector<std::string>& Model::corrections() const noexcept { return impl_->correction_table.corrections(); }
const std::vector<std::string>& Model::entities() const noexcept { return impl_->correction_table.entities(); }
int Model::recommend(AbnormalType type, int entity, float* probability) const noexcept {
  return impl_->correction_table.recommend(type, entity, probability);
}

void Model::tokenize(std::string_view reminder, TokenizedReminder& out) const noexcept {
  const text::TokenizeResult r = text::tokenize(reminder, out.tokens.data(), impl_->max_tokens);
  out.count = r.count;
  out.truncated = r.truncated;
  out.dropped_bytes = r.invalid_bytes;
  out.unknown_count = impl_->vocabulary.lookup(out.tokens.data(), r.count);
  for (int i = r.count; i < kMaxTokens; ++i) out.tokens[static_cast<std::size_t>(i)] = Token{};
}

std::string Model::metadata(std::string_view key) const {
  auto it = impl_->metadata.find(std::string(key));
  return it == impl_->metadata.end() ? std::string() : it->second;
}

}  // namespace h2rat
