#include "attention_metric.h"

#include <algorithm>

namespace h2rat_eval {

using h2rat::kNumRegions;
using h2rat::kNumTypes;

PrecisionRecall precision_recall(const float* truth, const float* attention, double tau) {
  const double truth_max = *std::max_element(truth, truth + kNumRegions);
  const double att_max = *std::max_element(attention, attention + kNumRegions);
  int in_h = 0, in_a = 0, both = 0;
  for (int i = 0; i < kNumRegions; ++i) {
    const bool h = truth[i] >= 0.5 * truth_max;
    const bool a = attention[i] >= tau * att_max;
    in_h += h;
    in_a += a;
    both += h && a;
  }
  PrecisionRecall pr;
  pr.precision = in_a ? static_cast<double>(both) / in_a : 0.0;
  pr.recall = in_h ? static_cast<double>(both) / in_h : 0.0;
  return pr;
}

void AttentionMetric::add(h2rat::AbnormalType type, const float* truth, const float* attention) {
  AttentionSummary& s = per_type_[static_cast<int>(type)];
  const double n = ++s.samples;
  for (int k = 0; k < kTauSteps; ++k) {  // running means: no sums to divide later, no overflow
    const PrecisionRecall pr = precision_recall(truth, attention, tau_at(k));
    s.precision[k] += (pr.precision - s.precision[k]) / n;
    s.recall[k] += (pr.recall - s.recall[k]) / n;
  }
}

AttentionSummary AttentionMetric::overall() const {
  AttentionSummary o;
  int types = 0;
  for (const AttentionSummary& s : per_type_) {
    if (s.samples == 0) continue;
    ++types;
    o.samples += s.samples;
    for (int k = 0; k < kTauSteps; ++k) {
      o.precision[k] += s.precision[k];
      o.recall[k] += s.recall[k];
    }
  }
  if (types > 0)
    for (int k = 0; k < kTauSteps; ++k) {
      o.precision[k] /= types;
      o.recall[k] /= types;
    }
  return o;
}

void Confusion::add(h2rat::AbnormalType truth, h2rat::AbnormalType predicted) {
  ++matrix_[static_cast<int>(truth)][static_cast<int>(predicted)];
  ++total_;
}

double Confusion::accuracy() const {
  int right = 0;
  for (int t = 0; t < kNumTypes; ++t) right += matrix_[t][t];
  return total_ ? static_cast<double>(right) / total_ : 0.0;
}

int Confusion::type_total(int truth) const {
  int n = 0;
  for (int p = 0; p < kNumTypes; ++p) n += matrix_[truth][p];
  return n;
}

double Confusion::type_accuracy(int truth) const {
  const int n = type_total(truth);
  return n ? static_cast<double>(matrix_[truth][truth]) / n : 0.0;
}

void uniform_map(float* out) { std::fill(out, out + kNumRegions, 1.0f / kNumRegions); }

bool all_objects_map(const std::vector<std::array<int, 4>>& boxes, float* out) {
  // Rasterise the union on the pixel grid: overlapping boxes must not count twice.
  constexpr int S = h2rat::kFrameSize, C = h2rat::kRegionPixels;
  std::vector<unsigned char> mask(static_cast<std::size_t>(S) * S, 0);
  bool any = false;
  for (const auto& b : boxes) {
    const int x0 = std::clamp(b[0], 0, S), y0 = std::clamp(b[1], 0, S);
    const int x1 = std::clamp(b[2], 0, S), y1 = std::clamp(b[3], 0, S);
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        mask[static_cast<std::size_t>(y) * S + x] = 1;
        any = true;
      }
  }
  if (!any) return false;
  for (int r = 0; r < h2rat::kGridSize; ++r)
    for (int c = 0; c < h2rat::kGridSize; ++c) {
      int covered = 0;
      for (int y = r * C; y < (r + 1) * C; ++y)
        for (int x = c * C; x < (c + 1) * C; ++x) covered += mask[static_cast<std::size_t>(y) * S + x];
      out[r * h2rat::kGridSize + c] = static_cast<float>(covered) / (C * C);
    }
  return true;
}

}  // namespace h2rat_eval
