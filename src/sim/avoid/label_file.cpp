#include "sim/avoid/label_file.h"

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sim/avoid/entities.h"

namespace h2rat::sim::avoid {

std::string write_labels(const std::string& file, const cv::Mat& ids, const std::vector<int>& class_of_id) {
  namespace fs = std::filesystem;
  const fs::path json_path(file);
  fs::path image_path = json_path;
  image_path.replace_extension();
  image_path += ".ids.png";
  const cv::Mat classes = class_id_image(ids, class_of_id);
  try {
    if (!cv::imwrite(image_path.string(), classes)) return "cannot write '" + image_path.string() + "'";
  } catch (const cv::Exception& e) {
    return "cannot write '" + image_path.string() + "': " + e.err;
  }
  nlohmann::json legend = nlohmann::json::array();
  for (const auto& [id, name] : class_legend(classes))
    legend.push_back({{"id", id}, {"name", name}, {"support", is_support_class(id - 1)}});
  const nlohmann::json j = {{"format", "h2rat-labels"},
                            {"version", 1},
                            {"id_image", image_path.filename().string()},
                            {"width", classes.cols},
                            {"height", classes.rows},
                            {"legend", legend}};
  std::ofstream out(file);
  out << j.dump(1) << "\n";
  if (!out) return "cannot write '" + file + "'";
  return "";
}

}  // namespace h2rat::sim::avoid
