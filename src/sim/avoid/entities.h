// Scene entity classes for failure avoidance: the things a correction table is indexed by (the model file's
// h2rat.correction_table "entities", EncodedFrame::region_entity). A class is a group of arm links ("hand" is
// link_6 and the six finger links) or a kind of object ("gear_good" is every gear but the defective one).
//
// Labelling the 196 regions from the renderer's id buffer stands in for what a real robot knows: where its
// own links (forward kinematics) and the objects it tracks project in its camera.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "sim/physics/world.h"

namespace h2rat::sim::avoid {

constexpr int kRegionGrid = 14;
constexpr int kRegions = kRegionGrid * kRegionGrid;
using RegionLabels = std::array<std::int16_t, kRegions>;  // class index per region, -1 = none

// The fixed list, in table order. Never reorder: model files index into it by position (they also carry the
// names, and the avoid command maps by name).
const std::vector<std::string>& entity_classes();
// Index of a class name, or -1.
int entity_class_index(const std::string& name);

// Supports and surroundings (table, counter, conveyor, bench, room, chair, machine, parts_rack): they label
// only the regions no tracked thing fills (label_regions). False for an index out of range.
bool is_support_class(int c);

// The class of one world entity (by its name and kind), -1 for the background.
int entity_class_of(const Entity& entity);
// Class per entity id of the world (index = id; 0 = background = -1).
std::vector<int> entity_class_table(const World& world);

// Each region (32x32 pixels of the 448x448 id buffer, CV_16UC1) labelled with the thing it shows most, where
// tracked things (arm links, objects, the person) come first: among those filling at least 8 % of the region,
// the one with the largest share of its own image in this region (where the small hand overlaps the big
// forearm, or a cup stands on the table, the region is about the hand, the cup); supports and the room (table,
// bench, conveyor, counter, chair, machine, rack, walls) label, by pixel count, only the regions no tracked
// thing fills. -1 where no pixel is drawn; ties: the smaller class index.
RegionLabels label_regions(const cv::Mat& ids, const std::vector<int>& class_of_id);

// What `h2rat_infer --labels` reads (docs/dataset-format.md, "Entity labels"): the id buffer recoded as
// classes (pixel = class index + 1, 0 = nothing; CV_16UC1) and its legend, one entry per class drawn:
// [{"id": class index + 1, "name": class, "support": is_support_class}].
cv::Mat class_id_image(const cv::Mat& ids, const std::vector<int>& class_of_id);
std::vector<std::pair<int, std::string>> class_legend(const cv::Mat& class_ids);

// The class with the most attention mass over the regions it labels (ties: the smaller index), -1 when no
// region is labelled. The engine's rule (docs/model-format.md), for truth attention and stand-ins.
int attended_class(const std::array<double, kRegions>& attention, const RegionLabels& labels);
int attended_class(const std::array<float, kRegions>& attention, const RegionLabels& labels);

}  // namespace h2rat::sim::avoid
