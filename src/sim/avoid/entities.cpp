#include "sim/avoid/entities.h"

#include <map>
#include <stdexcept>

namespace h2rat::sim::avoid {
namespace {

constexpr double kTrackedShare = 0.08;  // of a region's pixels

// Arm links by class: the JACO2's shoulder and base, upper arm, forearm, the two wrist links, the hand.
const std::map<std::string, std::string>& link_classes() {
  static const std::map<std::string, std::string> m = {
      {"link_base", "arm_base"},      {"link_1", "arm_base"},          {"link_2", "upper_arm"},
      {"link_3", "forearm"},          {"link_4", "wrist"},             {"link_5", "wrist"},
      {"link_6", "hand"},             {"link_finger_1", "hand"},       {"link_finger_2", "hand"},
      {"link_finger_3", "hand"},      {"link_finger_tip_1", "hand"},   {"link_finger_tip_2", "hand"},
      {"link_finger_tip_3", "hand"},
  };
  return m;
}

template <typename T>
int attended(const std::array<T, kRegions>& attention, const RegionLabels& labels) {
  std::vector<double> mass(entity_classes().size(), 0.0);
  bool any = false;
  for (int r = 0; r < kRegions; ++r) {
    if (labels[static_cast<size_t>(r)] < 0) continue;
    mass[static_cast<size_t>(labels[static_cast<size_t>(r)])] += static_cast<double>(attention[static_cast<size_t>(r)]);
    any = true;
  }
  if (!any) return -1;
  int best = -1;
  for (size_t c = 0; c < mass.size(); ++c)
    if (best < 0 || mass[c] > mass[static_cast<size_t>(best)]) best = static_cast<int>(c);
  return best;
}

}  // namespace

const std::vector<std::string>& entity_classes() {
  static const std::vector<std::string> classes = {
      // the arm
      "hand", "wrist", "forearm", "upper_arm", "arm_base",
      // kitchen
      "water_cup", "empty_cup", "bottle", "plate", "person", "chair", "table", "counter",
      // factory
      "gear_defective", "gear_good", "red_bin", "green_bin", "conveyor", "bench", "machine", "parts_rack",
      // walls, floor, carpet
      "room",
  };
  return classes;
}

bool is_support_class(int c) {
  if (c < 0 || c >= static_cast<int>(entity_classes().size())) return false;
  const std::string& n = entity_classes()[static_cast<size_t>(c)];
  return n == "table" || n == "counter" || n == "conveyor" || n == "bench" || n == "room" || n == "chair" ||
         n == "machine" || n == "parts_rack";
}

int entity_class_index(const std::string& name) {
  const auto& c = entity_classes();
  for (size_t i = 0; i < c.size(); ++i)
    if (c[i] == name) return static_cast<int>(i);
  return -1;
}

int entity_class_of(const Entity& e) {
  if (e.kind == EntityKind::background) return -1;
  if (e.kind == EntityKind::arm_link) {
    const auto it = link_classes().find(e.name);
    // A link not in the list (a new URDF frame with a visual) is part of the arm's body near the base.
    return entity_class_index(it == link_classes().end() ? "arm_base" : it->second);
  }
  if (e.name == "gear_defective") return entity_class_index("gear_defective");
  if (e.name.rfind("gear_", 0) == 0) return entity_class_index("gear_good");
  if (e.name == "sink_counter") return entity_class_index("counter");
  if (e.name == "workbench") return entity_class_index("bench");
  const int direct = entity_class_index(e.name);
  if (direct >= 0 && direct >= entity_class_index("water_cup")) return direct;
  return entity_class_index("room");
}

std::vector<int> entity_class_table(const World& world) {
  int max_id = 0;
  for (const Entity& e : world.entities()) max_id = std::max(max_id, e.id);
  std::vector<int> table(static_cast<size_t>(max_id) + 1, -1);
  for (const Entity& e : world.entities()) table[static_cast<size_t>(e.id)] = entity_class_of(e);
  return table;
}

RegionLabels label_regions(const cv::Mat& ids, const std::vector<int>& class_of_id) {
  if (ids.type() != CV_16UC1 || ids.rows % kRegionGrid != 0 || ids.cols % kRegionGrid != 0)
    throw std::invalid_argument("label_regions: the id buffer must be CV_16UC1 with sides divisible by 14");
  const int rh = ids.rows / kRegionGrid, rw = ids.cols / kRegionGrid;
  const size_t n = entity_classes().size();
  // Pixels per class in each region and in the whole frame.
  std::vector<std::vector<int>> count(static_cast<size_t>(kRegions), std::vector<int>(n, 0));
  std::vector<long> total(n, 0);
  for (int y = 0; y < ids.rows; ++y) {
    const std::uint16_t* row = ids.ptr<std::uint16_t>(y);
    for (int x = 0; x < ids.cols; ++x) {
      const std::uint16_t id = row[x];
      if (id == 0 || id >= class_of_id.size() || class_of_id[id] < 0) continue;
      const size_t c = static_cast<size_t>(class_of_id[id]);
      ++count[static_cast<size_t>((y / rh) * kRegionGrid + x / rw)][c];
      ++total[c];
    }
  }
  RegionLabels labels;
  for (int r = 0; r < kRegions; ++r) {
    const std::vector<int>& k = count[static_cast<size_t>(r)];
    // Tracked things first, each scored by the share of its own image that falls in this region: where a
    // small hand overlaps a big forearm, the region is about the hand.
    int best = -1;
    double best_share = 0;
    for (size_t c = 0; c < n; ++c) {
      if (is_support_class(static_cast<int>(c)) || k[c] < kTrackedShare * rh * rw) continue;
      const double share = static_cast<double>(k[c]) / static_cast<double>(total[c]);
      if (best < 0 || share > best_share) best = static_cast<int>(c), best_share = share;
    }
    if (best < 0)
      for (size_t c = 0; c < n; ++c)
        if (k[c] > 0 && (best < 0 || k[c] > k[static_cast<size_t>(best)])) best = static_cast<int>(c);
    labels[static_cast<size_t>(r)] = static_cast<std::int16_t>(best);
  }
  return labels;
}

cv::Mat class_id_image(const cv::Mat& ids, const std::vector<int>& class_of_id) {
  if (ids.type() != CV_16UC1) throw std::invalid_argument("class_id_image: the id buffer must be CV_16UC1");
  cv::Mat out(ids.size(), CV_16UC1);
  for (int y = 0; y < ids.rows; ++y) {
    const std::uint16_t* in = ids.ptr<std::uint16_t>(y);
    std::uint16_t* o = out.ptr<std::uint16_t>(y);
    for (int x = 0; x < ids.cols; ++x) {
      const int c = in[x] < class_of_id.size() ? class_of_id[in[x]] : -1;
      o[x] = static_cast<std::uint16_t>(c + 1);
    }
  }
  return out;
}

std::vector<std::pair<int, std::string>> class_legend(const cv::Mat& class_ids) {
  std::vector<bool> drawn(entity_classes().size() + 1, false);
  for (int y = 0; y < class_ids.rows; ++y) {
    const std::uint16_t* row = class_ids.ptr<std::uint16_t>(y);
    for (int x = 0; x < class_ids.cols; ++x)
      if (row[x] < drawn.size()) drawn[row[x]] = true;
  }
  std::vector<std::pair<int, std::string>> legend;
  for (size_t id = 1; id < drawn.size(); ++id)
    if (drawn[id]) legend.emplace_back(static_cast<int>(id), entity_classes()[id - 1]);
  return legend;
}

int attended_class(const std::array<double, kRegions>& attention, const RegionLabels& labels) {
  return attended(attention, labels);
}
int attended_class(const std::array<float, kRegions>& attention, const RegionLabels& labels) {
  return attended(attention, labels);
}

}  // namespace h2rat::sim::avoid
