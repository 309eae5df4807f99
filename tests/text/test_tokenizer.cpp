// The C++ tokenizer against the shared vectors (tokenizer_cases.tsv, also checked by test_text_py.py), plus
// properties on random bytes and the promise that tokenize() never allocates.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "text/tokenizer.h"
#include "tokenizer_cases.h"

namespace {

// Counts every heap allocation of the process while `counting` is set.
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};

}  // namespace

// GCC 12 flags free() in a replaced operator delete as a mismatch with new-expressions it inlined; here the
// pair is consistent (malloc/free) by construction.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  if (counting) ++allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace {

using h2rat::Token;
using h2rat::text::tokenize;
using h2rat::text::TokenizeResult;

std::vector<std::string> texts(const Token* tokens, int count) {
  std::vector<std::string> out;
  for (int k = 0; k < count; ++k) out.emplace_back(tokens[k].text);
  return out;
}

// Strict UTF-8 check written independently of the tokenizer's decoder.
bool valid_utf8(const std::string& s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t n = 0;
    std::uint32_t cp = 0, min = 0;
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

TEST(Tokenizer, SharedVectors) {
  const auto cases = h2rat::test::load_tokenizer_cases(std::string(H2RAT_TEST_DIR) + "/tokenizer_cases.tsv");
  ASSERT_GT(cases.size(), 190u);
  for (const auto& c : cases) {
    std::vector<Token> out(static_cast<std::size_t>(c.capacity) + 1);
    const TokenizeResult r = tokenize(c.input, out.data(), c.capacity);
    EXPECT_EQ(texts(out.data(), r.count), c.tokens) << "tokenizer_cases.tsv line " << c.line;
    EXPECT_EQ(r.truncated, c.truncated) << "tokenizer_cases.tsv line " << c.line;
  }
}

TEST(Tokenizer, WritesNothingPastCapacity) {
  Token out[4];
  std::strcpy(out[3].text, "keep");
  out[3].id = 77;
  const TokenizeResult r = tokenize("one two three four five", out, 3);
  EXPECT_EQ(r.count, 3);
  EXPECT_TRUE(r.truncated);
  EXPECT_STREQ(out[3].text, "keep");
  EXPECT_EQ(out[3].id, 77);
}

TEST(Tokenizer, NullOutputOrNegativeCapacityWritesNothing) {
  TokenizeResult r = tokenize("cup", nullptr, 5);
  EXPECT_EQ(r.count, 0);
  EXPECT_TRUE(r.truncated);
  Token out[1];
  r = tokenize("cup", out, -3);
  EXPECT_EQ(r.count, 0);
  EXPECT_TRUE(r.truncated);
  r = tokenize(std::string_view(), out, 1);
  EXPECT_EQ(r.count, 0);
  EXPECT_FALSE(r.truncated);
}

TEST(Tokenizer, ClearsStaleTokenContents) {
  Token out[2];
  std::memset(out[0].text, 'x', sizeof(out[0].text) - 1);
  out[0].id = 5;
  out[0].unknown = true;
  tokenize("ab", out, 2);
  EXPECT_STREQ(out[0].text, "ab");
  for (std::size_t k = 2; k < sizeof(out[0].text); ++k) EXPECT_EQ(out[0].text[k], '\0');
  EXPECT_EQ(out[0].id, 0);
  EXPECT_FALSE(out[0].unknown);
}

TEST(Tokenizer, RandomBytesKeepTheInvariants) {
  std::mt19937 rng(20261214);
  const std::string alphabet = "aZ'- .9\x00\xc3\xa9\x89\xe2\x80\x99\xf0\x9f\x98\xac\xed\xa0\xff";
  std::vector<Token> out(h2rat::kMaxTokens);
  std::vector<Token> again(2);
  for (int iteration = 0; iteration < 30000; ++iteration) {
    std::string input(rng() % 300, '\0');
    const bool from_alphabet = rng() % 2 == 0;
    for (char& ch : input) {
      ch = from_alphabet ? alphabet[rng() % alphabet.size()] : static_cast<char>(rng() & 0xFF);
    }
    const int capacity = static_cast<int>(rng() % (h2rat::kMaxTokens + 1));
    const TokenizeResult r = tokenize(input, out.data(), capacity);
    ASSERT_GE(r.count, 0);
    ASSERT_LE(r.count, capacity);
    if (r.truncated) {
      ASSERT_EQ(r.count, capacity);
    }
    for (int k = 0; k < r.count; ++k) {
      const std::string token = out[k].text;
      ASSERT_FALSE(token.empty());
      ASSERT_LE(token.size(), static_cast<std::size_t>(h2rat::kMaxTokenBytes));
      ASSERT_TRUE(valid_utf8(token));
      // Tokens are fixed points of the tokenizer (so they are valid vocabulary words).
      const TokenizeResult one = tokenize(token, again.data(), 2);
      ASSERT_EQ(one.count, 1);
      ASSERT_FALSE(one.truncated);
      ASSERT_EQ(token, again[0].text);
    }
  }
}

TEST(Tokenizer, LongInputsAreLinearAndBounded) {
  // 10,000-character reminders of several shapes: one huge word, a contraction chain, separators only.
  const std::string shapes[] = {std::string(10000, 'a'), [] {
                                  std::string s;
                                  while (s.size() < 10000) s += "n't";
                                  return "do" + s;
                                }(),
                                std::string(10000, '\''), std::string(10000, '\xff'), [] {
                                  std::string s;
                                  while (s.size() < 10000) s += "it's ";
                                  return s;
                                }()};
  Token out[h2rat::kMaxTokens];
  for (const std::string& s : shapes) {
    const TokenizeResult r = tokenize(s, out, h2rat::kMaxTokens);
    EXPECT_LE(r.count, h2rat::kMaxTokens);
  }
  EXPECT_TRUE(tokenize(shapes[4], out, h2rat::kMaxTokens).truncated);
  EXPECT_EQ(texts(out, 2), (std::vector<std::string>{"it", "is"}));
}

TEST(Tokenizer, DoesNotAllocate) {
  Token out[h2rat::kMaxTokens];
  const std::string inputs[] = {"Whoa, you're gonna spill the water. Don't! It's the man's cup.",
                                std::string(5000, 'x'), "caf\xC3\x89 \xFF\x00 \xF0\x9F\x98\xAC"};
  allocations = 0;
  counting = true;
  int total = 0;
  for (const std::string& s : inputs) total += tokenize(s, out, h2rat::kMaxTokens).count;
  counting = false;
  EXPECT_EQ(allocations.load(), 0);
  EXPECT_GT(total, 10);
}

}  // namespace
