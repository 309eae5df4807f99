// h2rat::label_regions (include/h2rat/labels.h): entity labels from an id image and from named shapes, on the
// core's reference model (entities cup, bowl, plate, table, gripper), checked against regions computed
// independently from h2rat::region_edge and hand-made layouts.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "h2rat/h2rat.h"
#include "h2rat/labels.h"

namespace {

using namespace h2rat;

const std::string kModel = std::string(H2RAT_SOURCE_DIR) + "/tests/core/fixtures/reference_model.safetensors";

class Labels : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(Model::load(kModel, model_)) << "the core fixture";
    ASSERT_EQ(model_->entities(), (std::vector<std::string>{"cup", "bowl", "plate", "table", "gripper"}));
    frame_ = std::make_unique<EncodedFrame>(model_);
  }
  int at(int row, int col) const { return frame_->region_entity[row * kGridSize + col]; }
  std::shared_ptr<const Model> model_;
  std::unique_ptr<EncodedFrame> frame_;
};

TEST_F(Labels, RegionEdgesSplitAnySideIntoFourteenAndAre32PixelsAt448) {
  for (int c = 0; c <= kGridSize; ++c) EXPECT_EQ(region_edge(c, 448), 32 * c);
  EXPECT_EQ(region_box(6, 7, 448, 448), (std::array<int, 4>{224, 192, 256, 224}));
  for (int size : {1, 8, 13, 14, 100, 720, 1280, 1919}) {
    EXPECT_EQ(region_edge(0, size), 0);
    EXPECT_EQ(region_edge(kGridSize, size), size);
    for (int c = 0; c < kGridSize; ++c) {
      EXPECT_LE(region_edge(c, size), region_edge(c + 1, size)) << size;
      // Each pixel's centre (x + 0.5) is in the region the edges give it: c * size / 14 <= x + 0.5 < (c + 1) ...
      for (int x = region_edge(c, size); x < region_edge(c + 1, size); ++x) {
        EXPECT_LE(c * size, (x + 0.5) * kGridSize) << size << " " << x;
        EXPECT_LT((x + 0.5) * kGridSize, (c + 1) * size) << size << " " << x;
      }
    }
  }
}

TEST_F(Labels, AnIdImageOfAnySizeLabelsTheRegionsItsPixelsFallIn) {
  // 1280x720: pixel value = 1 + (region column mod 5), from the edges; each region gets its column's entity.
  const int w = 1280, h = 720;
  std::vector<std::uint16_t> ids(static_cast<std::size_t>(w) * h);
  for (int c = 0; c < kGridSize; ++c)
    for (int y = 0; y < h; ++y)
      for (int x = region_edge(c, w); x < region_edge(c + 1, w); ++x) ids[y * w + x] = static_cast<std::uint16_t>(1 + c % 5);
  const std::vector<LegendEntry> legend = {{1, "cup"}, {2, "bowl"}, {3, "plate"}, {4, "table"}, {5, "gripper"}};
  LabelReport report;
  ASSERT_TRUE(label_regions(ids.data(), w, h, w, legend, *frame_, &report));
  EXPECT_EQ(report.labelled_regions, kNumRegions);
  EXPECT_TRUE(report.unknown_names.empty());
  for (int r = 0; r < kGridSize; ++r)
    for (int c = 0; c < kGridSize; ++c) EXPECT_EQ(at(r, c), c % 5) << r << "," << c;
}

TEST_F(Labels, ATrackedThingBeatsItsSupportAndSmallBeatsBig) {
  // 448x448: a table (support) over the lower half, a cup of 10x10 px standing on it in region (8, 3), a big
  // bowl covering regions (8..9, 5..8) and, overlapping it in region (8, 5), the gripper on 40 % of that region.
  std::vector<EntityShape> shapes = {
      EntityShape::box("table", 0, 224, 448, 448, /*support=*/true),
      EntityShape::box("cup", 100, 260, 110, 270),
      EntityShape::box("bowl", 160, 256, 288, 320),
      EntityShape::box("gripper", 160, 256, 192, 269),  // 32 x 13 = 40.6 % of region (8, 5)
  };
  LabelReport report;
  ASSERT_TRUE(label_regions(shapes, 448, 448, *frame_, &report));
  EXPECT_EQ(at(8, 3), 0) << "the cup fills 10 % of its region, the table the rest: the cup's region";
  EXPECT_EQ(at(8, 2), 3) << "only the table";
  EXPECT_EQ(at(8, 5), 4) << "the gripper's whole picture is here, the bowl's an eighth";
  EXPECT_EQ(at(8, 6), 1);
  EXPECT_EQ(at(9, 8), 1);
  EXPECT_EQ(at(0, 0), -1) << "nothing drawn";
  EXPECT_EQ(report.labelled_regions, 7 * 14);
}

