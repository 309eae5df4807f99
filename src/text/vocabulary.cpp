// Vocabulary: words in model order plus a byte-ordered index, so id() is a binary search over the model's own
// strings (no hashing, no allocation, deterministic).
#include "text/vocabulary.h"

#include <algorithm>
#include <cstdio>
#include <numeric>

#include "text/tokenizer.h"

namespace h2rat::text {
namespace {

constexpr std::string_view kPad = "<pad>";
constexpr std::string_view kUnk = "<unk>";

// A vocabulary word must be exactly one token that the tokenizer leaves unchanged, or the engine could
// never produce it ("don't", "Cup", "good-parts", a 40-byte word...).
bool is_normalised_token(std::string_view word) noexcept {
  Token tokens[2];
  const TokenizeResult r = tokenize(word, tokens, 2);
  return r.count == 1 && !r.truncated && word == tokens[0].text;
}

// Printable excerpt of a word for an error message (bytes outside ASCII shown as \xNN).
void excerpt(std::string_view word, char* out, std::size_t size) noexcept {
  std::size_t k = 0;
  for (char ch : word) {
    const auto c = static_cast<unsigned char>(ch);
    if (k + 5 >= size) break;
    if (c >= 0x20 && c < 0x7F) {
      out[k++] = static_cast<char>(c);
    } else {
      std::snprintf(out + k, size - k, "\\x%02X", c);
      k += 4;
    }
  }
  out[k] = '\0';
}

}  // namespace

Status Vocabulary::assign(std::vector<std::string> words) {
  if (words.size() < 2 || words[0] != kPad || words[1] != kUnk) {
    return Status::Error(StatusCode::bad_model, "vocabulary must start with \"<pad>\", \"<unk>\" (it has %zu words)",
                         words.size());
  }
  if (words.size() > static_cast<std::size_t>(INT32_MAX)) {
    return Status::Error(StatusCode::bad_model, "vocabulary has too many words (%zu)", words.size());
  }
  char shown[64];
  for (std::size_t k = 2; k < words.size(); ++k) {
    if (words[k].empty()) return Status::Error(StatusCode::bad_model, "vocabulary word %zu is empty", k);
    if (!is_normalised_token(words[k])) {
      excerpt(words[k], shown, sizeof(shown));
      return Status::Error(StatusCode::bad_model,
                           "vocabulary word %zu \"%s\" is not a normalised token (docs/tokenizer.md)", k, shown);
    }
  }
  std::vector<std::int32_t> sorted(words.size());
  std::iota(sorted.begin(), sorted.end(), 0);
  std::sort(sorted.begin(), sorted.end(), [&](std::int32_t a, std::int32_t b) { return words[a] < words[b]; });
  for (std::size_t k = 1; k < sorted.size(); ++k) {
    if (words[sorted[k - 1]] == words[sorted[k]]) {
      excerpt(words[sorted[k]], shown, sizeof(shown));
      const auto first = std::min(sorted[k - 1], sorted[k]);
      const auto second = std::max(sorted[k - 1], sorted[k]);
      return Status::Error(StatusCode::bad_model, "vocabulary word \"%s\" appears twice (at %d and %d)", shown,
                           static_cast<int>(first), static_cast<int>(second));
    }
  }
  words_ = std::move(words);
  sorted_ = std::move(sorted);
  return Status::Ok();
}

int Vocabulary::id(std::string_view word) const noexcept {
  // std::string comparison is byte-wise (char_traits<char> compares as unsigned char), as in assign().
  const auto it = std::lower_bound(sorted_.begin(), sorted_.end(), word,
                                   [&](std::int32_t index, std::string_view w) { return words_[index] < w; });
  if (it != sorted_.end() && words_[*it] == word) {
    // Tokens never spell "<pad>" or "<unk>" (angle brackets separate words), but a caller's string might.
    return *it;
  }
  return kUnkId;
}

int Vocabulary::lookup(Token* tokens, int count) const noexcept {
  int unknown = 0;
  for (int k = 0; k < count; ++k) {
    tokens[k].id = id(tokens[k].text);
    tokens[k].unknown = tokens[k].id == kUnkId;
    unknown += tokens[k].unknown ? 1 : 0;
  }
  return unknown;
}

}  // namespace h2rat::text
