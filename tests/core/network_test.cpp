// The network through the public API: input validation, the border filter, focus regions, corrections,
// truncation, determinism and sharing one Model between threads.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <thread>

#include "model_builder.h"
#include "nn/network.h"

namespace h2rat {
namespace {

using testing::random_features;
using testing::random_model;
using testing::small_dims;

std::shared_ptr<const Model> make_model(testing::ModelSpec spec) {
  const std::vector<std::uint8_t> bytes = spec.bytes();
  std::shared_ptr<const Model> model;
  const Status s = Model::load_from_memory(bytes.data(), bytes.size(), model);
  EXPECT_TRUE(s) << s.message();
  return model;
}

std::shared_ptr<const Model> default_model() { return make_model(random_model(small_dims(), 11)); }

void expect_invalid(const Status& s, const std::string& needle) {
  EXPECT_EQ(s.code(), StatusCode::invalid_argument) << s.message();
  EXPECT_NE(std::string(s.message()).find(needle), std::string::npos) << "message: " << s.message();
}

float sum(const std::array<float, kNumRegions>& p) { return std::accumulate(p.begin(), p.end(), 0.f); }

TEST(Network, AssessGivesDistributions) {
  auto model = default_model();
  Workspace ws(model);
  EncodedFrame frame(model);
  EXPECT_FALSE(frame.valid());
  const std::vector<float> f = random_features(1);
  ASSERT_TRUE(ws.encode(f.data(), f.size(), frame));
  EXPECT_TRUE(frame.valid());
  Assessment a;
  const Status s = ws.assess(frame, "QA qb, qc!", a);
  ASSERT_TRUE(s) << s.message();
  EXPECT_EQ(a.token_count, 3);
  EXPECT_STREQ(a.tokens[0].text, "qa");
  EXPECT_EQ(a.tokens[0].id, 2);
  EXPECT_EQ(a.unknown_count, 0);
  EXPECT_FALSE(a.truncated);
  EXPECT_NEAR(std::accumulate(a.probabilities.begin(), a.probabilities.end(), 0.f), 1.f, 1e-6f);
  EXPECT_NEAR(sum(a.attention_layer1), 1.f, 1e-5f);
  EXPECT_NEAR(sum(a.attention), 1.f, 1e-5f);
  const int best = static_cast<int>(std::max_element(a.probabilities.begin(), a.probabilities.end()) -
                                    a.probabilities.begin());
  EXPECT_EQ(static_cast<int>(a.type), best);
  EXPECT_EQ(a.border, 0);
  EXPECT_EQ(a.attended_entity, -1);
  EXPECT_EQ(a.correction, -1);
}

TEST(Network, FocusRegionsAreTheTopAttentionWithPixelBoxes) {
  auto model = default_model();
  Workspace ws(model);
  EncodedFrame frame(model);
  const std::vector<float> f = random_features(2);
  ASSERT_TRUE(ws.encode(f.data(), f.size(), frame));
  Assessment a;
  ASSERT_TRUE(ws.assess(frame, "qd qe", a));
  ASSERT_EQ(a.focus_count, kMaxFocus);
  std::vector<int> order(kNumRegions);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return a.attention[x] > a.attention[y]; });
  for (int i = 0; i < kMaxFocus; ++i) {
    const FocusRegion& r = a.focus[i];
    EXPECT_EQ(r.row * kGridSize + r.col, order[i]);
    EXPECT_EQ(r.weight, a.attention[order[i]]);
    EXPECT_EQ(r.box, (std::array<int, 4>{32 * r.col, 32 * r.row, 32 * r.col + 32, 32 * r.row + 32}));
  }
}

