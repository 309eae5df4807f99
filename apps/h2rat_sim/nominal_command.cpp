// h2rat_sim nominal --scenario kitchen|factory --seed N [--video CLIP.mp4]: runs the nominal execution (the
// plan, set-up and judge the cases and the avoidance loop use) with the physics and prints its judgement from
// the physical state as JSON.
#include <functional>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "command.h"
#include "sim/render/renderer.h"
#include "sim/cases/nominal.h"
#include "sim/scene/scene_view.h"

namespace {

namespace scene = h2rat::sim::scene;
namespace cases = h2rat::sim::cases;
using FrameCallback = std::function<void(const h2rat::sim::World&, const scene::SceneLayout&)>;

void add_nominal(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("nominal", "Run the nominal execution (physics) and judge it from the final state");
  struct Args {
    std::string scenario;
    std::uint32_t seed = 0;
    std::string video;
    std::string size = "640x360";
    std::string sheet;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("--scenario", args->scenario, "kitchen or factory")->required();
  cmd->add_option("--seed", args->seed, "scene seed (layout, colours, lighting, camera)")->required();
  cmd->add_option("--video", args->video, "write a clip of the run (MP4, 30 frames per simulated second)");
  cmd->add_option("--size", args->size, "video frame size WxH (default 640x360)");
  cmd->add_option("--sheet", args->sheet, "write a contact sheet PNG: a 320x180 frame every 3 simulated seconds");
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
      FrameCallback on_frame;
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
      std::vector<cv::Mat> sheet_frames;
      double next_sheet_frame = 0.0;
      if (!args->sheet.empty()) {
        if (!renderer) renderer = std::make_unique<h2rat::sim::render::OffscreenRenderer>();
        FrameCallback video = on_frame;
        on_frame = [&, video](const h2rat::sim::World& world, const scene::SceneLayout& layout) {
          if (video) video(world, layout);
          if (world.time() + 1e-9 < next_sheet_frame) return;
          next_sheet_frame += 3.0;
          cv::Mat f = scene::render_view(world, layout, *renderer, 320, 180).color.clone();
          cv::putText(f, cv::format("t = %.0f s", world.time()), cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.55,
                      cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
          sheet_frames.push_back(f);
        };
      }
      cases::TaskRunOptions run;
      run.on_frame = on_frame;
      const cases::Judgement j = cases::run_nominal(scenario, args->seed, run);
      if (!sheet_frames.empty()) {
        const int columns = 4;
        while (sheet_frames.size() % columns) sheet_frames.push_back(cv::Mat::zeros(180, 320, CV_8UC3));
        std::vector<cv::Mat> rows;
        for (size_t r = 0; r < sheet_frames.size(); r += columns) {
          cv::Mat row;
          cv::hconcat(std::vector<cv::Mat>(sheet_frames.begin() + r, sheet_frames.begin() + r + columns), row);
          rows.push_back(row);
        }
        cv::Mat sheet;
        cv::vconcat(rows, sheet);
        if (!cv::imwrite(args->sheet, sheet)) {
          std::cerr << "h2rat_sim nominal: cannot write " << args->sheet << "\n";
          exit_code = 1;
          return;
        }
      }
      if (frames) std::cerr << "\n";
      nlohmann::json out = {{"success", j.success}, {"reason", j.reason}, {"measured", j.measured}};
      if (!args->video.empty()) out["video"] = args->video;
      if (!args->sheet.empty()) out["sheet"] = args->sheet;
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
