// The evaluation metrics (the H2R-AT paper's attention-transfer measure, and type accuracy).
// The Python twin (the trainer's validation) is tools/train/metrics.py; tests/train checks both.
//
// Per sample:  H = regions whose truth >= 0.5 x its maximum (the human region),
//              A(tau) = regions whose attention >= tau x its maximum (the robot region),
//              precision = |A n H| / |A|,  recall = |A n H| / |H|.
// Averaged per type; accuracy = (mean precision + mean recall) / 2 at tau = 0.5. "Overall" is the mean over
// the types that have samples (each type weighs the same). tau runs over 0, 0.05, ..., 1 (21 values).
#pragma once

#include <array>
#include <vector>

#include "h2rat/h2rat.h"

namespace h2rat_eval {

constexpr int kTauSteps = 21;
constexpr int kTauHalf = 10;  // index of tau = 0.5
inline double tau_at(int k) { return k / 20.0; }  // exact for 0.5

struct PrecisionRecall {
  double precision = 0, recall = 0;
};

// Both maps hold kNumRegions values >= 0; truth must have a positive maximum (attention may be all zero: then A
// is every region).
PrecisionRecall precision_recall(const float* truth, const float* attention, double tau);

struct AttentionSummary {
  int samples = 0;
  std::array<double, kTauSteps> precision{}, recall{};  // means over the samples, per tau
  double accuracy() const { return (precision[kTauHalf] + recall[kTauHalf]) / 2; }
};

class AttentionMetric {
 public:
  void add(h2rat::AbnormalType type, const float* truth, const float* attention);
  const AttentionSummary& type_summary(int type) const { return per_type_[type]; }
  // Mean over the types with samples (zeros when there are none).
  AttentionSummary overall() const;

 private:
  std::array<AttentionSummary, h2rat::kNumTypes> per_type_{};  // sums until read: kept as means on add
};

class Confusion {
 public:
  void add(h2rat::AbnormalType truth, h2rat::AbnormalType predicted);
  int count(int truth, int predicted) const { return matrix_[truth][predicted]; }
  int total() const { return total_; }
  double accuracy() const;
  double type_accuracy(int truth) const;  // recall of that type; 0 without samples
  int type_total(int truth) const;

 private:
  std::array<std::array<int, h2rat::kNumTypes>, h2rat::kNumTypes> matrix_{};
  int total_ = 0;
};

// Reference maps: the same value on every region (recall 1 under this metric), and the fraction of each
// region covered by the union of the given pixel boxes (x0, y0, x1, y1 in the 448x448 frame, x1/y1 exclusive;
// clipped). all_objects_map returns false (map untouched) when the boxes cover nothing.
void uniform_map(float* out);
bool all_objects_map(const std::vector<std::array<int, 4>>& boxes, float* out);

}  // namespace h2rat_eval
