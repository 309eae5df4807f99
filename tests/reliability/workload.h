// The reliability workload shared by the concurrency test and the determinism helper: a seeded model (with a
// correction table, so that part of assess() runs too), seeded feature frames with entity labels, and 10,000
// reminders drawn from a fixed word list (known and unknown words, contractions, punctuation, invalid UTF-8,
// reminders past the token limit). Everything is a pure function of fixed seeds.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "../core/model_builder.h"
#include "h2rat/h2rat.h"

namespace h2rat::reliability {

constexpr int kReminderCount = 10000;
constexpr int kFrameCount = 6;

inline const std::vector<std::string>& workload_words() {
  static const std::vector<std::string> words = {
      "<pad>", "<unk>", "your", "the",   "cup",    "gripper", "fingers", "will", "close",  "around", "that",
      "too",   "high",  "low",  "left",  "right",  "gear",    "bowl",    "put",   "it",     "on",     "not",
      "in",    "front", "of",   "grab",  "handle", "arm",     "is",      "wrong", "place",  "rotate", "turn",
      "open",  "hand",  "over", "there", "are", "do",   "move",    "table", "bin",    "belt",   "away"};
  return words;
}

inline std::shared_ptr<const Model> workload_model(Recurrent recurrent = Recurrent::fp32) {
  ModelDims dims;
  dims.vocab_size = static_cast<int>(workload_words().size());
  dims.embed_dim = 24;
  dims.hidden_dim = 48;
  dims.attention_dim = 32;
  testing::ModelSpec spec = testing::random_model(dims, 2024, workload_words());
  // Two entities, three corrections; each row sums to 1 (the loader checks it).
  spec.metadata["h2rat.correction_table"] =
      R"({"entities":["cup","gear"],"corrections":["open","lower","rotate"],"probabilities":[)"
      R"([[0.2,0.5,0.3],[0.1,0.1,0.8]],[[0.6,0.2,0.2],[0.3,0.3,0.4]],)"
      R"([[0.25,0.25,0.5],[0.5,0.25,0.25]],[[0.1,0.8,0.1],[0.4,0.4,0.2]]]})";
  const std::vector<std::uint8_t> bytes = spec.bytes();
  std::shared_ptr<const Model> model;
  LoadOptions options;
  options.recurrent = recurrent;
  const Status st = Model::load_from_memory(bytes.data(), bytes.size(), model, options);
  if (!st) std::fprintf(stderr, "reliability workload: the model does not load: %s\n", st.message());
  return model;
}

inline std::vector<std::vector<float>> workload_features() {
  std::vector<std::vector<float>> frames;
  for (int i = 0; i < kFrameCount; ++i) frames.push_back(testing::random_features(500 + i));
  return frames;
}

// Entity labels per frame: -1 (none), 0 or 1, seeded.
inline std::array<std::int16_t, kNumRegions> workload_entities(int frame) {
  std::mt19937 rng(900 + frame);
  std::array<std::int16_t, kNumRegions> e{};
  for (auto& v : e) v = static_cast<std::int16_t>(static_cast<int>(rng() % 3) - 1);
  return e;
}

inline std::vector<std::string> workload_reminders() {
  static const char* extras[] = {"zorp", "blix", "Cup!", "GEAR,", "...", " ", "\xff\xfe", "caf\xc3\xa9",
                                 "12", "?!", "won't", "you're", "don't", "it's", "qwertyuiopasdfghjklzxcvbnmqwertyuiop"};
  const std::vector<std::string>& words = workload_words();
  std::mt19937 rng(77);
  std::vector<std::string> out;
  out.reserve(kReminderCount);
  while (static_cast<int>(out.size()) < kReminderCount) {
    const int n = 1 + static_cast<int>(rng() % 40);  // up to 40 words: some pass the 32-token limit
    std::string r;
    int real_words = 0;
    for (int i = 0; i < n; ++i) {
      if (!r.empty()) r += (rng() % 5 == 0) ? "  " : " ";
      if (rng() % 6 == 0) {
        r += extras[rng() % (sizeof(extras) / sizeof(extras[0]))];
      } else {
        r += words[2 + rng() % (words.size() - 2)];
        ++real_words;
      }
    }
    if (real_words == 0) r += " cup";  // every reminder has a word (wordless ones are an error case)
    out.push_back(std::move(r));
  }
  return out;
}

// Reminder i is assessed on frame frame_of(i): the frames mix over the sequence.
inline int frame_of(int i) { return (i * 7 + i / 13) % kFrameCount; }

// Every field of an Assessment, byte for byte (field by field: the struct itself has padding).
inline bool same_bits(const Assessment& a, const Assessment& b) {
  auto eq = [](const auto& x, const auto& y) { return std::memcmp(&x, &y, sizeof(x)) == 0; };
  if (!(eq(a.type, b.type) && eq(a.probabilities, b.probabilities) && eq(a.attention_layer1, b.attention_layer1) &&
        eq(a.attention, b.attention) && eq(a.focus, b.focus) && eq(a.focus_count, b.focus_count) &&
        eq(a.token_count, b.token_count) && eq(a.unknown_count, b.unknown_count) && eq(a.truncated, b.truncated) &&
        eq(a.border, b.border) && eq(a.attended_entity, b.attended_entity) && eq(a.correction, b.correction) &&
        eq(a.correction_probability, b.correction_probability)))
    return false;
  for (int t = 0; t < kMaxTokens; ++t)
    if (!eq(a.tokens[t].text, b.tokens[t].text) || !eq(a.tokens[t].id, b.tokens[t].id) ||
        !eq(a.tokens[t].unknown, b.tokens[t].unknown))
      return false;
  return true;
}

// FNV-1a over the same fields same_bits() compares: one number that changes with any bit of any answer.
class Digest {
 public:
  void add(const Assessment& a) {
    bytes(&a.type, sizeof(a.type));
    bytes(&a.probabilities, sizeof(a.probabilities));
    bytes(&a.attention_layer1, sizeof(a.attention_layer1));
    bytes(&a.attention, sizeof(a.attention));
    bytes(&a.focus, sizeof(a.focus));
    for (const int* v : {&a.focus_count, &a.token_count, &a.unknown_count, &a.border, &a.attended_entity,
                         &a.correction})
      bytes(v, sizeof(*v));
    bytes(&a.truncated, sizeof(a.truncated));
    bytes(&a.correction_probability, sizeof(a.correction_probability));
    for (int t = 0; t < kMaxTokens; ++t) {
      bytes(a.tokens[t].text, sizeof(a.tokens[t].text));
      bytes(&a.tokens[t].id, sizeof(a.tokens[t].id));
      bytes(&a.tokens[t].unknown, sizeof(a.tokens[t].unknown));
    }
  }
  std::uint64_t value() const { return h_; }

 private:
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h_ = (h_ ^ c[i]) * 1099511628211ull;
  }
  std::uint64_t h_ = 14695981039346656037ull;
};

}  // namespace h2rat::reliability
