// The intent cases on many seeds (intent_checks.h): every seed's scene must have room for its candidates.
#include <gtest/gtest.h>

#include "intent_checks.h"

namespace h2rat::sim::cases {
namespace {

class IntentSeeds : public ::testing::TestWithParam<std::string> {};

TEST_P(IntentSeeds, EverySeedHoldsTheRules) {
  render::OffscreenRenderer renderer;
  for (std::uint32_t seed : {1u, 2u, 4u, 5u, 6u, 7u, 8u, 1000u, 1001u, 7000000u, 7000001u, 123456789u})
    testing::check_intent_case(GetParam(), seed, renderer);
}

INSTANTIATE_TEST_SUITE_P(Cases, IntentSeeds, ::testing::Values("K-I1", "K-I2", "F-I1", "F-I2"),
                         [](const auto& info) {
                           std::string name = info.param;
                           name.erase(std::remove(name.begin(), name.end(), '-'), name.end());
                           return name;
                         });

}  // namespace
}  // namespace h2rat::sim::cases