TEST_F(Labels, ShapesAreInTheFramesPixelsAndLaterOnesAreInFront) {
  // On a 1280x720 frame, region (3, 10)'s own box labels exactly that region.
  const std::array<int, 4> b = region_box(3, 10, 1280, 720);
  std::vector<EntityShape> shapes = {EntityShape::box("plate", b[0], b[1], b[2], b[3])};
  ASSERT_TRUE(label_regions(shapes, 1280, 720, *frame_));
  for (int r = 0; r < kNumRegions; ++r) EXPECT_EQ(frame_->region_entity[r], r == 3 * 14 + 10 ? 2 : -1) << r;
  // The same box with a cup over it: the cup is in front.
  shapes.push_back(EntityShape::box("cup", b[0], b[1], b[2], b[3]));
  ASSERT_TRUE(label_regions(shapes, 1280, 720, *frame_));
  EXPECT_EQ(at(3, 10), 0);
  // A triangle over the upper-left corner of a 448 frame: regions wholly under it are labelled, the diagonal's
  // far side is not.
  EntityShape tri;
  tri.name = "bowl";
  tri.polygon = {{0, 0}, {448, 0}, {0, 448}};
  ASSERT_TRUE(label_regions({tri}, 448, 448, *frame_));
  EXPECT_EQ(at(0, 0), 1);
  EXPECT_EQ(at(5, 5), 1);
  EXPECT_EQ(at(13, 13), -1);
  EXPECT_EQ(at(7, 7), -1) << "below the diagonal x + y = 448";
}

TEST_F(Labels, UnknownNamesAreReportedAndLabelNothing) {
  std::vector<EntityShape> shapes = {EntityShape::box("water_cup", 0, 0, 448, 448), EntityShape::box("cup", 0, 0, 32, 32),
                                     EntityShape::box("water_cup", 32, 0, 64, 32), EntityShape::box("Cup", 64, 0, 96, 32)};
  LabelReport report;
  ASSERT_TRUE(label_regions(shapes, 448, 448, *frame_, &report));
  EXPECT_EQ(report.unknown_names, (std::vector<std::string>{"water_cup", "Cup"}));
  EXPECT_EQ(report.labelled_regions, 1);
  EXPECT_EQ(at(0, 0), 0);
  EXPECT_EQ(at(0, 1), -1) << "not guessed from a similar name";
}

TEST_F(Labels, BadInputIsInvalidArgument) {
  EntityShape two;
  two.name = "cup";
  two.polygon = {{0, 0}, {1, 1}};
  Status s = label_regions({two}, 448, 448, *frame_);
  EXPECT_EQ(s.code(), StatusCode::invalid_argument);
  EXPECT_NE(std::string(s.message()).find("needs >= 3"), std::string::npos) << s.message();
  EXPECT_EQ(label_regions({EntityShape::box("cup", 0, 0, NAN, 3)}, 448, 448, *frame_).code(), StatusCode::invalid_argument);
  EXPECT_EQ(label_regions({EntityShape::box("cup", 0, 0, 3, 3)}, 0, 448, *frame_).code(), StatusCode::invalid_argument);
  std::vector<std::uint16_t> ids(16, 1);
  s = label_regions(ids.data(), 4, 4, 4, {{1, "cup"}, {1, "bowl"}}, *frame_);
  EXPECT_NE(std::string(s.message()).find("listed twice"), std::string::npos) << s.message();
  s = label_regions(ids.data(), 4, 4, 4, {{70000, "cup"}}, *frame_);
  EXPECT_NE(std::string(s.message()).find("outside 0..65535"), std::string::npos) << s.message();
  EXPECT_EQ(label_regions(nullptr, 4, 4, 4, {}, *frame_).code(), StatusCode::invalid_argument);
  EXPECT_EQ(label_regions(ids.data(), 4, 4, 3, {}, *frame_).code(), StatusCode::invalid_argument);
  EncodedFrame no_model(nullptr);
  EXPECT_EQ(label_regions(ids.data(), 4, 4, 4, {}, no_model).code(), StatusCode::invalid_argument);
}

TEST_F(Labels, AssessNamesTheLabelledThingTheAttentionFalls) {
  // Every region labelled with one entity: the attended thing is it, whatever the attention, and the
  // correction is the table's argmax for (type, entity).
  std::vector<float> features(kFeatureCount, 0.5f);
  Workspace ws(model_);
  ASSERT_TRUE(ws.encode(features.data(), features.size(), *frame_));
  ASSERT_TRUE(label_regions({EntityShape::box("plate", 0, 0, 448, 448)}, 448, 448, *frame_));
  Assessment a;
  ASSERT_TRUE(ws.assess(*frame_, "the cup is too far left", a));
  EXPECT_EQ(a.attended_entity, 2);
  EXPECT_GE(a.correction, 0);
  // encode() clears the labels: a new frame has none until labelled again.
  ASSERT_TRUE(ws.encode(features.data(), features.size(), *frame_));
  ASSERT_TRUE(ws.assess(*frame_, "the cup is too far left", a));
  EXPECT_EQ(a.attended_entity, -1);
  EXPECT_EQ(a.correction, -1);
}

}  // namespace
