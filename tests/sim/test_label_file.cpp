// `h2rat_sim render --labels` writes the moment's entity labels (src/sim/avoid/label_file.h); read back by the
// engine's h2rat::label_regions they must give, region by region, the labels the simulator's own failure
// avoidance uses (avoid::label_regions on the case's world): the ones the shipped correction table was made with.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "h2rat/h2rat.h"
#include "h2rat/labels.h"
#include "sim/avoid/entities.h"
#include "sim/avoid/episode.h"
#include "sim/avoid/label_file.h"
#include "sim/cases/sample.h"
#include "sim/cases/nominal.h"

namespace {

using namespace h2rat::sim;

const std::string kModel = std::string(H2RAT_SOURCE_DIR) + "/models/h2rat-jaco.safetensors";

// Writes the label file of a case's moment, reads it back through the engine and returns the region labels.
h2rat::EncodedFrame engine_labels(const std::shared_ptr<const h2rat::Model>& model, const cases::Sample& s,
                                  const std::vector<int>& class_of_id, const std::string& dir) {
  const std::string file = dir + "/labels.json";
  EXPECT_EQ(avoid::write_labels(file, s.ids, class_of_id), "");
  std::ifstream in(file);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["format"], "h2rat-labels");
  EXPECT_EQ(j["id_image"], "labels.ids.png");
  const cv::Mat ids = cv::imread(dir + "/labels.ids.png", cv::IMREAD_UNCHANGED);
  EXPECT_EQ(ids.type(), CV_16UC1);
  std::vector<h2rat::LegendEntry> legend;
  for (const auto& e : j["legend"]) legend.push_back({e["id"].get<int>(), e["name"].get<std::string>(), e["support"].get<bool>()});
  EXPECT_FALSE(legend.empty());
  h2rat::EncodedFrame frame(model);
  h2rat::LabelReport report;
  const h2rat::Status st = h2rat::label_regions(ids.ptr<std::uint16_t>(), ids.cols, ids.rows, ids.step1(), legend, frame, &report);
  EXPECT_TRUE(st) << st.message();
  EXPECT_TRUE(report.unknown_names.empty()) << "the simulator's classes are the shipped model's entities";
  return frame;
}

TEST(LabelFile, ReadByTheEngineGivesTheSimulatorsRegionLabels) {
  std::shared_ptr<const h2rat::Model> model;
  ASSERT_TRUE(h2rat::Model::load(kModel, model));
  ASSERT_EQ(model->entities(), avoid::entity_classes());
  const std::string dir = (std::filesystem::temp_directory_path() / "h2rat_label_file_test").string();
  std::filesystem::create_directories(dir);
  render::OffscreenRenderer renderer;
  for (const auto& [id, seed] : std::vector<std::pair<std::string, std::uint32_t>>{{"K-P1", 1}, {"F-R1", 3}}) {
    SCOPED_TRACE(id);
    const cases::CaseInfo& info = cases::find_case(id);
    const cases::Sample s = cases::make_sample(info, seed, renderer);
    const scene::SceneWorld world = cases::make_task_world(info.scenario, seed);
    const std::vector<int> table = avoid::entity_class_table(*world.world);
    const avoid::RegionLabels sim = avoid::label_regions(s.ids, table);
    const h2rat::EncodedFrame frame = engine_labels(model, s, table, dir);
    int labelled = 0;
    for (int r = 0; r < h2rat::kNumRegions; ++r) {
      EXPECT_EQ(frame.region_entity[r], sim[static_cast<size_t>(r)]) << "region " << r;
      labelled += sim[static_cast<size_t>(r)] >= 0;
    }
    EXPECT_GT(labelled, 150) << "a scene fills the frame";
    if (id == "K-P1") {
      // A fresh task world's entity table names the ids of the world run to the moment: failure avoidance's
      // own labels (from the episode's world) agree.
      avoid::Episode episode(info, seed);
      const avoid::Moment& m = episode.moment(&renderer);
      for (int r = 0; r < h2rat::kNumRegions; ++r) EXPECT_EQ(m.labels[static_cast<size_t>(r)], sim[static_cast<size_t>(r)]) << r;
    }
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