// focus_regions against a stable sort: ties keep the lower region first, only positive weights count, fewer than
// kMaxFocus of them leave the rest empty. Seeded draws from a few levels, so ties are common.
TEST(Network, FocusRegionsOrderTiesAndZeros) {
  std::uint32_t state = 12345;
  auto next = [&state] { return state = state * 1664525u + 1013904223u; };
  for (int trial = 0; trial < 200; ++trial) {
    std::array<float, kNumRegions> p{};
    const int positives = trial % 4 == 0 ? static_cast<int>(next() >> 29) : kNumRegions;  // 0..7 or all
    for (int r = 0; r < kNumRegions; ++r) p[r] = 0.f;
    for (int n = 0; n < positives; ++n) p[(next() >> 8) % kNumRegions] = 0.125f * static_cast<float>(1 + (next() >> 29));
    if (trial % 7 == 0) p[(next() >> 8) % kNumRegions] = -1.f;
    std::vector<int> order;
    for (int r = 0; r < kNumRegions; ++r)
      if (p[r] > 0.f) order.push_back(r);
    std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return p[x] > p[y]; });
    std::array<FocusRegion, kMaxFocus> out{};
    const int n = focus_regions(p, out);
    ASSERT_EQ(n, std::min<int>(kMaxFocus, static_cast<int>(order.size()))) << trial;
    for (int i = 0; i < kMaxFocus; ++i) {
      if (i < n) {
        EXPECT_EQ(out[i].row * kGridSize + out[i].col, order[i]) << trial << " " << i;
        EXPECT_EQ(out[i].weight, p[order[i]]);
      } else {
        EXPECT_EQ(out[i].weight, 0.f);
      }
    }
  }
}

TEST(Network, BorderFilterZeroesTheRingAndRenormalises) {
  auto model = default_model();
  Workspace ws(model);
  EncodedFrame frame(model);
  const std::vector<float> f = random_features(3);
  ASSERT_TRUE(ws.encode(f.data(), f.size(), frame));
  Assessment plain, filtered;
  ASSERT_TRUE(ws.assess(frame, "qa qf", plain));
  for (int border = 1; border <= nn::kMaxBorder; ++border) {
    AssessOptions options;
    options.border = border;
    ASSERT_TRUE(ws.assess(frame, "qa qf", filtered, options));
    EXPECT_EQ(filtered.border, border);
    int inner = 0;
    for (int r = 0; r < kNumRegions; ++r) {
      const int row = r / 14, col = r % 14;
      const bool ring = row < border || col < border || row >= 14 - border || col >= 14 - border;
      if (ring) {
        EXPECT_EQ(filtered.attention[r], 0.f);
        EXPECT_EQ(filtered.attention_layer1[r], 0.f);
      } else {
        ++inner;
        EXPECT_GT(filtered.attention[r], 0.f);
      }
    }
    EXPECT_EQ(inner, (14 - 2 * border) * (14 - 2 * border));
    EXPECT_NEAR(sum(filtered.attention), 1.f, 1e-5f);
    EXPECT_NEAR(sum(filtered.attention_layer1), 1.f, 1e-5f);
    EXPECT_EQ(filtered.focus_count, std::min(kMaxFocus, inner));
  }
  // Layer 1's map is plain renormalisation of the unfiltered one (the query is the same R).
  AssessOptions options;
  options.border = 2;
  ASSERT_TRUE(ws.assess(frame, "qa qf", filtered, options));
  double inner_mass = 0;
  for (int r = 0; r < kNumRegions; ++r)
    if (!nn::in_border(r, 2)) inner_mass += plain.attention_layer1[r];
  for (int r = 0; r < kNumRegions; ++r) {
    if (!nn::in_border(r, 2)) {
      EXPECT_NEAR(filtered.attention_layer1[r], plain.attention_layer1[r] / inner_mass, 1e-6);
    }
  }
}

TEST(Network, BorderFilterFunction) {
  std::array<float, kNumRegions> p;
  p.fill(1.f / kNumRegions);
  nn::border_filter(p.data(), 0);
  EXPECT_EQ(p[0], 1.f / kNumRegions);
  nn::border_filter(p.data(), 6);
  for (int r = 0; r < kNumRegions; ++r) EXPECT_FLOAT_EQ(p[r], nn::in_border(r, 6) ? 0.f : 0.25f);
  // All the mass on the ring (underflow): uniform over the inner regions.
  p.fill(0.f);
  p[0] = 1.f;
  nn::border_filter(p.data(), 1);
  for (int r = 0; r < kNumRegions; ++r) EXPECT_FLOAT_EQ(p[r], nn::in_border(r, 1) ? 0.f : 1.f / 144);
}

