// h2rat_sim nominal --scenario kitchen|factory --seed N [--video CLIP.mp4]: runs the scripted nominal
// execution with the physics and prints its judgement from the final physical state as JSON.
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include <opencv2/videoio.hpp>

#include "command.h"
#include "sim/render/renderer.h"
#include "sim/scene/nominal.h"
#include "sim/scene/scene_view.h"

namespace {

namespace scene = h2rat::sim::scene;

void add_nominal(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("nominal", "Run the nominal execution (physics) and judge it from the final state");
  struct Args {
    std::string scenario;
    std::uint32_t seed = 0;
    std::string video;
    std::string size = "640x360";
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("--scenario", args->scenario, "kitchen or factory")->required();
  cmd->add_option("--seed", args->seed, "scene seed (layout, colours, lighting, camera)")->required();
  cmd->add_option("--video", args->video, "write a clip of the run (MP4, 30 frames per simulated second)");
  cmd->add_option("--size", args->size, "video frame size WxH (default 640x360)");
  cmd->callback([args, &exit_code] {
    try {
      const scene::Scenario scenario = scene::parse_scenario(args->scenario);
      int width = 0, height = 0;
      char x = 0;
      std::istringstream size(args->size);
      if (!(size >> width >> x >> height) || x != 'x' || width < 16 || height < 16 || width > 4096 || height > 4096) {
        std::cerr << "h2rat_sim nominal: --size must be WxH, e.g. 640x360\n";
        exit_code = 2;
        return;
      }
      std::unique_ptr<h2rat::sim::render::OffscreenRenderer> renderer;
      cv::VideoWriter writer;
      scene::FrameCallback on_frame;
      long frames = 0;
      if (!args->video.empty()) {
        renderer = std::make_unique<h2rat::sim::render::OffscreenRenderer>();
        if (!writer.open(args->video, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 30.0, cv::Size(width, height))) {
          std::cerr << "h2rat_sim nominal: cannot write video " << args->video << "\n";
          exit_code = 1;
          return;
        }
        on_frame = [&](const h2rat::sim::World& world, const scene::SceneLayout& layout) {
          writer.write(scene::render_view(world, layout, *renderer, width, height).color);
          if (++frames % 30 == 0) std::cerr << "\rrendered " << frames / 30 << " s of video" << std::flush;
        };
      }
      const scene::Judgement j = scene::run_nominal(scenario, args->seed, on_frame);
      if (frames) std::cerr << "\n";
      nlohmann::json out = {{"success", j.success}, {"reason", j.reason}, {"state", j.state}};
      if (!args->video.empty()) out["video"] = args->video;
      std::cout << out.dump() << "\n";
      exit_code = j.success ? 0 : 3;  // 3: ran, but the task failed by the physics
    } catch (const std::invalid_argument& e) {
      std::cerr << "h2rat_sim nominal: " << e.what() << "\n";
      exit_code = 2;
    } catch (const std::exception& e) {
      std::cerr << "h2rat_sim nominal: " << e.what() << "\n";
      exit_code = 1;
    }
  });
}

const h2rat::sim_cli::Registrar kRegister(add_nominal);

}  // namespace
