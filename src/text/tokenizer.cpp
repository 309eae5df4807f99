// Reminder tokenizer (rules: docs/tokenizer.md). A single pass over the bytes with a strict UTF-8 decoder;
// words are split at apostrophes into segments, contractions are expanded, and each emitted piece is
// lower-cased straight into the caller's Token[]: no allocation, no locale, no exceptions.
// The Python twin (tools/h2rat_py/text.py) implements the same state machine; keep the tables identical.
#include "text/tokenizer.h"

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace h2rat::text {
namespace {

enum class CharClass : std::uint8_t { separator, letter, digit, apostrophe };

struct CodePoint {
  std::int32_t value;  // -1: invalid or incomplete UTF-8
  int length;          // bytes consumed (1 for an invalid sequence, so decoding resynchronises at once)
};

struct Range {
  std::uint32_t first, last;
};

// Non-ASCII code points that separate words; every other valid non-ASCII code point is a letter.
// Same table as _SEPARATOR_RANGES in tools/h2rat_py/text.py.
constexpr Range kSeparatorRanges[] = {
    {0x0080, 0x00BF},    // C1 controls, NBSP, Latin-1 punctuation and symbols
    {0x00D7, 0x00D7},    // multiplication sign
    {0x00F7, 0x00F7},    // division sign
    {0x2000, 0x2018},    // General Punctuation up to the left single quote (U+2019 is an apostrophe)
    {0x201A, 0x206F},    // the rest of General Punctuation: quotes, bullets, ellipsis, separators, bidi marks
    {0x20A0, 0x20CF},    // currency signs
    {0x2190, 0x2BFF},    // arrows, math operators, technical, box drawing, shapes, misc symbols, dingbats
    {0x2E00, 0x2E7F},    // supplemental punctuation
    {0x3000, 0x303F},    // CJK symbols and punctuation
    {0xFE00, 0xFE0F},    // variation selectors
    {0xFE10, 0xFE1F},    // vertical forms
    {0xFE30, 0xFE6F},    // CJK compatibility forms, small form variants
    {0xFEFF, 0xFEFF},    // byte order mark
    {0xFF00, 0xFF0F},    // fullwidth ASCII punctuation
    {0xFF1A, 0xFF20},
    {0xFF3B, 0xFF40},
    {0xFF5B, 0xFF65},
    {0xFFF0, 0xFFFF},    // specials, including U+FFFD
    {0x1F000, 0x1FAFF},  // emoji and pictographs
    {0xE0000, 0xE007F},  // tags
    {0xE0100, 0xE01EF},  // variation selectors supplement
};

struct Expansion {
  std::string_view from;
  std::string_view to[3];  // empty entries unused
};

// Clitics after an inner apostrophe ("you're" -> "you" "are"); "'t" and "'s" have their own rules.
constexpr Expansion kClitics[] = {
    {"re", {"are"}}, {"m", {"am"}}, {"ll", {"will"}}, {"ve", {"have"}}, {"d", {"would"}},
};
// Words before "'s" that make it "is"; after any other word "'s" is a possessive and dropped.
constexpr std::string_view kIsWords[] = {"it",    "that", "this", "there", "here", "he",  "she",
                                         "what",  "where", "who", "how",   "when", "why"};
// Irregular stems of "n't" ("can't" = "ca" + "n't").
constexpr Expansion kNotStems[] = {
    {"ca", {"can"}}, {"wo", {"will"}}, {"sha", {"shall"}}, {"ai", {"is"}},
};
// Whole pieces replaced by canonical words (spoken forms; contractions typed without their apostrophe where
// that spelling is not a common word itself).
constexpr Expansion kColloquial[] = {
    {"gonna", {"going", "to"}},     {"wanna", {"want", "to"}},      {"gotta", {"got", "to"}},
    {"gimme", {"give", "me"}},      {"lemme", {"let", "me"}},       {"kinda", {"kind", "of"}},
    {"sorta", {"sort", "of"}},      {"outta", {"out", "of"}},       {"dunno", {"do", "not", "know"}},
    {"cannot", {"can", "not"}},     {"dont", {"do", "not"}},        {"doesnt", {"does", "not"}},
    {"didnt", {"did", "not"}},      {"isnt", {"is", "not"}},        {"arent", {"are", "not"}},
    {"wasnt", {"was", "not"}},      {"werent", {"were", "not"}},    {"havent", {"have", "not"}},
    {"hasnt", {"has", "not"}},      {"hadnt", {"had", "not"}},      {"shouldnt", {"should", "not"}},
    {"couldnt", {"could", "not"}},  {"wouldnt", {"would", "not"}},  {"mustnt", {"must", "not"}},
    {"youre", {"you", "are"}},      {"theyre", {"they", "are"}},    {"thats", {"that", "is"}},
    {"theres", {"there", "is"}},    {"whats", {"what", "is"}},      {"im", {"i", "am"}},
    {"ive", {"i", "have"}},         {"youve", {"you", "have"}},     {"youll", {"you", "will"}},
};
// Longest key of any table above: a piece longer than this cannot match, so it is never lower-cased whole.
constexpr std::size_t kLongestKey = 8;

CodePoint decode(const unsigned char* s, std::size_t n, std::size_t i) noexcept {
  const unsigned c = s[i];
  if (c < 0x80) return {static_cast<std::int32_t>(c), 1};
  int need = 0;
  std::uint32_t cp = 0;
  unsigned lo = 0x80, hi = 0xBF;  // allowed range of the second byte (Unicode Table 3-7)
  if (c >= 0xC2 && c <= 0xDF) {
    need = 1;
    cp = c & 0x1F;
  } else if (c >= 0xE0 && c <= 0xEF) {
    need = 2;
    cp = c & 0x0F;
    if (c == 0xE0) lo = 0xA0;  // overlong
    if (c == 0xED) hi = 0x9F;  // surrogates
  } else if (c >= 0xF0 && c <= 0xF4) {
    need = 3;
    cp = c & 0x07;
    if (c == 0xF0) lo = 0x90;  // overlong
    if (c == 0xF4) hi = 0x8F;  // above U+10FFFF
  } else {
    return {-1, 1};
  }
  if (i + need >= n) return {-1, 1};
  for (int k = 1; k <= need; ++k) {
    const unsigned t = s[i + k];
    if (k == 1 ? (t < lo || t > hi) : (t < 0x80 || t > 0xBF)) return {-1, 1};
    cp = (cp << 6) | (t & 0x3F);
  }
  return {static_cast<std::int32_t>(cp), need + 1};
}

CharClass classify(std::int32_t cp) noexcept {
  if (cp < 0) return CharClass::separator;
  if (cp < 0x80) {
    if ((cp >= 'a' && cp <= 'z') || (cp >= 'A' && cp <= 'Z')) return CharClass::letter;
    if (cp >= '0' && cp <= '9') return CharClass::digit;
    return cp == '\'' ? CharClass::apostrophe : CharClass::separator;
  }
  if (cp == 0x2019 || cp == 0x02BC) return CharClass::apostrophe;
  const auto u = static_cast<std::uint32_t>(cp);
  for (const Range& r : kSeparatorRanges) {
    if (u >= r.first && u <= r.last) return CharClass::separator;
  }
  return CharClass::letter;
}

CharClass class_at(const unsigned char* s, std::size_t n, std::size_t i, int* length = nullptr) noexcept {
  const CodePoint cp = decode(s, n, i);
  if (length) *length = cp.length;
  return classify(cp.value);
}

// Lower-cases ASCII A-Z and Latin-1 U+00C0-U+00DE (except U+00D7) in place; the byte length never changes.
void lower_in_place(char* p, std::size_t n) noexcept {
  for (std::size_t k = 0; k < n; ++k) {
    const auto c = static_cast<unsigned char>(p[k]);
    if (c >= 'A' && c <= 'Z') {
      p[k] = static_cast<char>(c + 0x20);
    } else if (c == 0xC3 && k + 1 < n) {
      const auto t = static_cast<unsigned char>(p[k + 1]);
      if (t >= 0x80 && t <= 0x9E && t != 0x97) p[k + 1] = static_cast<char>(t + 0x20);
    }
  }
}

int sequence_length(unsigned char lead) noexcept { return lead < 0x80 ? 1 : lead < 0xE0 ? 2 : lead < 0xF0 ? 3 : 4; }

// A piece of the input: valid UTF-8 letters or digits, not yet lower-cased.
struct Piece {
  const unsigned char* data = nullptr;
  std::size_t size = 0;
};

// Lower-cased copy of a short piece for table look-ups ("" when too long to match any key).
struct SmallLower {
  char text[kLongestKey + 1] = {};
  std::size_t size = 0;
  explicit SmallLower(Piece p) noexcept {
    if (p.size > kLongestKey) return;
    std::memcpy(text, p.data, p.size);
    size = p.size;
    lower_in_place(text, size);
  }
  std::string_view view() const noexcept { return {text, size}; }
};

const Expansion* find(const Expansion* table, std::size_t count, std::string_view key) noexcept {
  for (std::size_t k = 0; k < count; ++k) {
    if (table[k].from == key) return &table[k];
  }
  return nullptr;
}

template <std::size_t N>
const Expansion* find(const Expansion (&table)[N], std::string_view key) noexcept {
  return key.empty() ? nullptr : find(table, N, key);
}

class Emitter {
 public:
  Emitter(Token* out, int capacity) noexcept : out_(out), capacity_(out ? (capacity > 0 ? capacity : 0) : 0) {}

  bool full() const noexcept { return truncated_; }
  TokenizeResult result() const noexcept { return {count_, truncated_, 0}; }

  // Emits an already-normalised word (from a table).
  void word(std::string_view w) noexcept {
    Token* t = next();
    if (!t) return;
    std::memcpy(t->text, w.data(), w.size());
  }

  // Emits one piece of the input: a table expansion, or the piece lower-cased and cut to kMaxTokenBytes.
  void piece(Piece p) noexcept {
    const SmallLower lower(p);
    if (const Expansion* e = find(kColloquial, lower.view())) {
      expansion(*e);
      return;
    }
    std::size_t cut = 0;
    while (cut < p.size) {
      const std::size_t len = static_cast<std::size_t>(sequence_length(p.data[cut]));
      if (cut + len > static_cast<std::size_t>(kMaxTokenBytes)) break;
      cut += len;
    }
    Token* t = next();
    if (!t) return;
    std::memcpy(t->text, p.data, cut);
    lower_in_place(t->text, cut);
  }

  void expansion(const Expansion& e) noexcept {
    for (std::string_view w : e.to) {
      if (!w.empty()) word(w);
    }
  }

 private:
  // The next free token, cleared; nullptr (and truncated) when the capacity is used up.
  Token* next() noexcept {
    if (truncated_) return nullptr;
    if (count_ >= capacity_) {
      truncated_ = true;
      return nullptr;
    }
    Token* t = &out_[count_++];
    std::memset(t->text, 0, sizeof(t->text));
    t->id = 0;
    t->unknown = false;
    return t;
  }

  Token* out_;
  int capacity_;
  int count_ = 0;
  bool truncated_ = false;
};

bool equals_lower(Piece p, std::string_view word) noexcept { return p.size == word.size() && SmallLower(p).view() == word; }

bool is_in(Piece p, const std::string_view* words, std::size_t count) noexcept {
  const SmallLower lower(p);
  if (lower.size == 0) return false;
  for (std::size_t k = 0; k < count; ++k) {
    if (words[k] == lower.view()) return true;
  }
  return false;
}

// Walks the apostrophe-separated segments of one word, starting at a letter.
class SegmentReader {
 public:
  SegmentReader(const unsigned char* s, std::size_t n, std::size_t start) noexcept : s_(s), n_(n), pos_(start) {}

  // The next segment, or false at the end of the word; end() is then the first byte after the word.
  bool next(Piece& out) noexcept {
    if (done_) return false;
    const std::size_t start = pos_;
    std::size_t j = pos_;
    int len = 0;
    while (j < n_ && class_at(s_, n_, j, &len) == CharClass::letter) j += static_cast<std::size_t>(len);
    out = {s_ + start, j - start};
    // An apostrophe continues the word only between two letters.
    if (j < n_ && class_at(s_, n_, j, &len) == CharClass::apostrophe) {
      const std::size_t after = j + static_cast<std::size_t>(len);
      if (after < n_ && class_at(s_, n_, after) == CharClass::letter) {
        pos_ = after;
        return true;
      }
    }
    pos_ = j;
    done_ = true;
    return true;
  }

  std::size_t end() const noexcept { return pos_; }

 private:
  const unsigned char* s_;
  std::size_t n_;
  std::size_t pos_;
  bool done_ = false;
};

bool ends_with_n(Piece p) noexcept { return p.size >= 2 && (p.data[p.size - 1] == 'n' || p.data[p.size - 1] == 'N'); }

// Emits the tokens of the word starting at `start`; returns the index just after it.
std::size_t word(const unsigned char* s, std::size_t n, std::size_t start, Emitter& emit) noexcept {
  SegmentReader reader(s, n, start);
  Piece previous, current, following;
  bool has_current = reader.next(current);
  bool has_following = has_current && reader.next(following);
  bool first = true;
  bool previous_had_not = false;
  while (has_current && !emit.full()) {
    const bool not_follows = has_following && equals_lower(following, "t") && ends_with_n(current);
    bool body = false;
    if (first) {
      body = true;
    } else if (equals_lower(current, "t") && previous_had_not) {
      emit.word("not");
    } else if (equals_lower(current, "s")) {
      if (is_in(previous, kIsWords, sizeof(kIsWords) / sizeof(kIsWords[0]))) {
        emit.word("is");
      } else if (equals_lower(previous, "let")) {
        emit.word("us");
      }  // otherwise a possessive: dropped
    } else if (const Expansion* clitic = find(kClitics, SmallLower(current).view())) {
      emit.expansion(*clitic);
    } else {
      body = true;
    }
    if (body) {
      Piece stem = current;
      if (not_follows) {
        --stem.size;
        if (const Expansion* irregular = find(kNotStems, SmallLower(stem).view())) {
          emit.expansion(*irregular);
          stem.size = 0;
        }
      }
      if (stem.size) emit.piece(stem);
    }
    previous_had_not = not_follows;
    first = false;
    previous = current;
    current = following;
    has_current = has_following;
    has_following = has_current && reader.next(following);
  }
  // Stopped early (capacity used up): skip the rest of the word.
  while (reader.next(following)) {
  }
  return reader.end();
}

// Bytes that do not decode as UTF-8 (each one a separator to the tokenizer): counted over the whole input,
// even past a truncation, so a caller can say that its text was damaged.
int count_invalid_bytes(const unsigned char* s, std::size_t n) noexcept {
  int invalid = 0;
  for (std::size_t i = 0; i < n;) {
    const CodePoint cp = decode(s, n, i);
    if (cp.value < 0) ++invalid;
    i += static_cast<std::size_t>(cp.length);
  }
  return invalid;
}

}  // namespace

TokenizeResult tokenize(std::string_view reminder, Token* out, int capacity) noexcept {
  const auto* s = reinterpret_cast<const unsigned char*>(reminder.data());
  const std::size_t n = reminder.size();
  Emitter emit(out, capacity);
  std::size_t i = 0;
  while (i < n && !emit.full()) {
    int len = 0;
    const CharClass c = class_at(s, n, i, &len);
    if (c == CharClass::digit) {
      std::size_t j = i;
      while (j < n && s[j] >= '0' && s[j] <= '9') ++j;
      emit.piece({s + i, j - i});
      i = j;
    } else if (c == CharClass::letter) {
      i = word(s, n, i, emit);
    } else {
      i += static_cast<std::size_t>(len);
    }
  }
  TokenizeResult result = emit.result();
  result.invalid_bytes = count_invalid_bytes(s, n);
  return result;
}

}  // namespace h2rat::text
