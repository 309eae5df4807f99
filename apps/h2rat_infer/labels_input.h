// --labels FILE (and "labels" in a --batch line): entity labels for the frame, so the answer names the attended
// thing and recommends a correction. Two forms (docs/dataset-format.md, "Entity labels"):
//   - an id image with its legend, as `h2rat_sim render --labels` writes:
//       {"id_image": "frame.ids.png", "legend": [{"id": 1, "name": "hand"}, {"id": 12, "name": "table",
//        "support": true}, ...]}        (id_image relative to the JSON file; 8- or 16-bit, one channel)
//   - named boxes or polygons in the frame's pixels (later ones in front):
//       [{"name": "water_cup", "box": [x0, y0, x1, y1]}, {"name": "hand", "polygon": [[x, y], ...]}, ...]
//     (or {"shapes": [...]}).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "h2rat/labels.h"

namespace h2rat_infer {

struct LabelsInput {
  std::string source;                      // the file, or "inline" for a batch line's JSON
  cv::Mat ids;                             // CV_16UC1 when the labels are an id image
  std::vector<h2rat::LegendEntry> legend;  // its legend
  std::vector<h2rat::EntityShape> shapes;  // when they are shapes
};

// bad_image (exit 3) naming the file and what is wrong: missing, a directory, not JSON, neither form, a bad
// entry, an unreadable or multi-channel id image.
h2rat::Status read_labels(const std::string& path, LabelsInput& out) noexcept;
// The same from JSON already parsed; `base_dir` resolves a relative id_image.
h2rat::Status parse_labels(const nlohmann::json& j, const std::string& base_dir, const std::string& source,
                           LabelsInput& out) noexcept;

// h2rat::label_regions for either form on a frame of frame_width x frame_height pixels. An id image whose
// aspect ratio differs from the frame's by more than 2 % is refused (it is not this frame's).
h2rat::Status apply_labels(const LabelsInput& in, int frame_width, int frame_height, h2rat::EncodedFrame& frame,
                           h2rat::LabelReport& report) noexcept;

}  // namespace h2rat_infer
