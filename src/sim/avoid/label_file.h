// A frame's entity labels as a file, in the form `h2rat_infer --labels` reads (docs/dataset-format.md, "Entity
// labels"): a JSON legend and the id image beside it. Written by `h2rat_sim render --labels` and `scene --labels`.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace h2rat::sim::avoid {

// Writes FILE ({"format": "h2rat-labels", "id_image": ..., "legend": [...]}) and its id image
// (FILE without .json + ".ids.png", 16-bit, pixel = legend id). `ids` is the renderer's id buffer, `class_of_id`
// avoid::entity_class_table's map of its ids. Returns "" or what went wrong.
std::string write_labels(const std::string& file, const cv::Mat& ids, const std::vector<int>& class_of_id);

}  // namespace h2rat::sim::avoid
