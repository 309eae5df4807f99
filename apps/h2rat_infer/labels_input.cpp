#include "labels_input.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "cli_support.h"

namespace h2rat_infer {

using h2rat::Status;
using h2rat::StatusCode;
using nlohmann::json;

namespace {

Status bad(const std::string& source, const std::string& what) {
  return Status::Error(StatusCode::bad_image, "labels %.100s: %.130s", source.c_str(), what.c_str());
}

bool read_point(const json& p, std::array<float, 2>& out) {
  if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number()) return false;
  out = {p[0].get<float>(), p[1].get<float>()};
  return std::isfinite(out[0]) && std::isfinite(out[1]);
}

Status parse_shapes(const json& list, const std::string& source, LabelsInput& out) {
  for (std::size_t i = 0; i < list.size(); ++i) {
    const json& e = list[i];
    const std::string where = "entry " + std::to_string(i);
    if (!e.is_object() || !e.contains("name") || !e["name"].is_string() || e["name"].get<std::string>().empty())
      return bad(source, where + " needs a \"name\" (an entity of the model, e.g. \"water_cup\")");
    const std::string name = e["name"];
    const bool support = e.contains("support") && e["support"].is_boolean() && e["support"].get<bool>();
    if (e.contains("box")) {
      const json& b = e["box"];
      if (!b.is_array() || b.size() != 4 || !b[0].is_number() || !b[1].is_number() || !b[2].is_number() ||
          !b[3].is_number())
        return bad(source, where + " ('" + name + "'): \"box\" must be [x0, y0, x1, y1] in the frame's pixels");
      const float x0 = b[0], y0 = b[1], x1 = b[2], y1 = b[3];
      if (!(x1 > x0 && y1 > y0) || !std::isfinite(x0 + y0 + x1 + y1))
        return bad(source, where + " ('" + name + "'): the box needs x1 > x0 and y1 > y0");
      out.shapes.push_back(h2rat::EntityShape::box(name, x0, y0, x1, y1, support));
    } else if (e.contains("polygon")) {
      const json& p = e["polygon"];
      h2rat::EntityShape s;
      s.name = name;
      s.support = support;
      if (p.is_array())
        for (const json& v : p) {
          std::array<float, 2> xy;
          if (!read_point(v, xy)) return bad(source, where + " ('" + name + "'): a vertex is not [x, y]");
          s.polygon.push_back(xy);
        }
      if (s.polygon.size() < 3) return bad(source, where + " ('" + name + "'): \"polygon\" needs >= 3 [x, y] vertices");
      out.shapes.push_back(std::move(s));
    } else {
      return bad(source, where + " ('" + name + "') has neither \"box\" nor \"polygon\"");
    }
  }
  return Status::Ok();
}

Status parse_id_image(const json& j, const std::string& base_dir, const std::string& source, LabelsInput& out) {
  if (!j["id_image"].is_string()) return bad(source, "\"id_image\" must be a file name");
  if (!j.contains("legend") || !j["legend"].is_array())
    return bad(source, "an id image needs its \"legend\": [{\"id\": N, \"name\": ENTITY}, ...]");
  std::filesystem::path image = j["id_image"].get<std::string>();
  if (image.is_relative() && !base_dir.empty()) image = std::filesystem::path(base_dir) / image;
  if (const std::string problem = h2rat_cli::path_problem(image.string()); !problem.empty())
    return bad(source, "the id image " + image.string() + " " + problem);
  cv::Mat ids;
  try {
    ids = cv::imread(image.string(), cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return bad(source, "cannot read the id image " + image.string() + ": " + e.err);
  }
  if (ids.empty()) return bad(source, "cannot read the id image " + image.string() + " (not an image)");
  if (ids.channels() != 1 || (ids.depth() != CV_8U && ids.depth() != CV_16U))
    return bad(source, "the id image " + image.string() + " must be one channel of 8 or 16 bits (a pixel = an id)");
  ids.convertTo(out.ids, CV_16U);
  for (std::size_t i = 0; i < j["legend"].size(); ++i) {
    const json& e = j["legend"][i];
    if (!e.is_object() || !e.contains("id") || !e["id"].is_number_integer() || !e.contains("name") ||
        !e["name"].is_string())
      return bad(source, "legend entry " + std::to_string(i) + " must be {\"id\": N, \"name\": ENTITY}");
    h2rat::LegendEntry l;
    l.id = e["id"].get<int>();
    l.name = e["name"];
    l.support = e.contains("support") && e["support"].is_boolean() && e["support"].get<bool>();
    out.legend.push_back(std::move(l));
  }
  return Status::Ok();
}

}  // namespace

Status parse_labels(const json& j, const std::string& base_dir, const std::string& source, LabelsInput& out) noexcept {
  try {
    out = LabelsInput{};
    out.source = source;
    if (j.is_array()) return parse_shapes(j, source, out);
    if (j.is_object() && j.contains("shapes") && j["shapes"].is_array()) return parse_shapes(j["shapes"], source, out);
    if (j.is_object() && j.contains("id_image")) return parse_id_image(j, base_dir, source, out);
    return bad(source, "expected a list of named boxes or polygons, or {\"id_image\": FILE, \"legend\": [...]}");
  } catch (const std::exception& e) {
    return bad(source, e.what());
  }
}

Status read_labels(const std::string& path, LabelsInput& out) noexcept {
  try {
    if (const std::string problem = h2rat_cli::path_problem(path); !problem.empty()) return bad(path, problem);
    std::ifstream in(path, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    if (!in) return bad(path, "cannot read it");
    json j;
    try {
      j = json::parse(text.str());
    } catch (const json::exception& e) {
      return bad(path, std::string("not JSON: ") + e.what());
    }
    return parse_labels(j, std::filesystem::path(path).parent_path().string(), path, out);
  } catch (const std::exception& e) {
    return bad(path, e.what());
  }
}

Status apply_labels(const LabelsInput& in, int frame_width, int frame_height, h2rat::EncodedFrame& frame,
                    h2rat::LabelReport& report) noexcept {
  if (in.ids.empty()) return h2rat::label_regions(in.shapes, frame_width, frame_height, frame, &report);
  const double frame_aspect = double(frame_width) / frame_height, ids_aspect = double(in.ids.cols) / in.ids.rows;
  if (std::abs(ids_aspect / frame_aspect - 1) > 0.02)
    return Status::Error(StatusCode::bad_image, "labels %.100s: the id image is %dx%d but the frame %dx%d (not its frame?)",
                         in.source.c_str(), in.ids.cols, in.ids.rows, frame_width, frame_height);
  return h2rat::label_regions(in.ids.ptr<std::uint16_t>(), in.ids.cols, in.ids.rows, in.ids.step1(), in.legend,
                              frame, &report);
}

}  // namespace h2rat_infer
