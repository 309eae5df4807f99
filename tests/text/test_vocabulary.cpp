// Vocabulary: validation in assign(), binary-search lookup, and the allocation-free id() path.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "text/tokenizer.h"
#include "text/vocabulary.h"

namespace {

using h2rat::StatusCode;
using h2rat::text::kPadId;
using h2rat::text::kUnkId;
using h2rat::text::Vocabulary;

std::vector<std::string> with_specials(std::vector<std::string> words) {
  words.insert(words.begin(), {"<pad>", "<unk>"});
  return words;
}

TEST(Vocabulary, LooksUpEveryWordAndMapsTheRestToUnk) {
  Vocabulary v;
  const auto words = with_specials({"the", "cup", "grab", "zebra", "a", "café", "90", "日本語"});
  ASSERT_TRUE(v.assign(words)) << v.assign(words).message();
  EXPECT_EQ(v.size(), static_cast<int>(words.size()));
  for (std::size_t k = 0; k < words.size(); ++k) EXPECT_EQ(v.id(words[k]), static_cast<int>(k)) << words[k];
  for (const char* unknown : {"", "cups", "th", "thee", "Cup", "zzz", "\xff", "0"}) {
    EXPECT_EQ(v.id(unknown), kUnkId) << unknown;
  }
  EXPECT_EQ(v.id("<pad>"), kPadId);
}

TEST(Vocabulary, LargeRandomVocabulary) {
  std::mt19937 rng(7);
  std::vector<std::string> words;
  while (words.size() < 3000) {
    std::string w(1 + rng() % 12, 'a');
    for (char& c : w) c = static_cast<char>('a' + rng() % 26);
    if (std::find(words.begin(), words.end(), w) == words.end()) words.push_back(w);
  }
  Vocabulary v;
  const auto all = with_specials(words);
  ASSERT_TRUE(v.assign(all));
  for (std::size_t k = 0; k < all.size(); ++k) ASSERT_EQ(v.id(all[k]), static_cast<int>(k));
}

TEST(Vocabulary, LookupSetsIdsAndCountsUnknowns) {
  Vocabulary v;
  ASSERT_TRUE(v.assign(with_specials({"grab", "the", "cup", "not"})));
  h2rat::Token tokens[h2rat::kMaxTokens];
  const auto r = h2rat::text::tokenize("Don't grab the MUG", tokens, h2rat::kMaxTokens);
  ASSERT_EQ(r.count, 5);
  EXPECT_EQ(v.lookup(tokens, r.count), 2);  // "do" and "mug"
  EXPECT_TRUE(tokens[0].unknown);
  EXPECT_EQ(tokens[0].id, kUnkId);
  EXPECT_EQ(tokens[1].id, 5);
  EXPECT_FALSE(tokens[1].unknown);
  EXPECT_EQ(tokens[2].id, 2);
  EXPECT_EQ(tokens[3].id, 3);
  EXPECT_TRUE(tokens[4].unknown);
}

TEST(Vocabulary, RejectsInvalidLists) {
  const std::vector<std::vector<std::string>> bad = {
      {},
      {"<pad>"},
      {"<unk>", "<pad>", "cup"},
      {"cup", "<pad>", "<unk>"},
      with_specials({"cup", "mug", "cup"}),
      with_specials({"<pad>"}),
      with_specials({""}),
      with_specials({"Cup"}),
      with_specials({"don't"}),
      with_specials({"two words"}),
      with_specials({"good-parts"}),
      with_specials({"gonna"}),
      with_specials({"3rd"}),
      with_specials({std::string(32, 'x')}),
      with_specials({"caf\xC3"}),
      with_specials({std::string("a\0b", 3)}),
  };
  for (const auto& words : bad) {
    Vocabulary v;
    const h2rat::Status st = v.assign(words);
    EXPECT_FALSE(st) << (words.size() > 2 ? words.back() : "(short list)");
    EXPECT_EQ(st.code(), StatusCode::bad_model);
    EXPECT_GT(std::string(st.message()).size(), 10u);
  }
}

TEST(Vocabulary, DuplicateMessageNamesBothPositions) {
  Vocabulary v;
  const h2rat::Status st = v.assign(with_specials({"cup", "mug", "cup"}));
  ASSERT_FALSE(st);
  EXPECT_NE(std::string(st.message()).find("\"cup\""), std::string::npos) << st.message();
  EXPECT_NE(std::string(st.message()).find("2 and 4"), std::string::npos) << st.message();
}

TEST(Vocabulary, FailedAssignKeepsThePreviousWords) {
  Vocabulary v;
  ASSERT_TRUE(v.assign(with_specials({"cup"})));
  EXPECT_FALSE(v.assign(with_specials({"mug", "mug"})));
  EXPECT_EQ(v.id("cup"), 2);
  EXPECT_EQ(v.size(), 3);
}

TEST(Vocabulary, EmptyVocabularyAnswersUnk) {
  const Vocabulary v;
  EXPECT_EQ(v.id("cup"), kUnkId);
  EXPECT_EQ(v.size(), 0);
}

}  // namespace
