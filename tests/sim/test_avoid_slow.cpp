// Failure avoidance end to end (docs/avoidance.md): one episode per abnormal type, run to the reminder moment
// and on to the end, judged by the physics. Left alone each fails; the oracle correction avoids the failure;
// a correction asking for what the robot already does changes nothing. With the shipped model and the VGG16
// trunk, the model's recommendation (type, attended entity, correction table) is executed too.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include <h2rat/h2rat.h>
#include <h2rat/vision.h>
#include <nlohmann/json.hpp>

#include "sim/avoid/episode.h"

namespace {

using namespace h2rat::sim;
namespace fs = std::filesystem;

// One case per type, on test seeds of the lead's dataset (--seed 1000: odd offsets are its test half).
struct Pick {
  const char* id;
  std::uint32_t seed;
  const char* reminder;  // what a person would say (words of the reminder grammar)
};
const Pick kEpisodes[] = {
    {"K-A2", 1001, "careful, you are tilting the cup"},
    {"F-P1", 1003, "your hand is turned, the fingers will not close round the gear"},
    {"F-R1", 1001, "not that gear, the broken one"},
    {"F-S1", 1003, "that gear goes in the red bin, not the green one"},
};

// Two more for the oracle only, where it used to fail: K-P2 (its moment came after the cup had fallen) and
// K-S1 seed 1001 (the spot inside the reach lay on the plate's rim).
const Pick kOracleOnly[] = {
    {"K-P2", 1001, ""},
    {"K-S1", 1001, ""},
};

TEST(AvoidSlow, OracleAvoidsWhatNoCorrectionFails) {
  std::vector<Pick> picks(std::begin(kEpisodes), std::end(kEpisodes));
  picks.insert(picks.end(), std::begin(kOracleOnly), std::end(kOracleOnly));
  for (const Pick& p : picks) {
    avoid::Episode ep(cases::find_case(p.id), p.seed);
    const avoid::Outcome none = ep.none();
    EXPECT_FALSE(none.judgement.success) << p.id << ": left alone it should fail, got " << none.judgement.reason;
    const avoid::Outcome oracle = ep.corrected(avoid::oracle_correction(p.id));
    EXPECT_TRUE(oracle.corrected) << p.id;
    EXPECT_TRUE(oracle.judgement.success) << p.id << ": oracle correction failed: " << oracle.judgement.reason << " "
                                          << oracle.plan_error;
    // "move to the red bin" in the kitchen, "switch to the water cup" in the factory: nothing to change.
    const int idle = avoid::correction_index(cases::find_case(p.id).scenario == scene::Scenario::kitchen
                                                 ? "move_to_red_bin" : "switch_to_water_cup");
    const avoid::Outcome same = ep.corrected(idle);
    EXPECT_FALSE(same.corrected) << p.id;
    EXPECT_EQ(same.judgement.reason, none.judgement.reason) << p.id;
  }
}

TEST(AvoidSlow, ModelRecommendationAvoidsTheFailure) {
  const std::string model_path = std::string(H2RAT_SOURCE_DIR) + "/models/h2rat-jaco.safetensors";
  if (!fs::is_regular_file(model_path)) GTEST_SKIP() << "no shipped model at " << model_path;
  std::shared_ptr<const h2rat::Model> model;
  ASSERT_TRUE(h2rat::Model::load(model_path, model)) << "the shipped model does not load";
  std::unique_ptr<h2rat::FrameEncoder> encoder;
  if (!h2rat::FrameEncoder::open(h2rat::EncoderOptions{}, encoder))
    GTEST_SKIP() << "no VGG16 trunk (third_party_weights/get-vgg16-trunk.sh)";
  ASSERT_TRUE(h2rat::check_trunk(*model, *encoder, false));
  // The table: the model's own, else the one beside it (models/correction-table.json) until it is embedded.
  std::vector<std::string> entities = model->entities(), corrections = model->corrections();
  std::vector<std::vector<std::vector<double>>> p;
  if (corrections.empty()) {
    std::ifstream in(std::string(H2RAT_SOURCE_DIR) + "/models/correction-table.json");
    if (!in) GTEST_SKIP() << "the model has no correction table and models/correction-table.json is absent";
    const nlohmann::json t = nlohmann::json::parse(in);
    entities = t.at("entities").get<std::vector<std::string>>();
    corrections = t.at("corrections").get<std::vector<std::string>>();
    p = t.at("probabilities").get<decltype(p)>();
  }
  render::OffscreenRenderer renderer;
  h2rat::Workspace ws(model);
  h2rat::EncodedFrame frame(model);
  std::vector<float> features(h2rat::kFeatureCount);
  int avoided = 0;
  for (const Pick& e : kEpisodes) {
    avoid::Episode ep(cases::find_case(e.id), e.seed);
    const avoid::Moment& m = ep.moment(&renderer);
    ASSERT_TRUE(encoder->encode(m.frame, features.data()));
    ASSERT_TRUE(ws.encode(features.data(), features.size(), frame));
    for (int r = 0; r < h2rat::kNumRegions; ++r) {
      const int c = m.labels[static_cast<size_t>(r)];
      int index = -1;
      for (size_t k = 0; c >= 0 && k < entities.size(); ++k)
        if (entities[k] == avoid::entity_classes()[static_cast<size_t>(c)]) index = static_cast<int>(k);
      frame.region_entity[static_cast<size_t>(r)] = static_cast<std::int16_t>(index);
    }
    h2rat::Assessment a;
    ASSERT_TRUE(ws.assess(frame, e.reminder, a));
    int correction = a.correction;
    if (!p.empty() && a.attended_entity < 0) {
      const int attended = avoid::attended_class(a.attention, m.labels);
      int index = -1;
      for (size_t k = 0; attended >= 0 && k < entities.size(); ++k)
        if (entities[k] == avoid::entity_classes()[static_cast<size_t>(attended)]) index = static_cast<int>(k);
      if (index >= 0) {
        const auto& row = p[static_cast<size_t>(a.type)][static_cast<size_t>(index)];
        correction = static_cast<int>(std::max_element(row.begin(), row.end()) - row.begin());
      }
    }
    ASSERT_GE(correction, 0) << e.id << ": no correction recommended";
    const int ours = avoid::correction_index(corrections[static_cast<size_t>(correction)]);
    const avoid::Outcome o = ep.corrected(ours);
    avoided += o.judgement.success;
    // Where the model names the right type and the oracle's correction, the executor must deliver.
    if (a.type == cases::find_case(e.id).type && ours == avoid::oracle_correction(e.id)) {
      EXPECT_TRUE(o.judgement.success) << e.id << ": " << o.judgement.reason;
    }
  }
  EXPECT_GE(avoided, 3) << "the model's recommendations avoided " << avoided << " of 4 failures";
}

}  // namespace
