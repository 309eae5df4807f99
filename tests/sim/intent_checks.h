// What every intent case must hold on a seed (docs/dataset-format.md, "Intent cases"): the frame is the same
// whatever the person meant; the truth is the intended candidate's own map; at least three candidates, named
// by unique colours or by descriptions, whose human regions overlap by no more than half; the robot's target
// is never the intended one; a bad --intent is refused. Shared by test_intent.cpp (one seed) and
// test_intent_slow.cpp (many).
#pragma once

#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "sim/cases/sample.h"

namespace h2rat::sim::cases::testing {

// The regions of a map at or above half its maximum (the attention metric's human region).
inline std::set<int> human_regions(const nlohmann::json& map) {
  double top = 0;
  for (const auto& v : map) top = std::max(top, v.get<double>());
  std::set<int> out;
  for (int r = 0; r < kGrid * kGrid; ++r)
    if (top > 0 && map[static_cast<size_t>(r)].get<double>() >= 0.5 * top) out.insert(r);
  return out;
}

inline void check_intent_case(const std::string& id, std::uint32_t seed, render::OffscreenRenderer& renderer) {
  SCOPED_TRACE(id + " seed " + std::to_string(seed));
  const CaseInfo& info = find_case(id);
  ASSERT_TRUE(info.intent());
  const Sample base = make_sample(info, seed, renderer);
  const nlohmann::json& j = base.truth_json;
  ASSERT_TRUE(j.contains("candidates") && j.contains("intended") && j.contains("robot_target"));
  const auto& candidates = j["candidates"];
  ASSERT_GE(candidates.size(), 3u);
  const int robot = j["robot_target"], intended = j["intended"];
  EXPECT_NE(robot, intended);
  std::set<std::string> colours;
  std::vector<std::set<int>> regions;
  for (const auto& c : candidates) {
    for (const char* key : {"entity", "kind", "colour", "position", "description", "attention"})
      EXPECT_TRUE(c.contains(key)) << key;
    EXPECT_EQ(c["attention"].size(), 196u);
    EXPECT_GT(c["target_pixels"].get<long>(), 30) << c["entity"] << " is hardly in view";
    if (!c["colour"].is_null()) {
      EXPECT_TRUE(colours.insert(c["colour"].get<std::string>()).second) << c["colour"];
    } else {
      EXPECT_FALSE(c["description"].is_null()) << "a spot needs words";
    }
    if (!c["position"].is_null()) {
      EXPECT_TRUE(c["position"] == "left" || c["position"] == "middle" || c["position"] == "right");
    }
    regions.push_back(human_regions(c["attention"]));
  }
  for (size_t a = 0; a < regions.size(); ++a)
    for (size_t b = a + 1; b < regions.size(); ++b) {
      std::vector<int> both;
      std::set_intersection(regions[a].begin(), regions[a].end(), regions[b].begin(), regions[b].end(),
                            std::back_inserter(both));
      EXPECT_LE(2 * both.size(), std::min(regions[a].size(), regions[b].size()))
          << candidates[a]["entity"] << " and " << candidates[b]["entity"] << " share regions";
    }
  // Every other intent: the same frame bytes, the truth that candidate's own map; candidates unchanged.
  for (int k = 0; k < static_cast<int>(candidates.size()); ++k) {
    if (k == robot) continue;
    SampleOptions o;
    o.intent = std::to_string(k);
    const Sample s = make_sample(info, seed, renderer, o);
    EXPECT_EQ(cv::norm(base.frame, s.frame, cv::NORM_INF), 0.0) << "the frame depends on --intent " << k;
    EXPECT_EQ(s.truth_json["intended"], k);
    EXPECT_EQ(s.truth_json["attention"], candidates[static_cast<size_t>(k)]["attention"]);
    EXPECT_EQ(s.truth_json["candidates"], candidates);
    EXPECT_EQ(s.truth_json["robot_target"], robot);
  }
  // By entity name too; the robot's own target and unknown names are refused.
  SampleOptions by_name;
  by_name.intent = candidates[static_cast<size_t>(intended)]["entity"];
  EXPECT_EQ(make_sample(info, seed, renderer, by_name).truth_json["intended"], intended);
  SampleOptions wrong;
  wrong.intent = std::to_string(robot);
  EXPECT_THROW(make_sample(info, seed, renderer, wrong), std::invalid_argument);
  wrong.intent = "no_such_thing";
  EXPECT_THROW(make_sample(info, seed, renderer, wrong), std::invalid_argument);
}

}  // namespace h2rat::sim::cases::testing
