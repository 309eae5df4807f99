// The evaluation metric (apps/h2rat_eval/attention_metric.cpp) on hand-made maps whose answers are
// worked out by hand, and the dataset layer's fp16 conversion and index checks (apps/h2rat_extract/dataset.cpp).
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>

#include "attention_metric.h"
#include "dataset.h"

namespace {

using h2rat::AbnormalType;
using h2rat::kNumRegions;
using Map = std::array<float, kNumRegions>;

Map zeros() { return Map{}; }

TEST(AttentionMetric, HandComputedPrecisionAndRecall) {
  // Truth: regions 0, 1 at 1.0 (the max), region 2 at 0.5 (exactly half: in H), region 3 at 0.49 (not in H).
  Map truth = zeros();
  truth[0] = 1.0f;
  truth[1] = 1.0f;
  truth[2] = 0.5f;
  truth[3] = 0.49f;
  // Attention: region 0 at the max 0.4, region 5 at 0.2 (half), region 2 at 0.1, the rest 0.
  Map att = zeros();
  att[0] = 0.4f;
  att[5] = 0.2f;
  att[2] = 0.1f;
  // tau 0.5: A = {0, 5}; H = {0, 1, 2}; A n H = {0}: P = 1/2, R = 1/3.
  auto pr = h2rat_eval::precision_recall(truth.data(), att.data(), 0.5);
  EXPECT_DOUBLE_EQ(pr.precision, 0.5);
  EXPECT_DOUBLE_EQ(pr.recall, 1.0 / 3);
  // tau 0.25: A = {0, 5, 2}: P = 2/3, R = 2/3.
  pr = h2rat_eval::precision_recall(truth.data(), att.data(), 0.25);
  EXPECT_DOUBLE_EQ(pr.precision, 2.0 / 3);
  EXPECT_DOUBLE_EQ(pr.recall, 2.0 / 3);
  // tau 0: A = every region: P = 3/196, R = 1.
  pr = h2rat_eval::precision_recall(truth.data(), att.data(), 0.0);
  EXPECT_DOUBLE_EQ(pr.precision, 3.0 / 196);
  EXPECT_DOUBLE_EQ(pr.recall, 1.0);
  // tau 1: A = {0} only: P = 1, R = 1/3.
  pr = h2rat_eval::precision_recall(truth.data(), att.data(), 1.0);
  EXPECT_DOUBLE_EQ(pr.precision, 1.0);
  EXPECT_DOUBLE_EQ(pr.recall, 1.0 / 3);
}

TEST(AttentionMetric, ScaleOfEitherMapDoesNotMatter) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  Map truth, att, truth2, att2;
  for (int i = 0; i < kNumRegions; ++i) {
    truth[i] = u(rng);
    att[i] = u(rng);
    truth2[i] = truth[i] * 8.f;  // powers of two: exact in float
    att2[i] = att[i] / 4.f;
  }
  for (int k = 0; k < h2rat_eval::kTauSteps; ++k) {
    const auto a = h2rat_eval::precision_recall(truth.data(), att.data(), h2rat_eval::tau_at(k));
    const auto b = h2rat_eval::precision_recall(truth2.data(), att2.data(), h2rat_eval::tau_at(k));
    EXPECT_EQ(a.precision, b.precision);
    EXPECT_EQ(a.recall, b.recall);
  }
}

TEST(AttentionMetric, UniformMapHasRecallOneAndScoresAboutHalf) {
  Map truth = zeros(), uniform;
  for (int i = 0; i < 10; ++i) truth[i] = 1.f;  // |H| = 10
  h2rat_eval::uniform_map(uniform.data());
  h2rat_eval::AttentionMetric m;
  m.add(AbnormalType::wrong_pose, truth.data(), uniform.data());
  const auto& s = m.type_summary(static_cast<int>(AbnormalType::wrong_pose));
  EXPECT_EQ(s.samples, 1);
  for (int k = 0; k < h2rat_eval::kTauSteps; ++k) {
    EXPECT_DOUBLE_EQ(s.recall[k], 1.0);
    EXPECT_NEAR(s.precision[k], 10.0 / 196, 1e-12);
  }
  EXPECT_NEAR(s.accuracy(), (1.0 + 10.0 / 196) / 2, 1e-12);
}

TEST(AttentionMetric, OverallIsTheMeanOverTypesNotSamples) {
  Map truth = zeros(), hit = zeros(), miss = zeros();
  truth[0] = 1.f;
  hit[0] = 1.f;    // P = R = 1
  miss[100] = 1.f;  // P = R = 0
  h2rat_eval::AttentionMetric m;
  for (int n = 0; n < 3; ++n) m.add(AbnormalType::wrong_action, truth.data(), hit.data());
  m.add(AbnormalType::wrong_region, truth.data(), miss.data());
  const auto o = m.overall();
  EXPECT_EQ(o.samples, 4);
  EXPECT_DOUBLE_EQ(o.precision[h2rat_eval::kTauHalf], 0.5);  // (1 + 0) / 2 types, not 3/4
  EXPECT_DOUBLE_EQ(o.accuracy(), 0.5);
  EXPECT_DOUBLE_EQ(m.type_summary(0).accuracy(), 1.0);
  EXPECT_EQ(m.type_summary(1).samples, 0);
}

