// EncodedFrame and Workspace: the per-frame and per-thread halves of the public API. After construction,
// nothing here allocates, locks or throws (the allocation test in tests/core holds it to that).
#include <cmath>

#include "api/model_impl.h"
#include "text/tokenizer.h"

namespace h2rat {

// ---- EncodedFrame ------------------------------------------------------------------------------------------

EncodedFrame::EncodedFrame(std::shared_ptr<const Model> model) : data_(std::make_unique<Data>()) {
  region_entity.fill(-1);
  if (model) data_->features.resize(model->dims());
  data_->model = std::move(model);
}

EncodedFrame::~EncodedFrame() = default;
EncodedFrame::EncodedFrame(EncodedFrame&&) noexcept = default;
EncodedFrame& EncodedFrame::operator=(EncodedFrame&&) noexcept = default;
bool EncodedFrame::valid() const noexcept { return data_ && data_->valid; }

// ---- Workspace ---------------------------------------------------------------------------------------------

Workspace::Workspace(std::shared_ptr<const Model> model)
    : model_(std::move(model)), buffers_(std::make_unique<Buffers>()) {
  if (model_) buffers_->scratch.resize(model_->dims());
}

Workspace::~Workspace() = default;
Workspace::Workspace(Workspace&&) noexcept = default;
Workspace& Workspace::operator=(Workspace&&) noexcept = default;

int focus_regions(const std::array<float, kNumRegions>& p, std::array<FocusRegion, kMaxFocus>& out) noexcept {
  // One pass keeping the kMaxFocus best so far, highest first: a later region moves ahead only of strictly lower
  // weights, so ties keep the lower index first.
  std::array<int, kMaxFocus> top{};
  int n = 0;
  for (int r = 0; r < kNumRegions; ++r) {
    const float v = p[r];
    if (!(v > 0.f) || (n == kMaxFocus && !(v > p[top[n - 1]]))) continue;
    int i = n < kMaxFocus ? n++ : n - 1;
    for (; i > 0 && v > p[top[i - 1]]; --i) top[i] = top[i - 1];
    top[i] = r;
  }
  for (int i = 0; i < n; ++i) {
    const int best = top[i];
    FocusRegion& f = out[i];
    f.row = best / kGridSize;
    f.col = best % kGridSize;
    f.weight = p[best];
    f.box = {kRegionPixels * f.col, kRegionPixels * f.row, kRegionPixels * (f.col + 1),
             kRegionPixels * (f.row + 1)};
  }
  for (int i = n; i < kMaxFocus; ++i) out[i] = FocusRegion{};
  return n;
}

namespace {

// Frame features beyond this magnitude are refused (see the loader's bound on weights, src/api/model.cpp).
constexpr double kMaxFeatureMagnitude = 1e6;

// The entity with the most layer-2 attention mass, then argmax P(correction | type, entity).
void pick_correction(const Model::Impl& m, const EncodedFrame& frame, Assessment& a) noexcept {
  a.attended_entity = -1;
  a.correction = -1;
  a.correction_probability = 0.f;
  const int E = static_cast<int>(m.correction_table.entities().size());
  if (E == 0) return;
  // A model has at most 32767 entities (the loader's cap), so the mass per entity fits a fixed-size sum
  // only if we bound it; accumulate per region instead: 196 regions, at most 196 distinct labels.
  std::array<std::int16_t, kNumRegions> label{};
  std::array<double, kNumRegions> mass{};
  int labels = 0;
  for (int r = 0; r < kNumRegions; ++r) {
    const int e = frame.region_entity[r];
    if (e < 0) continue;
    int slot = 0;
    while (slot < labels && label[slot] != e) ++slot;
    if (slot == labels) label[labels++] = static_cast<std::int16_t>(e);
    mass[slot] += a.attention[r];
  }
  if (labels == 0) return;
  int best = 0;
  for (int i = 1; i < labels; ++i)
    if (mass[i] > mass[best] || (mass[i] == mass[best] && label[i] < label[best])) best = i;
  a.attended_entity = label[best];
  a.correction = m.correction_table.recommend(a.type, a.attended_entity, &a.correction_probability);
}

}  // namespace

Status Workspace::encode(const float* features, std::size_t count, EncodedFrame& out) noexcept {
  if (!model_) return Status::Error(StatusCode::invalid_argument, "encode: the workspace has no model");
  if (!features) return Status::Error(StatusCode::invalid_argument, "encode: features is null");
  if (count != static_cast<std::size_t>(kFeatureCount))
    return Status::Error(StatusCode::invalid_argument, "encode: expected %d features (14x14x512), got %zu",
                         kFeatureCount, count);
  EncodedFrame::Data* data = &data_of(out);
  if (data->model.get() != model_.get())
    return Status::Error(StatusCode::invalid_argument,
                         "encode: the frame was made for a different Model than this workspace's");
  for (int i = 0; i < kFeatureCount; ++i) {
    if (!std::isfinite(features[i]))
      return Status::Error(StatusCode::invalid_argument,
                           "encode: feature %d (region %d, channel %d) is not finite", i, i / kFeatureChannels,
                           i % kFeatureChannels);
    // VGG16's pool5 activations are in the hundreds; far beyond, W f would overflow float (a NaN answer).
    if (std::fabs(features[i]) > kMaxFeatureMagnitude)
      return Status::Error(StatusCode::invalid_argument,
                           "encode: feature %d (region %d, channel %d) is %g, beyond the %g pool5 features stay "
                           "within", i, i / kFeatureChannels, i % kFeatureChannels,
                           static_cast<double>(features[i]), kMaxFeatureMagnitude);
  }
  data->valid = false;
  out.region_entity.fill(-1);
  nn::encode_frame(impl_of(*model_).weights, features, data->features);
  data->valid = true;
  return Status::Ok();
}

Status Workspace::assess(const EncodedFrame& frame, std::string_view reminder, Assessment& out,
                         const AssessOptions& options) noexcept {
  if (!model_) return Status::Error(StatusCode::invalid_argument, "assess: the workspace has no model");
  if (!frame.valid()) return Status::Error(StatusCode::invalid_argument, "assess: the frame was not encoded");
  if (data_of(frame).model.get() != model_.get())
    return Status::Error(StatusCode::invalid_argument,
                         "assess: the frame was encoded for a different Model than this workspace's");
  const Model::Impl& m = impl_of(*model_);
  const int border = options.border < 0 ? m.border : options.border;
  if (options.border < -1 || border > nn::kMaxBorder)
    return Status::Error(StatusCode::invalid_argument, "assess: border %d is outside [-1, %d]", options.border,
                         nn::kMaxBorder);
  for (int r = 0; r < kNumRegions; ++r) {
    const int e = frame.region_entity[r];
    if (e < -1 || (e >= 0 && e >= static_cast<int>(m.correction_table.entities().size())))
      return Status::Error(StatusCode::invalid_argument,
                           "assess: region_entity[%d] = %d is not -1 or an entity of the model (it has %zu)", r,
                           e, m.correction_table.entities().size());
  }

  Assessment a;
  const text::TokenizeResult tokens = text::tokenize(reminder, a.tokens.data(), m.max_tokens);
  if (tokens.count == 0)
    return Status::Error(StatusCode::invalid_argument, "assess: the reminder has no words");
  a.token_count = tokens.count;
  a.truncated = tokens.truncated;
  a.dropped_bytes = tokens.invalid_bytes;
  a.unknown_count = m.vocabulary.lookup(a.tokens.data(), tokens.count);
  std::array<std::int32_t, kMaxTokens>& ids = buffers_->ids;
  for (int t = 0; t < tokens.count; ++t) ids[t] = a.tokens[t].id;

  nn::Scratch& s = buffers_->scratch;
  const nn::Weights& w = m.weights;
  nn::run_lstm(w, ids.data(), tokens.count, s);
  nn::attend(w, data_of(frame).features, 0, border, a.attention_layer1.data(), s);
  nn::attend(w, data_of(frame).features, 1, border, a.attention.data(), s);
  nn::answer(w, data_of(frame).features, s, a.probabilities.data());
  int best = 0;
  for (int i = 1; i < kNumTypes; ++i)
    if (a.probabilities[i] > a.probabilities[best]) best = i;
  a.type = static_cast<AbnormalType>(best);
  a.border = border;
  a.focus_count = focus_regions(a.attention, a.focus);
  pick_correction(m, frame, a);
  out = a;
  return Status::Ok();
}

}  // namespace h2rat
