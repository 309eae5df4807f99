// The model's vocabulary: index 0 is <pad>, index 1 is <unk>; lookups allocate nothing.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "h2rat/h2rat.h"
#include "h2rat/status.h"

namespace h2rat::text {

constexpr int kPadId = 0;
constexpr int kUnkId = 1;

class Vocabulary {
 public:
  // Fails (bad_model) on duplicates, empty words, a list that does not start with <pad>, <unk>, or a word that
  // is not a normalised token (text::tokenize(word) must give exactly [word]).
  Status assign(std::vector<std::string> words);
  // Index of the word, or kUnkId. noexcept and allocation-free.
  int id(std::string_view word) const noexcept;
  // Sets id and unknown of tokens[0..count) (from text::tokenize); returns how many are unknown.
  int lookup(Token* tokens, int count) const noexcept;
  int size() const noexcept { return static_cast<int>(words_.size()); }
  const std::vector<std::string>& words() const noexcept { return words_; }

 private:
  std::vector<std::string> words_;
  std::vector<std::int32_t> sorted_;  // indices of words_ in byte order, for binary search
};

}  // namespace h2rat::text
