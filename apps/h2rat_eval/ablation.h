// The language ablation: does the answer depend on the person's words? Every scored pair is assessed three
// ways on the same encoded frame: with its own reminder, with the neutral reminder "stop", and with a reminder
// drawn (seeded) from a pair of another case of the same scene. A model that scores as well with "stop" is a
// frame anomaly detector; the language gain (own minus neutral) is what the words add.
//
// Results are kept for all samples and for standard and intent cases apart (an intent case is one whose id has
// 'I' as its type letter, "K-I1"; there only the words say which candidate was meant).
//
// Besides the two accuracies each wording counts how often the single most attended region lies in the human
// region H (truth >= 0.5 x its maximum): on an intent frame, whether the answer points at the candidate the
// person named rather than at one of the others (the maps of the candidates do not overlap by more than half).
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "attention_metric.h"
#include "dataset.h"

namespace h2rat_eval {

inline constexpr const char* kNeutralReminder = "stop";

enum class Wording { own, neutral, shuffled };
constexpr int kWordings = 3;

// True for the intent cases ("K-I1", "F-I2", ...).
bool is_intent_case(const std::string& case_id);

// The reminder each pair is scored with when its words are swapped: one drawn from the pairs of other cases of
// the same scenario (deterministic for a seed and a pair list; "" where the scenario has no other case).
std::vector<std::string> shuffled_reminders(const std::vector<h2rat_data::Sample>& samples,
                                            const std::vector<h2rat_data::Pair>& pairs, std::uint32_t seed);

class LanguageAblation {
 public:
  void add(Wording wording, const h2rat_data::Sample& sample, h2rat::AbnormalType answered, const float* attention);
  // {"neutral_reminder", "own", "neutral", "shuffled", "language_gain", "standard": {...}, "intent": {...}|null}:
  // each wording {"pairs", "type_accuracy", "attention_accuracy", "peak_in_human_region", "per_type": {type: {...}}}.
  nlohmann::json to_json() const;
  // The three-row table, for all samples and each group that has samples.
  void print() const;

 private:
  struct Scores {
    Confusion confusion;
    AttentionMetric attention;
    int peak_in_human_region = 0;
  };
  enum Group { all = 0, standard = 1, intent = 2 };
  static nlohmann::json group_json(const std::array<Scores, kWordings>& g);
  std::array<std::array<Scores, kWordings>, 3> groups_{};
};

}  // namespace h2rat_eval
