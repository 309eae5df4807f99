#include "ablation.h"

#include <algorithm>
#include <cstdio>
#include <map>

namespace h2rat_eval {
namespace {

using json = nlohmann::json;

const char* wording_name(int w) {
  static const char* names[kWordings] = {"own", "neutral", "shuffled"};
  return names[w];
}

// Is the most attended region (the first of equal ones) inside H, the regions whose truth >= 0.5 x its maximum?
bool peak_in_human_region(const float* truth, const float* attention) {
  int peak = 0;
  float top = truth[0];
  for (int r = 0; r < h2rat::kNumRegions; ++r) {
    if (attention[r] > attention[peak]) peak = r;
    top = std::max(top, truth[r]);
  }
  return truth[peak] >= 0.5f * top;
}

double share(int count, int total) { return total ? static_cast<double>(count) / total : 0.0; }

}  // namespace

bool is_intent_case(const std::string& case_id) { return case_id.size() >= 3 && case_id[2] == 'I'; }

std::vector<std::string> shuffled_reminders(const std::vector<h2rat_data::Sample>& samples,
                                            const std::vector<h2rat_data::Pair>& pairs, std::uint32_t seed) {
  // The pool of each scenario, in pair order, with the case each reminder was written for.
  std::map<std::string, std::vector<std::size_t>> pool;
  for (std::size_t k = 0; k < pairs.size(); ++k) pool[samples[pairs[k].sample].scenario].push_back(k);
  std::mt19937 rng(seed);
  std::vector<std::string> out(pairs.size());
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const h2rat_data::Sample& s = samples[pairs[k].sample];
    std::vector<std::size_t> others;
    for (std::size_t j : pool[s.scenario])
      if (samples[pairs[j].sample].case_id != s.case_id) others.push_back(j);
    // Drawn with the engine's own reduction, not std::uniform_int_distribution, whose output differs between
    // standard libraries: the same seed gives the same draws everywhere.
    const std::uint32_t draw = rng();
    if (!others.empty()) out[k] = pairs[others[draw % others.size()]].reminder;
  }
  return out;
}

void LanguageAblation::add(Wording wording, const h2rat_data::Sample& sample, h2rat::AbnormalType answered,
                           const float* attention) {
  for (Group g : {all, is_intent_case(sample.case_id) ? intent : standard}) {
    Scores& s = groups_[g][static_cast<int>(wording)];
    s.confusion.add(sample.type, answered);
    s.attention.add(sample.type, sample.attention.data(), attention);
    s.peak_in_human_region += peak_in_human_region(sample.attention.data(), attention);
  }
}

json LanguageAblation::group_json(const std::array<Scores, kWordings>& g) {
  json j = json::object();
  for (int w = 0; w < kWordings; ++w) {
    const Scores& s = g[w];
    json per_type = json::object();
    for (int t = 0; t < h2rat::kNumTypes; ++t) {
      if (s.confusion.type_total(t) == 0) continue;
      per_type[h2rat::type_name(static_cast<h2rat::AbnormalType>(t))] = {
          {"pairs", s.confusion.type_total(t)},
          {"type_accuracy", s.confusion.type_accuracy(t)},
          {"attention_accuracy", s.attention.type_summary(t).accuracy()}};
    }
    j[wording_name(w)] = {{"pairs", s.confusion.total()},
                          {"type_accuracy", s.confusion.accuracy()},
                          {"attention_accuracy", s.attention.overall().accuracy()},
                          {"peak_in_human_region", share(s.peak_in_human_region, s.confusion.total())},
                          {"per_type", per_type}};
  }
  const Scores& own = g[0];
  const Scores& neutral = g[1];
  json gain_per_type = json::object();
  for (int t = 0; t < h2rat::kNumTypes; ++t) {
    if (own.confusion.type_total(t) == 0 || neutral.confusion.type_total(t) == 0) continue;
    gain_per_type[h2rat::type_name(static_cast<h2rat::AbnormalType>(t))] = {
        {"type", own.confusion.type_accuracy(t) - neutral.confusion.type_accuracy(t)},
        {"attention", own.attention.type_summary(t).accuracy() - neutral.attention.type_summary(t).accuracy()}};
  }
  j["language_gain"] = {{"type", own.confusion.accuracy() - neutral.confusion.accuracy()},
                        {"attention", own.attention.overall().accuracy() - neutral.attention.overall().accuracy()},
                        {"per_type", gain_per_type}};
  return j;
}

json LanguageAblation::to_json() const {
  json j = group_json(groups_[all]);
  j["neutral_reminder"] = kNeutralReminder;
  j["standard"] = groups_[standard][0].confusion.total() ? group_json(groups_[standard]) : json(nullptr);
  j["intent"] = groups_[intent][0].confusion.total() ? group_json(groups_[intent]) : json(nullptr);
  return j;
}

void LanguageAblation::print() const {
  static const char* rows[kWordings] = {"the pair's own reminder", "the neutral reminder \"stop\"",
                                        "another case's reminder"};
  static const char* titles[3] = {"all cases", "standard cases", "intent cases"};
  for (int g = 0; g < 3; ++g) {
    if (groups_[g][0].confusion.total() == 0 || (g > 0 && groups_[g][0].confusion.total() == groups_[all][0].confusion.total()))
      continue;  // a group equal to "all" is not printed twice
    std::printf("language ablation, %s:\n  %-32s %6s %9s %9s %9s\n", titles[g], "reminder given with each frame",
                "pairs", "type acc", "attn acc", "peak in H");
    for (int w = 0; w < kWordings; ++w) {
      const Scores& s = groups_[g][w];
      std::printf("  %-32s %6d %9.4f %9.4f %9.4f\n", rows[w], s.confusion.total(), s.confusion.accuracy(),
                  s.attention.overall().accuracy(), share(s.peak_in_human_region, s.confusion.total()));
    }
    const Scores& own = groups_[g][0];
    const Scores& neutral = groups_[g][1];
    std::printf("  %-32s %6s %+9.4f %+9.4f\n", "language gain (own - neutral)", "",
                own.confusion.accuracy() - neutral.confusion.accuracy(),
                own.attention.overall().accuracy() - neutral.attention.overall().accuracy());
  }
}

}  // namespace h2rat_eval
