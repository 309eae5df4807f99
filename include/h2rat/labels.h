// h2rat entity labels: what each of the 196 regions shows, so that assess() can name the attended thing and
// recommend a correction (argmax P(correction | type, attended thing) from the model's correction table).
//
// The robot usually knows this already: where its own links project (forward kinematics) and where the objects
// its perception tracks are. Give it as an id image (a segmentation: one integer per pixel, a legend naming
// each id) or as named boxes and polygons in the frame's pixels. Names are the model's entity classes
// (Model::entities(): "hand", "water_cup", "table", ...); a name the model does not know labels nothing and
// is reported in the LabelReport, never mapped to a guess.
//
//   h2rat::Status st = ws.encode(features.data(), features.size(), frame);  // encode() clears the labels
//   std::vector<h2rat::EntityShape> shapes = {h2rat::EntityShape::box("water_cup", 610, 300, 700, 420),
//                                             h2rat::EntityShape::box("table", 0, 380, 1280, 720, true)};
//   h2rat::LabelReport report;
//   if (st) st = h2rat::label_regions(shapes, image.cols, image.rows, frame, &report);
//   if (st) st = ws.assess(frame, reminder, a);           // a.correction, a.attended_entity are now set
//
// The rule (the simulator's, so labels from its id buffer are the ones the correction table was made with):
// in each region, among the entities that are not supports and cover at least 8 % of it, the one with the
// largest share of its own picture there (where a small hand overlaps a big forearm, or a cup stands on the
// table, the region is the hand's, the cup's); where none does, the entity covering most of it, supports
// included. Ties go to the smaller entity index. A region with no named pixel stays -1.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "h2rat/h2rat.h"

namespace h2rat {

// Where the regions are in a frame of any size (the trunk resizes the whole frame to 448x448, so region
// (row, col) is the pixels whose centres fall in the 14x14 grid's cell): the first pixel of region row or
// column `index` on a side of `size` pixels (index 14: `size`), and a region's box {x0, y0, x1, y1}
// (x1, y1 exclusive) in the frame's pixels. For 448x448 these are FocusRegion::box.
H2RAT_API int region_edge(int index, int size) noexcept;
H2RAT_API std::array<int, 4> region_box(int row, int col, int width, int height) noexcept;

// One id of an id image.
struct LegendEntry {
  int id = 0;             // the pixel value, 0..65535
  std::string name;       // an entity of Model::entities()
  bool support = false;   // a support or the surroundings (table, counter, room...): see the rule above
};

// One named shape in the frame's pixels (x right, y down; a pixel's centre is at +0.5). Later shapes are in
// front of earlier ones where they overlap, as in an id image drawn in list order.
struct H2RAT_API EntityShape {
  std::string name;
  std::vector<std::array<float, 2>> polygon;  // >= 3 vertices, any winding (even-odd fill)
  bool support = false;
  // The box [x0, x1) x [y0, y1) as a polygon.
  static EntityShape box(std::string name, float x0, float y0, float x1, float y1, bool support = false);
};

// What labelling did, for messages.
struct LabelReport {
  std::vector<std::string> unknown_names;  // names not among Model::entities(), each once, in order of appearance
  int labelled_regions = 0;                // regions that got an entity
};

// Fills frame.region_entity from an id image of width x height pixels (row_stride elements apart; any size:
// region (row, col) covers the pixels the 448x448 resize maps to it). Ids not in the legend label nothing.
// invalid_argument for a null or empty image, a frame of no model or one without a correction table, a
// legend id out of 0..65535 or listed twice. Call after Workspace::encode(), which clears the labels.
H2RAT_API Status label_regions(const std::uint16_t* ids, int width, int height, std::size_t row_stride,
                     const std::vector<LegendEntry>& legend, EncodedFrame& frame,
                     LabelReport* report = nullptr) noexcept;

// The same from shapes on a frame of frame_width x frame_height pixels (rasterised at the trunk's 448x448
// sampling of the frame). invalid_argument for a frame size < 1, a polygon of fewer than 3 vertices or a
// non-finite coordinate; shapes partly or wholly outside the frame are clipped.
H2RAT_API Status label_regions(const std::vector<EntityShape>& shapes, int frame_width, int frame_height, EncodedFrame& frame,
                     LabelReport* report = nullptr) noexcept;

}  // namespace h2rat
