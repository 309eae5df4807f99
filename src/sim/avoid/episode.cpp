#include "sim/avoid/episode.h"

#include <cmath>
#include <stdexcept>

#include "sim/cases/nominal.h"
#include "sim/cases/sample.h"
#include "sim/scene/scene_view.h"

namespace h2rat::sim::avoid {
namespace {

cases::RunOptions to_moment(const FrameHook& hook, double frame_interval) {
  cases::RunOptions o;
  o.stop_at_moment = true;
  if (hook) {
    o.frame_interval = frame_interval;
    o.on_frame = [hook](const World& w, double, bool after) { hook(w, after); };
  }
  return o;
}

}  // namespace

Episode::Episode(const cases::CaseInfo& info, std::uint32_t seed, int intended)
    : info_(info), seed_(seed), intended_(info.intent() ? intended : -1) {}

void Episode::resolve_intended(const cases::CaseResult& r) {
  if (!info_.intent() || !candidates_.empty()) return;
  const int n = static_cast<int>(r.candidates.size());
  if (intended_ < 0) intended_ = cases::default_intended(seed_, n, r.robot_target);
  if (intended_ < 0 || intended_ >= n || intended_ == r.robot_target)
    throw std::invalid_argument(info_.id + " seed " + std::to_string(seed_) + ": intended candidate " +
                                std::to_string(intended_) + " is none of the others of its " + std::to_string(n) +
                                " candidates (the robot goes for " + std::to_string(r.robot_target) + ")");
  candidates_ = r.candidates;
}

cases::Task Episode::task() const {
  if (!info_.intent()) return cases::scene_task(info_.scenario);
  if (candidates_.empty()) throw std::logic_error(info_.id + ": the episode's task is known once its moment is found");
  return cases::intended_task(info_, candidates_[static_cast<size_t>(intended_)]);
}

const Moment& Episode::moment(render::OffscreenRenderer* renderer) {
  if (moment_ && (!renderer || !moment_->frame.empty())) return *moment_;
  Moment m;
  cases::CaseExecution ex(info_, seed_);
  cases::RunOptions o = to_moment({}, 1.0);
  if (renderer) {
    o.on_moment = [&](const World& w) {
      const scene::RenderedView view = scene::render_view(w, ex.layout(), *renderer, cases::kFrameSize, cases::kFrameSize);
      m.frame = view.color;
      m.ids = view.ids;
    };
  }
  m.result = ex.run(o);
  if (!m.result.moment_found)
    throw std::runtime_error(info_.id + " seed " + std::to_string(seed_) + ": no reminder moment (" +
                             (m.result.plan_error.empty() ? "the rule never fired" : m.result.plan_error) + ")");
  resolve_intended(m.result);
  m.intended = intended_;
  // An intent case's truth is the intended candidate's (as in the dataset's truth JSON).
  if (info_.intent()) m.result.targets = {m.result.candidates[static_cast<size_t>(intended_)].target};
  m.intent = intent_at_moment(info_, m.result, ex.world(), ex.layout());
  if (renderer) {
    const render::Camera camera = ex.layout().camera.resized(cases::kFrameSize, cases::kFrameSize);
    m.truth = cases::attention_truth(m.ids, camera, ex.world(), m.result.targets);
    m.labels = label_regions(m.ids, entity_class_table(ex.world()));
    m.truth_entity = attended_class(m.truth.attention, m.labels);
    for (const cases::AttentionTruth& t : cases::candidate_truths(m.ids, camera, ex.world(), m.result.candidates))
      m.candidate_maps.push_back(t.attention);
  }
  moment_ = std::move(m);
  return *moment_;
}

Outcome Episode::none(const FrameHook& hook, double frame_interval) {
  if (none_ && !hook) return *none_;
  cases::CaseExecution ex(info_, seed_);
  cases::RunOptions o = to_moment(hook, frame_interval);
  o.stop_at_moment = false;
  const cases::CaseResult r = ex.run(o);
  if (!r.moment_found)
    throw std::runtime_error(info_.id + " seed " + std::to_string(seed_) + ": no reminder moment");
  resolve_intended(r);
  Outcome out;
  out.judgement = r.judgement;
  if (info_.intent()) {
    // Left alone it did the scene's own task (or not); the person wanted the intended one.
    out.judgement = ex.monitor().judge(ex.world(), task());
    if (r.judgement.measured.contains("plan_stopped")) out.judgement.measured["plan_stopped"] = r.judgement.measured["plan_stopped"];
  }
  none_ = out;
  return out;
}

Outcome Episode::corrected(int correction, const FrameHook& hook, double frame_interval) {
  if (correction < 0) return none(hook, frame_interval);
  return finish([correction](const Intent& in, const World& w, const scene::SceneLayout& L, const cases::CaseResult&) {
    return apply_correction(correction, in, w, L);
  }, hook, frame_interval);
}

Outcome Episode::to_candidate(int k, const FrameHook& hook, double frame_interval) {
  if (!info_.intent()) throw std::invalid_argument("to_candidate: " + info_.id + " has no candidates");
  return finish([k, this](const Intent& in, const World&, const scene::SceneLayout& L, const cases::CaseResult& r) {
    if (k < 0 || k >= static_cast<int>(r.candidates.size()))
      throw std::invalid_argument(info_.id + " seed " + std::to_string(seed_) + ": no candidate " + std::to_string(k));
    return apply_candidate(r.candidates[static_cast<size_t>(k)], in, L);
  }, hook, frame_interval);
}

Outcome Episode::finish(const Change& change, const FrameHook& hook, double frame_interval) {
  cases::CaseExecution ex(info_, seed_);
  const cases::CaseResult r = ex.run(to_moment(hook, frame_interval));
  if (!r.moment_found)
    throw std::runtime_error(info_.id + " seed " + std::to_string(seed_) + ": no reminder moment");
  resolve_intended(r);
  World& w = ex.world();
  const Intent intent = intent_at_moment(info_, r, w, ex.layout());
  const std::optional<Intent> fixed = change(intent, w, ex.layout(), r);
  if (!fixed) return none(hook, frame_interval);  // asks for what the robot already does: it carries on
  Outcome out;
  out.corrected = true;
  cases::TaskMonitor& monitor = ex.monitor();
  double next_frame = w.time();
  auto frame = [&] {
    if (hook && w.time() >= next_frame) {
      hook(w, true);
      next_frame += frame_interval;
    }
  };
  const Recovery rec = execute_intent(w, ex.layout(), *fixed, [&] {
    monitor.observe(w);
    frame();
  }, w.time() + cases::kCorrectionSeconds);
  out.plan_error = rec.plan_error;
  out.steps = rec.steps;
  // The task object watched while it comes to rest: a gear rattling in the bin is judged once it lies still.
  const cases::Task t = task();
  come_to_rest(w, monitor, frame, w.find_body(t.object));
  out.judgement = monitor.judge(w, t);
  if (!rec.plan_error.empty()) out.judgement.measured["plan_stopped"] = rec.plan_error;
  return out;
}

}  // namespace h2rat::sim::avoid