TEST(Network, ModelDefaultBorderAndOverride) {
  testing::ModelSpec spec = random_model(small_dims(), 11);
  spec.metadata["h2rat.border"] = "2";
  auto model = make_model(spec);
  Workspace ws(model);
  EncodedFrame frame(model);
  const std::vector<float> f = random_features(4);
  ASSERT_TRUE(ws.encode(f.data(), f.size(), frame));
  Assessment a;
  ASSERT_TRUE(ws.assess(frame, "qa", a));
  EXPECT_EQ(a.border, 2);
  EXPECT_EQ(a.attention[0], 0.f);
  AssessOptions off;
  off.border = 0;
  ASSERT_TRUE(ws.assess(frame, "qa", a, off));
  EXPECT_EQ(a.border, 0);
  EXPECT_GT(a.attention[0], 0.f);
}

TEST(Network, InputValidation) {
  auto model = default_model();
  auto other = default_model();
  Workspace ws(model);
  EncodedFrame frame(model);
  Assessment a;
  expect_invalid(ws.assess(frame, "qa", a), "the frame was not encoded");
  std::vector<float> f = random_features(5);
  expect_invalid(ws.encode(nullptr, f.size(), frame), "features is null");
  expect_invalid(ws.encode(f.data(), f.size() - 1, frame), "expected 100352 features");
  f[512 * 3 + 7] = std::nanf("");
  expect_invalid(ws.encode(f.data(), f.size(), frame), "feature 1543 (region 3, channel 7) is not finite");
  EXPECT_FALSE(frame.valid());
  f = random_features(5);
  EncodedFrame foreign(other);
  expect_invalid(ws.encode(f.data(), f.size(), foreign), "different Model");
  ASSERT_TRUE(ws.encode(f.data(), f.size(), frame));
  Workspace other_ws(other);
  expect_invalid(other_ws.assess(frame, "qa", a), "different Model");

  a.token_count = 77;  // untouched on error
  expect_invalid(ws.assess(frame, "", a), "the reminder has no words");
  expect_invalid(ws.assess(frame, "  ?!... ,, ", a), "the reminder has no words");
  EXPECT_EQ(a.token_count, 77);
  AssessOptions options;
  options.border = 7;
  expect_invalid(ws.assess(frame, "qa", a, options), "border 7 is outside [-1, 6]");
  options.border = -2;
  expect_invalid(ws.assess(frame, "qa", a, options), "border -2 is outside [-1, 6]");
  frame.region_entity[9] = 0;  // the model has no entities
  expect_invalid(ws.assess(frame, "qa", a), "region_entity[9] = 0 is not -1 or an entity of the model");
  // Invalid UTF-8 and control bytes are just separators.
  frame.region_entity.fill(-1);
  EXPECT_TRUE(ws.assess(frame, std::string_view("qa\xff\xfe\x01qb\xc3", 8), a));
  EXPECT_EQ(a.token_count, 2);

  Workspace empty(nullptr);
  expect_invalid(empty.encode(f.data(), f.size(), frame), "no model");
  expect_invalid(empty.assess(frame, "qa", a), "no model");
}

TEST(Network, UnknownWordsStillGiveAnAnswer) {
  auto model = default_model();
  Workspace ws(model);
  EncodedFrame frame(model);
  const std::vector<float> f = random_features(6);
  ASSERT_TRUE(ws.encode(f.data(), f.size(), frame));
  Assessment a;
  ASSERT_TRUE(ws.assess(frame, "zorp qa blix", a));
  EXPECT_EQ(a.token_count, 3);
  EXPECT_EQ(a.unknown_count, 2);
  EXPECT_TRUE(a.tokens[0].unknown);
  EXPECT_EQ(a.tokens[0].id, 1);
  EXPECT_FALSE(a.tokens[1].unknown);
  EXPECT_STREQ(a.tokens[2].text, "blix");
  ASSERT_TRUE(ws.assess(frame, "zorp blix", a));
  EXPECT_EQ(a.unknown_count, 2);
  EXPECT_NEAR(sum(a.attention), 1.f, 1e-5f);
}

