// Failure avoidance on intent cases end to end (docs/avoidance.md, "Intent episodes"): each intent case on two
// test seeds of the lead's dataset, run to the reminder moment and on to the end, judged by the physics against
// what the person wanted (the seed's default intended candidate). Left alone it fails; the correction taken to
// the intended candidate avoids the failure; taken to another candidate (neither the robot's nor the intended
// one) it fails; a standard correction that asks for what the robot already does changes nothing.
#include <gtest/gtest.h>

#include <algorithm>

#include "sim/avoid/episode.h"

namespace {

using namespace h2rat::sim;

class AvoidIntentSeeds : public ::testing::TestWithParam<std::string> {};

TEST_P(AvoidIntentSeeds, OracleAvoidsWhatNoneAndAWrongCandidateFail) {
  const cases::CaseInfo& info = cases::find_case(GetParam());
  for (std::uint32_t seed : {1001u, 1003u}) {
    SCOPED_TRACE(info.id + " seed " + std::to_string(seed));
    avoid::Episode ep(info, seed);
    const avoid::Moment& m = ep.moment(nullptr);
    const int robot = m.result.robot_target, intended = m.intended;
    ASSERT_NE(robot, intended);
    const avoid::Outcome none = ep.none();
    EXPECT_FALSE(none.judgement.success) << "left alone it should fail, got " << none.judgement.reason;
    const avoid::Outcome oracle = ep.to_candidate(intended);
    EXPECT_TRUE(oracle.corrected);
    EXPECT_TRUE(oracle.judgement.success) << "the intended candidate: " << oracle.judgement.reason << " " << oracle.plan_error;
    int wrong = 0;
    while (wrong == robot || wrong == intended) ++wrong;
    const avoid::Outcome other = ep.to_candidate(wrong);
    EXPECT_TRUE(other.corrected);
    EXPECT_FALSE(other.judgement.success) << "candidate " << m.result.candidates[static_cast<size_t>(wrong)].entity
                                          << " is not what the person wanted, yet: " << other.judgement.reason;
    // The robot's own target: nothing to change.
    EXPECT_FALSE(ep.to_candidate(robot).corrected);
    const int idle = avoid::correction_index(info.scenario == scene::Scenario::kitchen ? "move_to_red_bin" : "switch_to_water_cup");
    const avoid::Outcome same = ep.corrected(idle);
    EXPECT_FALSE(same.corrected);
    EXPECT_EQ(same.judgement.reason, none.judgement.reason);
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, AvoidIntentSeeds, ::testing::Values("K-I1", "K-I2", "F-I1", "F-I2"),
                         [](const auto& info) {
                           std::string name = info.param;
                           name.erase(std::remove(name.begin(), name.end(), '-'), name.end());
                           return name;
                         });

}  // namespace
