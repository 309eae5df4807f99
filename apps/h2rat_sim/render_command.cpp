// h2rat_sim render --case ID --seed N --out FRAME.png --truth TRUTH.json [--labels LABELS.json] [--video CLIP.mp4]
//                  [--intent K]
// Runs one abnormal execution to its reminder moment; writes the 448x448 frame there, the attention truth and,
// with --labels, the frame's entity labels for `h2rat_infer --labels`.
#include <fstream>
#include <iostream>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "command.h"
#include "sim/avoid/entities.h"
#include "sim/avoid/label_file.h"
#include "sim/cases/sample.h"
#include "sim/cases/nominal.h"

namespace {

struct RenderArgs {
  std::string case_id, out, truth, labels, video, intent;
  long long seed = 0;
};

int run_render(const RenderArgs& a) {
  using namespace h2rat::sim;
  if (a.seed < 0 || a.seed > 0xffffffffLL) {
    std::cerr << "h2rat_sim render: --seed must be in 0..4294967295\n";
    return 2;
  }
  const cases::CaseInfo* info = nullptr;
  try {
    info = &cases::find_case(a.case_id);
  } catch (const std::invalid_argument& e) {
    std::cerr << "h2rat_sim render: --case: " << e.what() << "\n";
    return 2;
  }
  try {
    render::OffscreenRenderer renderer;
    cases::SampleOptions options;
    options.clip = !a.video.empty();
    options.intent = a.intent;
    const cases::Sample s = cases::make_sample(*info, static_cast<std::uint32_t>(a.seed), renderer, options);
    if (!cv::imwrite(a.out, s.frame)) {
      std::cerr << "h2rat_sim render: cannot write '" << a.out << "'\n";
      return 1;
    }
    std::ofstream truth(a.truth);
    truth << s.truth_json.dump() << "\n";
    if (!truth) {
      std::cerr << "h2rat_sim render: cannot write '" << a.truth << "'\n";
      return 1;
    }
    if (!a.labels.empty()) {
      // A fresh world of the case's task: its entities and their ids are those of the world rendered.
      const scene::SceneWorld world = cases::make_task_world(info->scenario, static_cast<std::uint32_t>(a.seed), info->props);
      const std::string error = avoid::write_labels(a.labels, s.ids, avoid::entity_class_table(*world.world));
      if (!error.empty()) {
        std::cerr << "h2rat_sim render: " << error << "\n";
        return 1;
      }
    }
    if (!a.video.empty()) {
      cv::VideoWriter writer(a.video, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), options.clip_fps,
                             cv::Size(cases::kFrameSize, cases::kFrameSize));
      if (!writer.isOpened()) {
        std::cerr << "h2rat_sim render: cannot open a video writer for '" << a.video << "'\n";
        return 1;
      }
      for (const cv::Mat& f : s.clip) writer.write(f);
    }
    std::cout << nlohmann::json{{"case", info->id}, {"seed", a.seed}, {"moment", s.truth_json["moment"]},
                                {"target_pixels", s.truth.target_pixels}, {"boxes", s.truth_json["boxes"]}}
                     .dump()
              << "\n";
  } catch (const std::invalid_argument& e) {
    std::cerr << "h2rat_sim render: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "h2rat_sim render: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

void add_render(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("render", "Run an abnormal case to its reminder moment; write the frame and attention truth");
  auto args = std::make_shared<RenderArgs>();
  cmd->add_option("--case", args->case_id,
                  "case id: K-A1 K-A2 K-P1 K-P2 K-R1 K-R2 K-S1 K-S2 F-A1 F-A2 F-P1 F-P2 F-R1 F-R2 F-S1 F-S2, or an intent "
                  "case K-I1 K-I2 F-I1 F-I2 "
                  "(`h2rat_sim cases` says what each is)")
      ->required();
  cmd->add_option("--seed", args->seed, "scene seed (0..4294967295)")->required();
  cmd->add_option("--out", args->out, "the 448x448 frame at the moment, PNG")->required();
  cmd->add_option("--truth", args->truth, "attention truth, JSON (docs/dataset-format.md)")->required();
  cmd->add_option("--labels", args->labels,
                  "entity labels of the frame for h2rat_infer --labels: a JSON legend and, beside it, its id image "
                  "(LABELS without .json + .ids.png)");
  cmd->add_option("--intent", args->intent,
                  "intent cases (K-I1, K-I2, F-I1, F-I2): the candidate the person meant, as its index in the truth's "
                  "\"candidates\" or its entity name (default: drawn from the seed); the frame is the same for every one");
  cmd->add_option("--video", args->video, "a clip around the moment (2 s before, 1 s after), MP4");
  cmd->callback([args, &exit_code] { exit_code = run_render(*args); });
}

const h2rat::sim_cli::Registrar registrar(add_render);

}  // namespace