TEST(Network, TruncatesAtTheModelsMaximumLength) {
  testing::ModelSpec spec = random_model(small_dims(), 11);
  spec.metadata["h2rat.max_tokens"] = "5";
  auto model = make_model(spec);
  Workspace ws(model);
  EncodedFrame frame(model);
  const std::vector<float> f = random_features(7);
  ASSERT_TRUE(ws.encode(f.data(), f.size(), frame));
  Assessment five, six;
  ASSERT_TRUE(ws.assess(frame, "qa qb qc qd qe", five));
  EXPECT_EQ(five.token_count, 5);
  EXPECT_FALSE(five.truncated);
  ASSERT_TRUE(ws.assess(frame, "qa qb qc qd qe qf", six));
  EXPECT_EQ(six.token_count, 5);
  EXPECT_TRUE(six.truncated);
  EXPECT_EQ(six.probabilities, five.probabilities);  // the sixth word was not seen
  // The default maximum is kMaxTokens.
  auto full = default_model();
  Workspace ws2(full);
  EncodedFrame frame2(full);
  ASSERT_TRUE(ws2.encode(f.data(), f.size(), frame2));
  std::string long_reminder;
  for (int i = 0; i < 40; ++i) long_reminder += "qa ";
  ASSERT_TRUE(ws2.assess(frame2, long_reminder, six));
  EXPECT_EQ(six.token_count, kMaxTokens);
  EXPECT_TRUE(six.truncated);
}

TEST(Network, CorrectionFollowsTheMostAttendedEntity) {
  testing::ModelSpec spec = random_model(small_dims(), 11);
  nlohmann::json table;
  table["entities"] = {"cup", "bowl", "plate"};
  table["corrections"] = {"open", "lower", "rotate", "left"};
  std::mt19937 rng(5);
  nlohmann::json rows = nlohmann::json::array();
  std::vector<double> p(kNumTypes * 3 * 4);
  for (int t = 0; t < kNumTypes; ++t) {
    nlohmann::json per_entity = nlohmann::json::array();
    for (int e = 0; e < 3; ++e) {
      double w[4], total = 0;
      for (double& x : w) total += (x = 0.1 + (rng() % 1000) / 1000.0);
      nlohmann::json row = nlohmann::json::array();
      for (int c = 0; c < 4; ++c) row.push_back(p[(t * 3 + e) * 4 + c] = w[c] / total);
      per_entity.push_back(row);
    }
    rows.push_back(per_entity);
  }
  table["probabilities"] = rows;
  spec.metadata["h2rat.correction_table"] = table.dump();
  auto model = make_model(spec);
  Workspace ws(model);
  EncodedFrame frame(model);
  const std::vector<float> f = random_features(8);
  ASSERT_TRUE(ws.encode(f.data(), f.size(), frame));
  Assessment a;
  ASSERT_TRUE(ws.assess(frame, "qa qb", a));
  EXPECT_EQ(a.attended_entity, -1);  // encode cleared the labels: no entity, no correction
  EXPECT_EQ(a.correction, -1);

  for (int r = 0; r < kNumRegions; ++r) frame.region_entity[r] = static_cast<std::int16_t>(r % 4 - 1);
  ASSERT_TRUE(ws.assess(frame, "qa qb", a));
  double mass[3] = {0, 0, 0};
  for (int r = 0; r < kNumRegions; ++r)
    if (frame.region_entity[r] >= 0) mass[frame.region_entity[r]] += a.attention[r];
  const int entity = static_cast<int>(std::max_element(mass, mass + 3) - mass);
  EXPECT_EQ(a.attended_entity, entity);
  const int t = static_cast<int>(a.type);
  const double* row = &p[(t * 3 + entity) * 4];
  const int correction = static_cast<int>(std::max_element(row, row + 4) - row);
  EXPECT_EQ(a.correction, correction);
  EXPECT_FLOAT_EQ(a.correction_probability, static_cast<float>(row[correction]));
  frame.region_entity[0] = 3;
  expect_invalid(ws.assess(frame, "qa qb", a), "region_entity[0] = 3");
  // Re-encoding clears the labels.
  ASSERT_TRUE(ws.encode(f.data(), f.size(), frame));
  EXPECT_EQ(frame.region_entity[0], -1);
}

