// h2rat_sim contact-sheet --out SHEET.png [--seeds 1,2] [--tile 256]
// Every case on each seed at its reminder moment, side by side: the frame with the attention truth outlined
// (yellow), the target boxes (cyan), and the case id, seed and type written on it. The intent cases follow,
// each candidate outlined by the regions of its own map (grey; red: the robot's target, with "robot"), the
// intended one (the seed's default) in yellow with "meant", and its name under the frame. docs/images/contact-sheet.png
// is made with it, so that a person can check that each case reads as the catalogue (src/sim/cases/cases.h) says.
#include <algorithm>
#include <iostream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "command.h"
#include "sim/cases/sample.h"

namespace {

using namespace h2rat::sim;

struct SheetArgs {
  std::string out;
  std::vector<long long> seeds{1, 2};
  int tile = 256;
};

// The box of the regions at half a map's maximum or more, in tile pixels (empty when the map is all zero).
cv::Rect region_box(const nlohmann::json& map, double k) {
  double top = 0;
  for (const auto& v : map) top = std::max(top, v.get<double>());
  cv::Rect box;
  for (int r = 0; r < cases::kGrid * cases::kGrid && top > 0; ++r) {
    if (map[static_cast<size_t>(r)].get<double>() < 0.5 * top) continue;
    const int side = cases::kFrameSize / cases::kGrid;
    const cv::Rect cell(static_cast<int>((r % cases::kGrid) * side * k), static_cast<int>((r / cases::kGrid) * side * k),
                        static_cast<int>(side * k), static_cast<int>(side * k));
    box = box.area() ? (box | cell) : cell;
  }
  return box;
}

void outline_candidates(const nlohmann::json& truth, double k, cv::Mat& t) {
  const int intended = truth["intended"], robot = truth["robot_target"];
  const auto& candidates = truth["candidates"];
  for (int i = 0; i < static_cast<int>(candidates.size()); ++i) {
    const cv::Rect box = region_box(candidates[static_cast<size_t>(i)]["attention"], k);
    if (!box.area()) continue;
    const bool meant = i == intended, robots = i == robot;
    const cv::Scalar colour = meant ? cv::Scalar(0, 255, 255) : robots ? cv::Scalar(0, 0, 255) : cv::Scalar(200, 200, 200);
    cv::rectangle(t, box, colour, meant ? 2 : 1);
    if (meant || robots)
      cv::putText(t, meant ? "meant" : "robot", box.tl() + cv::Point(0, -3), cv::FONT_HERSHEY_SIMPLEX, 0.35, colour, 1,
                  cv::LINE_AA);
  }
  const auto& c = candidates[static_cast<size_t>(intended)];
  const std::string name = !c["description"].is_null() ? c["description"].get<std::string>()
                                                         : c["colour"].get<std::string>() + " " + c["kind"].get<std::string>();
  cv::rectangle(t, cv::Point(0, t.rows - 18), cv::Point(t.cols, t.rows), cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(t, "meant: " + name, cv::Point(4, t.rows - 5), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 255, 255), 1,
              cv::LINE_AA);
}

cv::Mat tile_of(const cases::CaseInfo& info, std::uint32_t seed, const cases::Sample& s, int size) {
  const double k = size / double(cases::kFrameSize);
  cv::Mat t;
  cv::resize(s.frame, t, cv::Size(size, size), 0, 0, cv::INTER_AREA);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(s.truth.mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  for (auto& c : contours)
    for (cv::Point& p : c) p = cv::Point(static_cast<int>(p.x * k), static_cast<int>(p.y * k));
  cv::drawContours(t, contours, -1, cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
  for (const cases::NamedBox& b : s.truth.boxes) {
    cv::rectangle(t, cv::Point(static_cast<int>(b.x0 * k), static_cast<int>(b.y0 * k)),
                  cv::Point(static_cast<int>(b.x1 * k), static_cast<int>(b.y1 * k)), cv::Scalar(255, 255, 0), 1);
  }
  const std::string label = info.id + "  seed " + std::to_string(seed);
  cv::rectangle(t, cv::Point(0, 0), cv::Point(size, 34), cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(t, label, cv::Point(4, 14), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  cv::putText(t, info.human_looks_at, cv::Point(4, 29), cv::FONT_HERSHEY_SIMPLEX, 0.38, cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
  if (info.intent()) outline_candidates(s.truth_json, k, t);
  return t;
}

int run_sheet(const SheetArgs& a) {
  if (a.seeds.empty() || a.tile < 64 || a.tile > 448) {
    std::cerr << "h2rat_sim contact-sheet: give at least one seed and a tile of 64..448 pixels\n";
    return 2;
  }
  for (long long seed : a.seeds) {
    if (seed < 0 || seed > 0xffffffffLL) {
      std::cerr << "h2rat_sim contact-sheet: seeds must be in 0..4294967295\n";
      return 2;
    }
  }
  try {
    render::OffscreenRenderer renderer;
    std::vector<const cases::CaseInfo*> all;
    for (const auto* list : {&cases::all_cases(), &cases::intent_cases()})
      for (const cases::CaseInfo& c : *list) all.push_back(&c);
    const int per_row = 4 * static_cast<int>(a.seeds.size());  // four cases a row
    const int rows = (static_cast<int>(all.size() * a.seeds.size()) + per_row - 1) / per_row;
    cv::Mat sheet(rows * a.tile, per_row * a.tile, CV_8UC3, cv::Scalar(40, 40, 40));
    int n = 0, failures = 0;
    for (const cases::CaseInfo* case_info : all) {
      const cases::CaseInfo& info = *case_info;
      for (long long seed : a.seeds) {
        const auto s32 = static_cast<std::uint32_t>(seed);
        const int r = n / per_row, c = n % per_row;
        cv::Mat cell = sheet(cv::Rect(c * a.tile, r * a.tile, a.tile, a.tile));
        std::string said;
        try {
          const cases::Sample s = cases::make_sample(info, s32, renderer);
          tile_of(info, s32, s, a.tile).copyTo(cell);
          said = s.result.moment_rule;
        } catch (const std::runtime_error& e) {  // no moment on this seed: say so on the sheet
          ++failures;
          said = e.what();
          cv::putText(cell, info.id + " seed " + std::to_string(seed) + ": no moment", cv::Point(6, a.tile / 2),
                      cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
        }
        std::cerr << ++n << "/" << all.size() * a.seeds.size() << " " << info.id << " seed " << seed << ": " << said << "\n";
      }
    }
    if (!cv::imwrite(a.out, sheet)) {
      std::cerr << "h2rat_sim contact-sheet: cannot write '" << a.out << "'\n";
      return 1;
    }
    if (failures) {
      std::cerr << "h2rat_sim contact-sheet: " << failures << " tiles found no moment\n";
      return 1;
    }
  } catch (const std::exception& e) {
    std::cerr << "\nh2rat_sim contact-sheet: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

void add_sheet(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("contact-sheet", "Every case at its reminder moment on a few seeds, attention outlined, in one PNG");
  auto args = std::make_shared<SheetArgs>();
  cmd->add_option("--out", args->out, "the sheet, PNG")->required();
  cmd->add_option("--seeds", args->seeds, "scene seeds (default 1 2)")->delimiter(',');
  cmd->add_option("--tile", args->tile, "tile size in pixels (default 256)");
  cmd->callback([args, &exit_code] { exit_code = run_sheet(*args); });
}

const h2rat::sim_cli::Registrar registrar(add_sheet);

}  // namespace
