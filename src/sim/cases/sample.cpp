#include "sim/cases/sample.h"

#include <deque>
#include <stdexcept>

#include "sim/scene/scene_view.h"

namespace h2rat::sim::cases {

Sample make_sample(const CaseInfo& info, std::uint32_t seed, render::OffscreenRenderer& renderer,
                   const SampleOptions& options) {
  Sample s;
  CaseExecution execution(info, seed);
  RunOptions run;
  std::deque<cv::Mat> before;
  const size_t keep = static_cast<size_t>(options.clip_before * options.clip_fps) + 1;
  run.on_moment = [&](const World& w) {
    const scene::RenderedView view = scene::render_view(w, execution.layout(), renderer, kFrameSize, kFrameSize);
    s.frame = view.color;
    s.ids = view.ids;
  };
  if (options.clip) {
    run.frame_interval = 1.0 / options.clip_fps;
    run.continue_after_moment = options.clip_after;
    run.on_frame = [&](const World& w, double, bool after) {
      const scene::RenderedView view = scene::render_view(w, execution.layout(), renderer, kFrameSize, kFrameSize);
      if (after) {
        s.clip.push_back(view.color);
      } else {
        before.push_back(view.color);
        if (before.size() > keep) before.pop_front();
      }
    };
  }
  s.result = execution.run(run);
  if (!s.result.moment_found) {
    throw std::runtime_error(info.id + " seed " + std::to_string(seed) + ": no reminder moment (" +
                             (s.result.plan_error.empty() ? "the rule never fired" : s.result.plan_error) + ")");
  }
  if (options.clip) s.clip.insert(s.clip.begin(), before.begin(), before.end());
  const render::Camera camera = execution.layout().camera.resized(kFrameSize, kFrameSize);
  s.truth = attention_truth(s.ids, camera, execution.world(), s.result.targets);
  nlohmann::json& j = s.truth_json;
  j["case"] = info.id;
  j["scenario"] = scene::scenario_name(info.scenario);
  j["type"] = h2rat::type_name(info.type);
  j["seed"] = seed;
  j["attention"] = s.truth.attention;
  j["boxes"] = nlohmann::json::array();
  for (const NamedBox& b : s.truth.boxes) j["boxes"].push_back(box_json(b));
  j["objects"] = nlohmann::json::array();
  for (const NamedBox& b : s.truth.objects) j["objects"].push_back(box_json(b));
  j["moment"] = {{"time", s.result.moment_time}, {"rule", s.result.moment_rule}, {"variation", s.result.variation}};
  j["target_pixels"] = s.truth.target_pixels;
  return s;
}

}  // namespace h2rat::sim::cases