TEST(AttentionMetric, AllObjectsMapCoversTheUnionOfBoxes) {
  Map map;
  // Two overlapping boxes: region (0,0) fully covered, region (0,1) half covered (x 32..48), overlap not
  // counted twice; a box outside the frame is clipped away.
  ASSERT_TRUE(h2rat_eval::all_objects_map({{0, 0, 32, 32}, {16, 0, 48, 32}, {500, 500, 600, 600}}, map.data()));
  EXPECT_FLOAT_EQ(map[0], 1.0f);
  EXPECT_FLOAT_EQ(map[1], 0.5f);
  EXPECT_FLOAT_EQ(map[2], 0.0f);
  EXPECT_FLOAT_EQ(map[14], 0.0f);
  EXPECT_FALSE(h2rat_eval::all_objects_map({{500, 500, 600, 600}}, map.data()));
  EXPECT_FALSE(h2rat_eval::all_objects_map({}, map.data()));
}

TEST(Confusion, CountsAndAccuracies) {
  h2rat_eval::Confusion c;
  c.add(AbnormalType::wrong_action, AbnormalType::wrong_action);
  c.add(AbnormalType::wrong_action, AbnormalType::wrong_pose);
  c.add(AbnormalType::wrong_region, AbnormalType::wrong_region);
  EXPECT_EQ(c.total(), 3);
  EXPECT_EQ(c.count(0, 1), 1);
  EXPECT_DOUBLE_EQ(c.accuracy(), 2.0 / 3);
  EXPECT_DOUBLE_EQ(c.type_accuracy(0), 0.5);
  EXPECT_DOUBLE_EQ(c.type_accuracy(3), 0.0);
}

TEST(Fp16, ExactValuesRoundingAndRange) {
  using h2rat_data::float_to_half;
  using h2rat_data::half_to_float;
  EXPECT_EQ(float_to_half(0.f), 0x0000);
  EXPECT_EQ(float_to_half(1.f), 0x3c00);
  EXPECT_EQ(float_to_half(-2.f), 0xc000);
  EXPECT_EQ(float_to_half(65504.f), 0x7bff);
  EXPECT_EQ(float_to_half(65520.f), 0x7c00);                  // rounds up past the largest half: inf
  EXPECT_EQ(float_to_half(std::ldexp(1.f, -24)), 0x0001);      // smallest subnormal
  EXPECT_EQ(float_to_half(std::ldexp(1.f, -25)), 0x0000);      // half of it: ties to even (0)
  EXPECT_EQ(float_to_half(1.f + std::ldexp(1.f, -11)), 0x3c00);  // tie between 1 and 1+2^-10: even
  EXPECT_EQ(float_to_half(1.f + 3 * std::ldexp(1.f, -11)), 0x3c02);
  // Every finite half converts to float and back to itself.
  for (std::uint32_t h = 0; h < 0x10000; ++h) {
    if ((h & 0x7c00) == 0x7c00) continue;
    ASSERT_EQ(float_to_half(half_to_float(static_cast<std::uint16_t>(h))), h) << h;
  }
  // Random floats: the error is at most half an ulp of the half.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.f, 600.f);
  for (int i = 0; i < 10000; ++i) {
    const float f = u(rng);
    const float back = half_to_float(float_to_half(f));
    EXPECT_LE(std::fabs(back - f), std::ldexp(1.f, std::ilogb(f) - 11) * 1.0001f) << f;
  }
}

class IndexFile : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/h2rat_index_XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    std::remove((dir_ + "/index.jsonl").c_str());
    ::rmdir(dir_.c_str());
  }
  h2rat::Status load(const std::string& text) {
    std::ofstream(dir_ + "/index.jsonl") << text;
    return h2rat_data::load_index(dir_, samples_);
  }
  static std::string line(const std::string& id, const std::string& split, int seed, const std::string& extra = "") {
    std::string att = "[1";
    for (int i = 1; i < kNumRegions; ++i) att += ",0";
    att += "]";
    return "{\"id\":\"" + id + "\",\"case\":\"K-A1\",\"type\":\"wrong_action\",\"split\":\"" + split +
           "\",\"seed\":" + std::to_string(seed) + ",\"frame\":\"frames/" + id + ".png\",\"attention\":" + att +
           extra + "}\n";
  }
  std::string dir_;
  std::vector<h2rat_data::Sample> samples_;
};

TEST_F(IndexFile, ReadsInlineTruthAndReminders) {
  ASSERT_TRUE(load(line("a", "train", 1, ",\"reminders\":[\"grab the cup\"]") + "\n" + line("b", "test", 2)));
  ASSERT_EQ(samples_.size(), 2u);
  EXPECT_EQ(samples_[0].reminders.size(), 1u);
  EXPECT_FLOAT_EQ(samples_[0].attention[0], 1.f);
  EXPECT_EQ(samples_[1].split, "test");
}

TEST_F(IndexFile, RefusesBadSamplesWithTheLine) {
  h2rat::Status s = load(line("a", "train", 1) + line("a", "train", 2));
  EXPECT_FALSE(s);
  EXPECT_NE(std::strstr(s.message(), "index.jsonl:2"), nullptr) << s.message();
  EXPECT_FALSE(load(line("a", "train", 1) + line("b", "test", 1)));  // one seed in both splits
  EXPECT_FALSE(load(line("a", "validation", 1)));
  EXPECT_FALSE(load(line("a/b", "train", 1)));
  EXPECT_FALSE(load("{\"id\":\"a\"}\n"));
  EXPECT_FALSE(load("not json\n"));
  EXPECT_FALSE(load(""));
  std::string zero = line("a", "train", 1);
  zero.replace(zero.find("[1"), 2, "[0");
  EXPECT_FALSE(load(zero));  // truth with no positive value
}

}  // namespace
