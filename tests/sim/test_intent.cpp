// The intent cases on one seed each (intent_checks.h); many seeds in test_intent_slow.cpp.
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

TEST(IntentCases, KitchenDrinks) {
  render::OffscreenRenderer renderer;
  testing::check_intent_case("K-I1", 3, renderer);
}
TEST(IntentCases, KitchenPlaces) {
  render::OffscreenRenderer renderer;
  testing::check_intent_case("K-I2", 3, renderer);
}
TEST(IntentCases, FactoryDefectiveGears) {
  render::OffscreenRenderer renderer;
  testing::check_intent_case("F-I1", 3, renderer);
}
TEST(IntentCases, FactoryBins) {
  render::OffscreenRenderer renderer;
  testing::check_intent_case("F-I2", 3, renderer);
}

}  // namespace
}  // namespace h2rat::sim::cases
