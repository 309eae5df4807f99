// Every case on several seeds reaches its reminder moment with non-empty attention inside the frame; every
// case, left alone to its end, fails its task by the judge that passes the nominal runs. Slow (label slow):
// each execution is several simulated seconds of the arm.
#include <algorithm>
#include <cstdio>

#include <gtest/gtest.h>

#include "sim/cases/nominal.h"
#include "sim/cases/sample.h"

namespace h2rat::sim::cases {
namespace {

class EveryCase : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryCase, RendersWithAttentionInsideTheFrame) {
  render::OffscreenRenderer renderer;
  for (std::uint32_t seed : {11u, 12u, 13u}) {
    const Sample s = make_sample(find_case(GetParam()), seed, renderer);
    EXPECT_GT(s.truth.target_pixels, 30) << GetParam() << " seed " << seed << ": " << s.result.moment_rule;
    double sum = 0;
    for (double v : s.truth.attention) sum += v;
    EXPECT_NEAR(sum, 1.0, 1e-9);
    for (const NamedBox& b : s.truth.boxes) {
      EXPECT_GE(b.x0, 0);
      EXPECT_GE(b.y0, 0);
      EXPECT_LE(b.x1, kFrameSize);
      EXPECT_LE(b.y1, kFrameSize);
      EXPECT_LT(b.x0, b.x1);
    }
    EXPECT_EQ(s.truth.boxes.size(), s.result.targets.size()) << GetParam() << " seed " << seed << ": a target is out of view";
  }
}

TEST_P(EveryCase, FailsItsTaskWhenLeftAlone) {
  CaseExecution e(find_case(GetParam()), 21);
  RunOptions o;
  o.stop_at_moment = false;
  const CaseResult r = e.run(o);
  ASSERT_TRUE(r.moment_found) << r.plan_error;
  ASSERT_TRUE(r.finished);
  EXPECT_FALSE(r.judgement.success) << GetParam() << ": " << r.judgement.measured.dump();
  std::printf("%s left alone: %s\n", GetParam().c_str(), r.judgement.reason.c_str());
}

std::vector<std::string> ids() {
  std::vector<std::string> v;
  for (const CaseInfo& c : all_cases()) v.push_back(c.id);
  return v;
}
INSTANTIATE_TEST_SUITE_P(Cases, EveryCase, ::testing::ValuesIn(ids()), [](const auto& info) {
  std::string n = info.param;
  n.erase(std::remove(n.begin(), n.end(), '-'), n.end());
  return n;
});

TEST(Nominal, TheSameJudgePassesTheNominalRuns) {
  for (std::uint32_t seed : {21u, 22u}) {
    for (scene::Scenario s : {scene::Scenario::kitchen, scene::Scenario::factory}) {
      const Judgement j = run_nominal(s, seed);
      EXPECT_TRUE(j.success) << scene::scenario_name(s) << " seed " << seed << ": " << j.reason << " " << j.measured.dump();
    }
  }
}

}  // namespace
}  // namespace h2rat::sim::cases