TEST(Network, DeterministicAcrossCallsWorkspacesAndFrames) {
  auto model = default_model();
  const std::vector<float> f = random_features(9);
  Workspace ws1(model), ws2(model);
  EncodedFrame frame1(model), frame2(model);
  ASSERT_TRUE(ws1.encode(f.data(), f.size(), frame1));
  ASSERT_TRUE(ws2.encode(f.data(), f.size(), frame2));
  Assessment a, b, c;
  ASSERT_TRUE(ws1.assess(frame1, "qa qb qc", a));
  ASSERT_TRUE(ws1.assess(frame1, "qd qe qf qg", c));  // different reminder in between
  ASSERT_TRUE(ws1.assess(frame1, "qa qb qc", b));
  EXPECT_EQ(a.probabilities, b.probabilities);
  EXPECT_EQ(a.attention, b.attention);
  EXPECT_EQ(a.attention_layer1, b.attention_layer1);
  ASSERT_TRUE(ws2.assess(frame2, "qa qb qc", b));  // other workspace, other frame object
  EXPECT_EQ(a.probabilities, b.probabilities);
  EXPECT_EQ(a.attention, b.attention);
  ASSERT_TRUE(ws2.assess(frame1, "qa qb qc", b));  // frames are shareable between workspaces
  EXPECT_EQ(a.attention, b.attention);
  EXPECT_NE(a.attention, c.attention);
  // Another frame gives another answer.
  const std::vector<float> g = random_features(10);
  ASSERT_TRUE(ws1.encode(g.data(), g.size(), frame2));
  ASSERT_TRUE(ws1.assess(frame2, "qa qb qc", b));
  EXPECT_NE(a.attention, b.attention);
}

TEST(Network, SharedModelAcrossThreads) {
  auto model = default_model();
  const char* reminders[] = {"qa qb", "qc qd qe", "zorp qf", "qg"};
  std::vector<std::vector<float>> features;
  for (int i = 0; i < 3; ++i) features.push_back(random_features(20 + i));
  // Single-threaded truth.
  std::vector<Assessment> truth;
  {
    Workspace ws(model);
    EncodedFrame frame(model);
    for (const auto& f : features) {
      EXPECT_TRUE(ws.encode(f.data(), f.size(), frame));
      for (const char* r : reminders) {
        Assessment a;
        EXPECT_TRUE(ws.assess(frame, r, a));
        truth.push_back(a);
      }
    }
  }
  constexpr int kThreads = 4, kRounds = 5;
  std::vector<int> mismatches(kThreads, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      Workspace ws(model);
      EncodedFrame frame(model);
      for (int round = 0; round < kRounds; ++round) {
        std::size_t k = 0;
        for (const auto& f : features) {
          if (!ws.encode(f.data(), f.size(), frame)) ++mismatches[t];
          for (const char* r : reminders) {
            Assessment a;
            if (!ws.assess(frame, r, a) || a.probabilities != truth[k].probabilities ||
                a.attention != truth[k].attention || a.attention_layer1 != truth[k].attention_layer1)
              ++mismatches[t];
            ++k;
          }
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t) EXPECT_EQ(mismatches[t], 0) << "thread " << t;
}

TEST(Network, MovedWorkspaceAndFrameKeepWorking) {
  auto model = default_model();
  const std::vector<float> f = random_features(30);
  Workspace ws(model);
  EncodedFrame frame(model);
  ASSERT_TRUE(ws.encode(f.data(), f.size(), frame));
  Assessment a, b;
  ASSERT_TRUE(ws.assess(frame, "qa", a));
  Workspace moved_ws(std::move(ws));
  EncodedFrame moved_frame(std::move(frame));
  EXPECT_FALSE(frame.valid());  // NOLINT(bugprone-use-after-move): a moved-from frame reports invalid
  ASSERT_TRUE(moved_ws.assess(moved_frame, "qa", b));
  EXPECT_EQ(a.attention, b.attention);
}

}  // namespace
}  // namespace h2rat
