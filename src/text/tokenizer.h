// Reminder tokenizer: spoken-style English -> normalised lower-case words. The rules are specified in
// docs/tokenizer.md and shared, as test vectors (tests/text/tokenizer_cases.tsv), with the Python
// implementation in tools/h2rat_py/text.py that the trainer uses: both must give the same tokens.
#pragma once

#include <string_view>

#include "h2rat/h2rat.h"

namespace h2rat::text {

struct TokenizeResult {
  int count = 0;           // tokens written
  bool truncated = false;  // more tokens than capacity
  int invalid_bytes = 0;   // bytes of the whole input that are not valid UTF-8 (read as separators)
};

// Writes at most `capacity` tokens into out[]: Token::text (NUL-filled after the word), with id reset to 0 and
// unknown to false (Vocabulary::lookup sets them). Any bytes are accepted: invalid UTF-8, NUL and control bytes
// are separators. out == nullptr or capacity <= 0 writes nothing (truncated tells whether there were tokens).
// Allocates nothing, throws nothing, no locale; linear in the input length.
TokenizeResult tokenize(std::string_view reminder, Token* out, int capacity) noexcept;

}  // namespace h2rat::text
