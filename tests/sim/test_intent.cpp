// The intent cases on one seed each (intent_checks.h); many seeds in test_intent_slow.cpp.
#include <algorithm>
#include <string>

#include <gtest/gtest.h>

#include "intent_checks.h"

namespace h2rat::sim::cases {
namespace {

TEST(IntentCases, CatalogueAndRefusals) {
  const auto& intent = intent_cases();
  ASSERT_EQ(intent.size(), 4u);
  for (const CaseInfo& c : intent) {
    EXPECT_TRUE(c.intent()) << c.id;
    EXPECT_EQ(c.id[2], 'I');
    EXPECT_EQ(&find_case(c.id), &c);
  }
  for (const CaseInfo& c : all_cases()) EXPECT_FALSE(c.intent()) << c.id;
  render::OffscreenRenderer renderer;
  SampleOptions o;
  o.intent = "0";
  EXPECT_THROW(make_sample(find_case("K-R1"), 3, renderer, o), std::invalid_argument) << "not an intent case";
}

// Seed 3 of each: drinks, places for the cup, defective gears, bins.
class IntentCaseOnOneSeed : public ::testing::TestWithParam<std::string> {};

TEST_P(IntentCaseOnOneSeed, HoldsTheRules) {
  render::OffscreenRenderer renderer;
  testing::check_intent_case(GetParam(), 3, renderer);
}

INSTANTIATE_TEST_SUITE_P(IntentCases, IntentCaseOnOneSeed, ::testing::Values("K-I1", "K-I2", "F-I1", "F-I2"),
                         [](const auto& info) {
                           std::string name = info.param;
                           name.erase(std::remove(name.begin(), name.end(), '-'), name.end());
                           return name;
                         });

}  // namespace
}  // namespace h2rat::sim::cases
