// h2rat_sim scene --scenario kitchen|factory --seed N --out FRAME.png [--ids IDS.png] [--labels L.json] [--size WxH]
// Renders a scene at its start (the arm in its Home pose) and prints the id legend as JSON.
#include <cstdio>
#include <iostream>
#include <regex>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "command.h"
#include "sim/avoid/entities.h"
#include "sim/avoid/label_file.h"
#include "sim/render/renderer.h"
#include "sim/scene/scene_view.h"

namespace {

bool parse_size(const std::string& text, int& width, int& height) {
  static const std::regex pattern(R"(^\s*(\d{1,5})\s*[xX]\s*(\d{1,5})\s*$)");
  std::smatch m;
  if (!std::regex_match(text, m, pattern)) return false;
  width = std::stoi(m[1]), height = std::stoi(m[2]);
  return width >= 16 && height >= 16 && width <= 4096 && height <= 4096;
}

bool write_png(const std::string& path, const cv::Mat& image) {
  try {
    return cv::imwrite(path, image);
  } catch (const cv::Exception& e) {
    std::cerr << "h2rat_sim scene: " << e.what() << "\n";
    return false;
  }
}

struct SceneArgs {
  std::string scenario, out, ids, ids_color, labels, size = "448x448";
  long long seed = 0;
  bool no_arm = false;
  int supersample = 2;
};

int run_scene(const SceneArgs& a) {
  using namespace h2rat::sim;
  int width = 0, height = 0;
  if (!parse_size(a.size, width, height)) {
    std::cerr << "h2rat_sim scene: --size must be WxH with 16..4096 pixels per side, got '" << a.size << "'\n";
    return 2;
  }
  if (a.seed < 0 || a.seed > 0xffffffffLL) {
    std::cerr << "h2rat_sim scene: --seed must be in 0..4294967295\n";
    return 2;
  }
  scene::Scenario scenario;
  try {
    scenario = scene::parse_scenario(a.scenario);
  } catch (const std::invalid_argument& e) {
    std::cerr << "h2rat_sim scene: --scenario: " << e.what() << "\n";
    return 2;
  }
  try {
    scene::SceneWorld s = scene::make_scene_world(scenario, static_cast<std::uint32_t>(a.seed), !a.no_arm);
    render::OffscreenRenderer renderer(render::RenderOptions{a.supersample});
    const scene::RenderedView view = scene::render_view(*s.world, s.layout, renderer, width, height);
    if (!write_png(a.out, view.color)) {
      std::cerr << "h2rat_sim scene: cannot write '" << a.out << "'\n";
      return 1;
    }
    if (!a.ids.empty() && !write_png(a.ids, view.ids)) {  // 16-bit grey PNG: the value is the entity id
      std::cerr << "h2rat_sim scene: cannot write '" << a.ids << "'\n";
      return 1;
    }
    if (!a.labels.empty()) {
      const std::string error = avoid::write_labels(a.labels, view.ids, avoid::entity_class_table(*s.world));
      if (!error.empty()) {
        std::cerr << "h2rat_sim scene: " << error << "\n";
        return 1;
      }
    }
    if (!a.ids_color.empty() && !write_png(a.ids_color, render::colorize_ids(view.ids))) {
      std::cerr << "h2rat_sim scene: cannot write '" << a.ids_color << "'\n";
      return 1;
    }
    std::cout << scene::view_legend(*s.world, s.layout, view).dump(1) << "\n";
  } catch (const std::exception& e) {
    std::cerr << "h2rat_sim scene: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

void add_scene(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("scene", "Render a scene at its start; prints the entity legend as JSON");
  auto args = std::make_shared<SceneArgs>();
  cmd->add_option("--scenario", args->scenario, "kitchen or factory")->required();
  cmd->add_option("--seed", args->seed, "layout seed (0..4294967295)")->required();
  cmd->add_option("--out", args->out, "colour frame, PNG")->required();
  cmd->add_option("--ids", args->ids, "id buffer as a 16-bit PNG (pixel value = entity id, see the legend)");
  cmd->add_option("--labels", args->labels,
                  "entity labels of the frame for h2rat_infer --labels: a JSON legend and, beside it, its id image "
                  "(LABELS without .json + .ids.png)");
  cmd->add_option("--ids-color", args->ids_color, "id buffer as a colour-coded PNG for people");
  cmd->add_option("--size", args->size, "image size WxH (default 448x448; the HD view is 1280x720)");
  cmd->add_flag("--no-arm", args->no_arm, "leave the arm out");
  cmd->add_option("--supersample", args->supersample, "anti-aliasing: render at N times the size (1..4)")
      ->check(CLI::Range(1, 4));
  cmd->callback([args, &exit_code] { exit_code = run_scene(*args); });
}

const h2rat::sim_cli::Registrar registrar(add_scene);

}  // namespace
