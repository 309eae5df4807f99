// Fuzz target: the reminder tokenizer and the vocabulary (lookup, and assign() on hostile word lists).
// Besides the sanitizers it checks the documented guarantees (docs/tokenizer.md section 8) and aborts on any
// violation, so a wrong answer is a finding just like a crash.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "text/tokenizer.h"
#include "text/vocabulary.h"

namespace {

void require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz_tokenizer: violated: %s\n", what);
    std::abort();
  }
}

bool valid_utf8(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t n;
    std::uint32_t cp, min;
    if (c < 0x80) { ++i; continue; }
    if ((c & 0xE0) == 0xC0) { n = 1; cp = c & 0x1F; min = 0x80; }
    else if ((c & 0xF0) == 0xE0) { n = 2; cp = c & 0x0F; min = 0x800; }
    else if ((c & 0xF8) == 0xF0) { n = 3; cp = c & 0x07; min = 0x10000; }
    else return false;
    if (i + n >= s.size()) return false;
    for (std::size_t k = 1; k <= n; ++k) {
      const auto t = static_cast<unsigned char>(s[i + k]);
      if ((t & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (t & 0x3F);
    }
    if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += n + 1;
  }
  return true;
}

const h2rat::text::Vocabulary& vocabulary() {
  static const h2rat::text::Vocabulary v = [] {
    h2rat::text::Vocabulary built;
    const h2rat::Status st = built.assign({"<pad>", "<unk>", "grab", "the", "cup", "do", "not", "push", "it",
                                           "is", "going", "to", "café", "90", "日本語", "zzzzzzzzzzzzzzzzzzzzzzzzzzzzzzz"});
    require(st.ok(), "the fixed vocabulary is valid");
    return built;
  }();
  return v;
}

void check_tokens(std::string_view input, int capacity) {
  h2rat::Token tokens[h2rat::kMaxTokens + 1];
  const h2rat::text::TokenizeResult r = h2rat::text::tokenize(input, tokens, capacity);
  require(r.count >= 0 && r.count <= capacity, "0 <= count <= capacity");
  require(!r.truncated || r.count == capacity, "truncated implies count == capacity");
  const h2rat::text::Vocabulary& v = vocabulary();
  for (int k = 0; k < r.count; ++k) {
    const std::string_view t = tokens[k].text;
    require(!t.empty(), "token not empty");
    require(t.size() <= static_cast<std::size_t>(h2rat::kMaxTokenBytes), "token <= 31 bytes");
    require(valid_utf8(t), "token is valid UTF-8");
    h2rat::Token again[2];
    const h2rat::text::TokenizeResult one = h2rat::text::tokenize(t, again, 2);
    require(one.count == 1 && !one.truncated && t == again[0].text, "token is a fixed point");
    const int id = v.id(t);
    require(id >= 0 && id < v.size(), "id in range");
    require(id == h2rat::text::kUnkId || v.words()[static_cast<std::size_t>(id)] == t, "id names the token");
  }
  const int unknown = v.lookup(tokens, r.count);
  require(unknown >= 0 && unknown <= r.count, "unknown count in range");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  check_tokens(input, h2rat::kMaxTokens);
  check_tokens(input, 3);

  // The same bytes as a word list (one word per line) for Vocabulary::assign: any list must either be
  // rejected with a message or give back every word at its own index.
  if (size < 4096) {
    std::vector<std::string> words = {"<pad>", "<unk>"};
    std::size_t start = 0;
    for (std::size_t i = 0; i <= size; ++i) {
      if (i == size || data[i] == '\n') {
        words.emplace_back(input.substr(start, i - start));
        start = i + 1;
      }
    }
    h2rat::text::Vocabulary v;
    const h2rat::Status st = v.assign(words);
    if (st.ok()) {
      for (std::size_t k = 0; k < words.size(); ++k) {
        require(v.id(words[k]) == static_cast<int>(k), "assigned word found at its index");
      }
    } else {
      require(st.message()[0] != '\0', "rejection has a message");
    }
  }
  return 0;
}
