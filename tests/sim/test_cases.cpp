// The case catalogue, the attention truth's arithmetic on a made-up id buffer, and one case end to end:
// it reaches its moment with attention inside the frame, and the same case and seed give the same frame.
// (Every case on several seeds, and every case left alone to its end, are in test_cases_slow.cpp.)
#include <numeric>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "sim/cases/attention.h"
#include "sim/cases/sample.h"

namespace h2rat::sim::cases {
namespace {

TEST(Cases, TheSixteenFixedIdsAndTypes) {
  const auto& all = all_cases();
  ASSERT_EQ(all.size(), 16u);
  std::set<std::string> ids;
  for (const CaseInfo& c : all) {
    ids.insert(c.id);
    const char kind = c.id[2];
    const AbnormalType expected = kind == 'A' ? AbnormalType::wrong_action
                                  : kind == 'P' ? AbnormalType::wrong_pose
                                  : kind == 'R' ? AbnormalType::wrong_region
                                                : AbnormalType::wrong_spatial_relation;
    EXPECT_EQ(c.type, expected) << c.id;
    EXPECT_EQ(c.scenario, c.id[0] == 'K' ? scene::Scenario::kitchen : scene::Scenario::factory) << c.id;
  }
  EXPECT_EQ(ids.size(), 16u);
  EXPECT_EQ(find_case("F-S2").id, "F-S2");
  EXPECT_THROW(find_case("K-X9"), std::invalid_argument);
}

TEST(Cases, AttentionTruthIsRegionCoverageNormalised) {
  // A world with two entities only for their ids; the id buffer is drawn by hand.
  World world;
  const int cup = world.add_entity("cup", EntityKind::object);
  const int plate = world.add_entity("plate", EntityKind::object);
  cv::Mat ids(kFrameSize, kFrameSize, CV_16UC1, cv::Scalar(0));
  ids(cv::Rect(0, 0, 32, 32)).setTo(cup);     // all of region 0
  ids(cv::Rect(32, 0, 16, 32)).setTo(cup);    // half of region 1
  ids(cv::Rect(400, 400, 10, 10)).setTo(plate);  // not a target
  const render::Camera camera(kFrameSize, kFrameSize, 1.0, Eigen::Isometry3d::Identity());
  const AttentionTruth t = attention_truth(ids, camera, world, {AttentionTarget{"cup", {cup}, std::nullopt}});
  EXPECT_NEAR(t.attention[0], 2.0 / 3, 1e-12);
  EXPECT_NEAR(t.attention[1], 1.0 / 3, 1e-12);
  EXPECT_NEAR(std::accumulate(t.attention.begin(), t.attention.end(), 0.0), 1.0, 1e-12);
  EXPECT_EQ(t.target_pixels, 32 * 32 + 16 * 32);
  ASSERT_EQ(t.boxes.size(), 1u);
  EXPECT_EQ(t.boxes[0].x0, 0);
  EXPECT_EQ(t.boxes[0].x1, 48);
  EXPECT_EQ(t.boxes[0].y1, 32);
  ASSERT_EQ(t.objects.size(), 2u);  // every object in view, targets included
  EXPECT_EQ(t.objects[1].name, "plate");
  EXPECT_EQ(t.objects[1].x0, 400);
  EXPECT_EQ(t.objects[1].x1, 410);
}

TEST(Cases, SameCaseAndSeedGiveTheSameFrame) {
  render::OffscreenRenderer renderer;
  const Sample a = make_sample(find_case("F-R1"), 3, renderer);
  const Sample b = make_sample(find_case("F-R1"), 3, renderer);
  ASSERT_EQ(a.frame.size(), cv::Size(kFrameSize, kFrameSize));
  EXPECT_EQ(cv::norm(a.frame, b.frame, cv::NORM_INF), 0.0);
  EXPECT_EQ(a.result.moment_time, b.result.moment_time);
  EXPECT_EQ(a.truth_json.dump(), b.truth_json.dump());
  const Sample c = make_sample(find_case("F-R1"), 4, renderer);
  EXPECT_GT(cv::norm(a.frame, c.frame, cv::NORM_INF), 0.0) << "another seed, another scene";
  EXPECT_GT(a.truth.target_pixels, 50);
  EXPECT_EQ(a.truth_json["attention"].size(), 196u);
}

}  // namespace
}  // namespace h2rat::sim::cases
