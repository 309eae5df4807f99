// The shipped model answers a few committed frames and reminders as it did when it was shipped.
//
// tests/model/regression_cases.tsv was written by tools/train/make_regression_cases.py from the dataset's TEST
// split: per type and scenario, samples the model (in PyTorch, on the cached features) answered with the
// right type and with its layer-2 attention peak inside the human-attention region H (truth >= 0.5 x max). Here
// the C++ engine redoes it from the PNG with its default encoder (whatever backend and precision this CPU gets),
// so the checks are ones every backend must pass, not bit patterns: the type, and the attention peak inside H
// grown by one region (a backend's rounding may move a peak to a neighbour, not across the frame).
//
// An intent case's frame comes twice, with reminders naming two different candidates: there the peak must lie
// in its own reminder's H and in no other reminder's H of that frame. The frame alone cannot tell them apart,
// so a model that does not follow the words fails one of the two.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "h2rat/h2rat.h"
#include "h2rat/vision.h"

namespace {

const std::string kRoot = H2RAT_SOURCE_DIR;
const std::string kModel = kRoot + "/models/h2rat-jaco.safetensors";

struct RegressionCase {
  std::string frame, case_id, type, reminder;
  std::set<int> human_region;  // H: regions whose truth is >= 0.5 x its maximum
};

std::vector<RegressionCase> load_cases() {
  std::ifstream in(std::string(H2RAT_TEST_DIR) + "/regression_cases.tsv");
  std::vector<RegressionCase> cases;
  std::string line;
  std::getline(in, line);  // header: frame case type reminder human_regions
  while (std::getline(in, line)) {
    std::istringstream row(line);
    RegressionCase c;
    std::string regions;
    std::getline(row, c.frame, '\t');
    std::getline(row, c.case_id, '\t');
    std::getline(row, c.type, '\t');
    std::getline(row, c.reminder, '\t');
    std::getline(row, regions, '\t');
    std::istringstream r(regions);
    for (std::string k; std::getline(r, k, ',');) c.human_region.insert(std::stoi(k));
    cases.push_back(c);
  }
  return cases;
}

// H grown by one region in each direction (8-neighbourhood).
bool near_region(int region, const std::set<int>& h) {
  const int row = region / h2rat::kGridSize, col = region % h2rat::kGridSize;
  for (int dr = -1; dr <= 1; ++dr)
    for (int dc = -1; dc <= 1; ++dc) {
      const int r = row + dr, c = col + dc;
      if (r >= 0 && r < h2rat::kGridSize && c >= 0 && c < h2rat::kGridSize && h.count(r * h2rat::kGridSize + c)) return true;
    }
  return false;
}

TEST(ShippedModel, LoadsAndNamesItsTrunk) {
  std::shared_ptr<const h2rat::Model> model;
  ASSERT_TRUE(h2rat::Model::load(kModel, model)) << "the shipped model is missing or broken: " << kModel;
  EXPECT_EQ(model->trunk_sha256().size(), 64u);
  EXPECT_FALSE(model->metadata("training.recipe").empty());
}

TEST(ShippedModel, AnswersTheCommittedFramesAsShipped) {
  std::shared_ptr<const h2rat::Model> model;
  ASSERT_TRUE(h2rat::Model::load(kModel, model));
  std::unique_ptr<h2rat::FrameEncoder> encoder;
  h2rat::EncoderOptions options;
  if (h2rat::Status s = h2rat::FrameEncoder::open(options, encoder); !s)
    GTEST_SKIP() << "no VGG16 trunk (run third_party_weights/get-vgg16-trunk.sh): " << s.message();
  ASSERT_TRUE(h2rat::check_trunk(*model, *encoder, false)) << "the shipped model was trained on another trunk";
  const std::vector<RegressionCase> cases = load_cases();
  ASSERT_GE(cases.size(), 8u);
  std::set<std::string> types;
  h2rat::Workspace ws(model);
  h2rat::EncodedFrame frame(model);
  h2rat::Assessment a;
  std::vector<float> features(h2rat::kFeatureCount);
  std::string encoded;
  std::map<std::string, std::vector<std::pair<const RegressionCase*, int>>> intent_peaks;  // frame -> (case, peak)
  for (const RegressionCase& c : cases) {
    SCOPED_TRACE(c.frame + " / " + c.reminder);
    types.insert(c.type);
    if (encoded != c.frame) {  // the file lists each frame's reminders together
      const cv::Mat image = cv::imread(std::string(H2RAT_TEST_DIR) + "/frames/" + c.frame, cv::IMREAD_COLOR);
      ASSERT_FALSE(image.empty());
      ASSERT_TRUE(encoder->encode(image, features.data()));
      ASSERT_TRUE(ws.encode(features.data(), features.size(), frame));
      encoded = c.frame;
    }
    ASSERT_TRUE(ws.assess(frame, c.reminder, a));
    EXPECT_EQ(std::string(h2rat::type_name(a.type)), c.type);
    int peak = 0;
    for (int i = 1; i < h2rat::kNumRegions; ++i)
      if (a.attention[i] > a.attention[peak]) peak = i;
    EXPECT_TRUE(near_region(peak, c.human_region)) << "attention peak at region " << peak;
    if (c.case_id.size() >= 3 && c.case_id[2] == 'I') intent_peaks[c.frame].emplace_back(&c, peak);
  }
  EXPECT_EQ(types.size(), 4u) << "the cases must cover the four types";
  for (const auto& [name, lines] : intent_peaks) {
    EXPECT_GE(lines.size(), 2u) << name << ": an intent frame needs reminders for two candidates";
    for (const auto& [c, peak] : lines) {
      SCOPED_TRACE(name + " / " + c->reminder);
      EXPECT_TRUE(c->human_region.count(peak)) << "attention peak at region " << peak << ", not on the named candidate";
      for (const auto& other : lines)
        if (other.first != c) {
          EXPECT_FALSE(other.first->human_region.count(peak))
              << "the peak is on the candidate of \"" << other.first->reminder << "\"";
        }
    }
  }
}

// The compact forms of W_hh on the same cases, against fp32 on the same features: auto (what the CLIs run) must
// give the same type everywhere and move neither attention layer by more than 1e-3 (L1 over the 196 regions);
// every form must keep the type. The numbers each form reaches are in docs/benchmarks.md.
TEST(ShippedModel, CompactRecurrentKeepsTheAnswers) {
  std::shared_ptr<const h2rat::Model> fp32;
  h2rat::LoadOptions reference;
  reference.recurrent = h2rat::Recurrent::fp32;
  ASSERT_TRUE(h2rat::Model::load(kModel, fp32, reference));
  ASSERT_EQ(fp32->recurrent(), h2rat::Recurrent::fp32);
  std::unique_ptr<h2rat::FrameEncoder> encoder;
  if (h2rat::Status s = h2rat::FrameEncoder::open(h2rat::EncoderOptions{}, encoder); !s)
    GTEST_SKIP() << "no VGG16 trunk (run third_party_weights/get-vgg16-trunk.sh): " << s.message();
  const std::vector<RegressionCase> cases = load_cases();
  std::map<std::string, std::vector<float>> features;
  for (const RegressionCase& c : cases) {
    if (features.count(c.frame)) continue;
    const cv::Mat image = cv::imread(std::string(H2RAT_TEST_DIR) + "/frames/" + c.frame, cv::IMREAD_COLOR);
    ASSERT_FALSE(image.empty());
    std::vector<float>& f = features[c.frame];
    f.resize(h2rat::kFeatureCount);
    ASSERT_TRUE(encoder->encode(image, f.data()));
  }
  for (h2rat::Recurrent form : {h2rat::Recurrent::automatic, h2rat::Recurrent::fp16, h2rat::Recurrent::bf16,
                                h2rat::Recurrent::int8}) {
    SCOPED_TRACE(h2rat::recurrent_name(form));
    h2rat::LoadOptions options;
    options.recurrent = form;
    std::shared_ptr<const h2rat::Model> model;
    ASSERT_TRUE(h2rat::Model::load(kModel, model, options));
    if (form == h2rat::Recurrent::automatic) {
      EXPECT_NE(model->recurrent(), h2rat::Recurrent::automatic);
      std::printf("auto: %s\n", model->recurrent_choice().c_str());
    }
    h2rat::Workspace ws(model), ws32(fp32);
    h2rat::EncodedFrame frame(model), frame32(fp32);
    h2rat::Assessment a, a32;
    double worst = 0;
    for (const RegressionCase& c : cases) {
      SCOPED_TRACE(c.frame + " / " + c.reminder);
      const std::vector<float>& f = features[c.frame];
      ASSERT_TRUE(ws.encode(f.data(), f.size(), frame));
      ASSERT_TRUE(ws32.encode(f.data(), f.size(), frame32));
      ASSERT_TRUE(ws.assess(frame, c.reminder, a));
      ASSERT_TRUE(ws32.assess(frame32, c.reminder, a32));
      EXPECT_EQ(a.type, a32.type);
      double l1 = 0, l1_first = 0;
      for (int r = 0; r < h2rat::kNumRegions; ++r) {
        l1 += std::fabs(double(a.attention[r]) - a32.attention[r]);
        l1_first += std::fabs(double(a.attention_layer1[r]) - a32.attention_layer1[r]);
      }
      worst = std::max({worst, l1, l1_first});
      if (form == h2rat::Recurrent::automatic) {
        EXPECT_LE(l1, 1e-3);
        EXPECT_LE(l1_first, 1e-3);
      }
    }
    std::printf("%s (runs %s): largest attention L1 from fp32 over %zu cases, either layer: %.3g\n",
                h2rat::recurrent_name(form), h2rat::recurrent_name(model->recurrent()), cases.size(), worst);
  }
}

}  // namespace
