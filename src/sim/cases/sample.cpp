#include "sim/cases/sample.h"

#include <deque>
#include <stdexcept>

#include "sim/scene/scene_view.h"

namespace h2rat::sim::cases {
namespace {

// The candidate `intent` names (an index or an entity), or the seed's default.
int resolve_intent(const std::string& intent, const CaseResult& r, std::uint32_t seed, const std::string& case_id) {
  const int n = static_cast<int>(r.candidates.size());
  int k = -1;
  if (intent.empty()) return default_intended(seed, n, r.robot_target);
  if (intent.find_first_not_of("0123456789") == std::string::npos && intent.size() < 4) {
    k = std::stoi(intent);
  } else {
    for (int i = 0; i < n; ++i)
      if (r.candidates[static_cast<size_t>(i)].entity == intent) k = i;
  }
  std::string known;
  for (int i = 0; i < n; ++i) known += (i ? ", " : "") + std::to_string(i) + " " + r.candidates[static_cast<size_t>(i)].entity;
  if (k < 0 || k >= n)
    throw std::invalid_argument(case_id + " seed " + std::to_string(seed) + ": --intent '" + intent +
                                "' is no candidate (" + known + ")");
  if (k == r.robot_target)
    throw std::invalid_argument(case_id + " seed " + std::to_string(seed) + ": --intent '" + intent +
                                "' is what the robot is going for; the person meant one of the others (" + known + ")");
  return k;
}

// "left", "middle" or "right": where the box's centre lies in the frame's width; null when unseen.
nlohmann::json frame_position(const AttentionTruth& t) {
  if (t.boxes.empty() || t.target_pixels == 0) return nullptr;
  const double x = 0.5 * (t.boxes.front().x0 + t.boxes.front().x1);
  return x < kFrameSize / 3.0 ? "left" : x < 2 * kFrameSize / 3.0 ? "middle" : "right";
}

nlohmann::json text_or_null(const std::string& s) { return s.empty() ? nlohmann::json(nullptr) : nlohmann::json(s); }

}  // namespace

int default_intended(std::uint32_t seed, int candidates, int robot_target) {
  if (candidates < 2) return -1;
  std::uint32_t h = seed * 0x85EBCA6Bu ^ 0xC2B2AE35u;
  h ^= h >> 13;
  h *= 0x27d4eb2fu;
  h ^= h >> 16;
  const int k = static_cast<int>(h % static_cast<std::uint32_t>(candidates - 1));  // among the others
  return k >= robot_target ? k + 1 : k;
}

std::vector<AttentionTruth> candidate_truths(const cv::Mat& ids, const render::Camera& camera, const World& world,
                                             const std::vector<Candidate>& candidates) {
  std::vector<AttentionTruth> out;
  for (const Candidate& c : candidates) out.push_back(attention_truth(ids, camera, world, {c.target}));
  return out;
}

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
  nlohmann::json& j = s.truth_json;
  if (info.intent()) {
    // The truth is the intended candidate's; every candidate's own map beside it.
    const int k = resolve_intent(options.intent, s.result, seed, info.id);
    s.result.targets = {s.result.candidates[static_cast<size_t>(k)].target};
    j["candidates"] = nlohmann::json::array();
    const std::vector<AttentionTruth> truths = candidate_truths(s.ids, camera, execution.world(), s.result.candidates);
    for (size_t i = 0; i < truths.size(); ++i) {
      const Candidate& c = s.result.candidates[i];
      const AttentionTruth& own = truths[i];
      j["candidates"].push_back({{"entity", c.entity}, {"kind", c.kind}, {"colour", text_or_null(c.colour)},
                                 {"position", frame_position(own)}, {"description", text_or_null(c.description)},
                                 {"attention", own.attention}, {"target_pixels", own.target_pixels}});
    }
    j["intended"] = k;
    j["robot_target"] = s.result.robot_target;
  } else if (!options.intent.empty()) {
    std::string ids;
    for (const CaseInfo& c : intent_cases()) ids += (ids.empty() ? "" : ", ") + c.id;
    throw std::invalid_argument(info.id + " is not an intent case: --intent is for " + ids);
  }
  s.truth = attention_truth(s.ids, camera, execution.world(), s.result.targets);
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
