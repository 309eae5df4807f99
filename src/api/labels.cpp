// Entity labels for the regions of a frame (include/h2rat/labels.h): from an id image or from named shapes.
// Shapes are rasterised into an id image at the trunk's 448x448 sampling, so both go through one rule.
#include "h2rat/labels.h"

#include <algorithm>
#include <cmath>
#include <new>

#include "api/model_impl.h"

namespace h2rat {

namespace {

constexpr double kTrackedShare = 0.08;  // of a region's pixels, as in the simulator's labelling
constexpr int kMaxId = 65535;

// Region row or column of pixel `x` of `size`: the one its centre falls in at 14 per side.
inline int region_of(int x, int size) {
  return std::min(kGridSize - 1, static_cast<int>((2LL * x + 1) * kGridSize / (2LL * size)));
}

// Names -> model entity indices; unknown names reported once each.
struct NameMap {
  const std::vector<std::string>& entities;
  LabelReport& report;
  int index(const std::string& name) {
    for (std::size_t e = 0; e < entities.size(); ++e)
      if (entities[e] == name) return static_cast<int>(e);
    if (std::find(report.unknown_names.begin(), report.unknown_names.end(), name) == report.unknown_names.end())
      report.unknown_names.push_back(name);
    return -1;
  }
};

// Pixel counts per region and entity -> region_entity by the rule in labels.h.
void assign(const std::vector<long>& count, const std::vector<long>& region_pixels, const std::vector<bool>& support,
            EncodedFrame& frame, LabelReport& report) {
  const std::size_t E = support.size();
  std::vector<long> total(E, 0);
  for (int r = 0; r < kNumRegions; ++r)
    for (std::size_t e = 0; e < E; ++e) total[e] += count[r * E + e];
  report.labelled_regions = 0;
  for (int r = 0; r < kNumRegions; ++r) {
    const long* k = &count[r * E];
    int best = -1;
    double best_share = 0;
    for (std::size_t e = 0; e < E; ++e) {
      if (support[e] || k[e] == 0 || static_cast<double>(k[e]) < kTrackedShare * static_cast<double>(region_pixels[r]))
        continue;
      const double share = static_cast<double>(k[e]) / static_cast<double>(total[e]);
      if (best < 0 || share > best_share) best = static_cast<int>(e), best_share = share;
    }
    if (best < 0)
      for (std::size_t e = 0; e < E; ++e)
        if (k[e] > 0 && (best < 0 || k[e] > k[best])) best = static_cast<int>(e);
    frame.region_entity[r] = static_cast<std::int16_t>(best);
    if (best >= 0) ++report.labelled_regions;
  }
}

Status check_frame(const EncodedFrame& frame) {
  const Model* model = data_of(frame).model.get();
  if (!model) return Status::Error(StatusCode::invalid_argument, "labels: the frame has no model");
  if (model->entities().empty())
    return Status::Error(StatusCode::invalid_argument,
                         "labels: the model has no correction table, so no entity names to label regions with");
  return Status::Ok();
}

}  // namespace

EntityShape EntityShape::box(std::string name, float x0, float y0, float x1, float y1, bool support) {
  EntityShape s;
  s.name = std::move(name);
  s.polygon = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  s.support = support;
  return s;
}

std::array<int, 4> region_box(int row, int col, int width, int height) noexcept {
  return {region_edge(col, width), region_edge(row, height), region_edge(col + 1, width), region_edge(row + 1, height)};
}

int region_edge(int index, int size) noexcept {
  // The first pixel whose centre falls in region `index`: ceil(size * index / 14 - 1/2).
  if (index <= 0 || size <= 0) return 0;
  if (index >= kGridSize) return size;
  return static_cast<int>((2LL * size * index + 13) / (2LL * kGridSize));
}

Status label_regions(const std::uint16_t* ids, int width, int height, std::size_t row_stride,
                     const std::vector<LegendEntry>& legend, EncodedFrame& frame, LabelReport* report_out) noexcept {
  try {
    if (Status s = check_frame(frame); !s) return s;
    if (!ids || width < 1 || height < 1)
      return Status::Error(StatusCode::invalid_argument, "labels: the id image is empty (%s%dx%d)", ids ? "" : "null, ",
                           width, height);
    if (row_stride < static_cast<std::size_t>(width))
      return Status::Error(StatusCode::invalid_argument, "labels: row stride %zu is less than the width %d", row_stride,
                           width);
    LabelReport report;
    NameMap names{data_of(frame).model->entities(), report};
    std::vector<int> entity_of_id(kMaxId + 1, -1);
    std::vector<bool> listed(kMaxId + 1, false);
    const std::size_t E = names.entities.size();
    std::vector<int> support_votes(E, 0), votes(E, 0);
    for (const LegendEntry& l : legend) {
      if (l.id < 0 || l.id > kMaxId)
        return Status::Error(StatusCode::invalid_argument, "labels: legend id %d is outside 0..65535", l.id);
      if (listed[l.id]) return Status::Error(StatusCode::invalid_argument, "labels: legend id %d is listed twice", l.id);
      listed[l.id] = true;
      const int e = names.index(l.name);
      entity_of_id[l.id] = e;
      if (e >= 0) ++votes[e], support_votes[e] += l.support ? 1 : 0;
    }
    // An entity is a support when every legend entry naming it says so.
    std::vector<bool> support(E);
    for (std::size_t e = 0; e < E; ++e) support[e] = votes[e] > 0 && support_votes[e] == votes[e];
    std::vector<long> count(static_cast<std::size_t>(kNumRegions) * E, 0), region_pixels(kNumRegions, 0);
    std::vector<int> col_of(width);
    for (int x = 0; x < width; ++x) col_of[x] = region_of(x, width);
    for (int y = 0; y < height; ++y) {
      const std::uint16_t* row = ids + static_cast<std::size_t>(y) * row_stride;
      const int region_row = region_of(y, height) * kGridSize;
      for (int x = 0; x < width; ++x) {
        const int r = region_row + col_of[x];
        ++region_pixels[r];
        const int e = entity_of_id[row[x]];
        if (e >= 0) ++count[static_cast<std::size_t>(r) * E + e];
      }
    }
    assign(count, region_pixels, support, frame, report);
    if (report_out) *report_out = std::move(report);
    return Status::Ok();
  } catch (const std::bad_alloc&) {
    return Status::Error(StatusCode::internal, "labels: out of memory");
  } catch (const std::exception& e) {
    return Status::Error(StatusCode::internal, "labels: unexpected error: %.180s", e.what());
  }
}

Status label_regions(const std::vector<EntityShape>& shapes, int frame_width, int frame_height, EncodedFrame& frame,
                     LabelReport* report) noexcept {
  try {
    if (Status s = check_frame(frame); !s) return s;
    if (frame_width < 1 || frame_height < 1)
      return Status::Error(StatusCode::invalid_argument, "labels: the frame is %dx%d pixels", frame_width, frame_height);
    if (shapes.size() > static_cast<std::size_t>(kMaxId))
      return Status::Error(StatusCode::invalid_argument, "labels: %zu shapes, more than %d", shapes.size(), kMaxId);
    // Shape i is id i + 1 of a 448x448 id image sampling the frame at the trunk's pixel centres.
    constexpr int N = kFrameSize;
    std::vector<std::uint16_t> ids(static_cast<std::size_t>(N) * N, 0);
    std::vector<LegendEntry> legend;
    std::vector<double> crossings;
    const double sx = static_cast<double>(frame_width) / N, sy = static_cast<double>(frame_height) / N;
    for (std::size_t i = 0; i < shapes.size(); ++i) {
      const EntityShape& s = shapes[i];
      const int n = static_cast<int>(s.polygon.size());
      if (n < 3)
        return Status::Error(StatusCode::invalid_argument, "labels: shape %d ('%.60s') has %d vertices (needs >= 3)",
                             static_cast<int>(i), s.name.c_str(), n);
      for (const auto& p : s.polygon)
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]))
          return Status::Error(StatusCode::invalid_argument, "labels: shape %d ('%.60s') has a non-finite vertex",
                               static_cast<int>(i), s.name.c_str());
      legend.push_back({static_cast<int>(i + 1), s.name, s.support});
      for (int v = 0; v < N; ++v) {
        const double y = (v + 0.5) * sy;
        crossings.clear();
        for (int a = 0, b = n - 1; a < n; b = a++) {
          const double ya = s.polygon[a][1], yb = s.polygon[b][1];
          if ((ya <= y) == (yb <= y)) continue;
          const double xa = s.polygon[a][0], xb = s.polygon[b][0];
          crossings.push_back(xa + (y - ya) * (xb - xa) / (yb - ya));
        }
        std::sort(crossings.begin(), crossings.end());
        for (std::size_t c = 0; c + 1 < crossings.size(); c += 2) {
          // Lattice points u whose frame x = (u + 0.5) * sx lies in [x0, x1).
          const double u0 = std::ceil(crossings[c] / sx - 0.5), u1 = std::ceil(crossings[c + 1] / sx - 0.5);
          const int from = static_cast<int>(std::clamp(u0, 0.0, double(N))), to = static_cast<int>(std::clamp(u1, 0.0, double(N)));
          std::fill(ids.begin() + v * N + from, ids.begin() + v * N + std::max(from, to), static_cast<std::uint16_t>(i + 1));
        }
      }
    }
    return label_regions(ids.data(), N, N, N, legend, frame, report);
  } catch (const std::bad_alloc&) {
    return Status::Error(StatusCode::internal, "labels: out of memory");
  } catch (const std::exception& e) {
    return Status::Error(StatusCode::internal, "labels: unexpected error: %.180s", e.what());
  }
}

}  // namespace h2rat
