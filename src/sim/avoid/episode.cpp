#include "sim/avoid/episode.h"

#include <cmath>
#include <stdexcept>

#include "sim/cases/nominal.h"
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

Episode::Episode(const cases::CaseInfo& info, std::uint32_t seed) : info_(info), seed_(seed) {}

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
  m.intent = intent_at_moment(info_, m.result, ex.world(), ex.layout());
  if (renderer) {
    const render::Camera camera = ex.layout().camera.resized(cases::kFrameSize, cases::kFrameSize);
    m.truth = cases::attention_truth(m.ids, camera, ex.world(), m.result.targets);
    m.labels = label_regions(m.ids, entity_class_table(ex.world()));
    m.truth_entity = attended_class(m.truth.attention, m.labels);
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
  Outcome out;
  out.judgement = r.judgement;
  none_ = out;
  return out;
}

Outcome Episode::corrected(int correction, const FrameHook& hook, double frame_interval) {
  if (correction < 0) return none(hook, frame_interval);
  cases::CaseExecution ex(info_, seed_);
  const cases::CaseResult r = ex.run(to_moment(hook, frame_interval));
  if (!r.moment_found)
    throw std::runtime_error(info_.id + " seed " + std::to_string(seed_) + ": no reminder moment");
  World& w = ex.world();
  const Intent intent = intent_at_moment(info_, r, w, ex.layout());
  const std::optional<Intent> fixed = apply_correction(correction, intent, w, ex.layout());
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
  const btRigidBody* object = w.find_body(ex.layout().scenario == scene::Scenario::kitchen ? "water_cup" : "gear_defective");
  come_to_rest(w, monitor, frame, object);
  out.judgement = monitor.judge(w);
  if (!rec.plan_error.empty()) out.judgement.measured["plan_stopped"] = rec.plan_error;
  return out;
}

}  // namespace h2rat::sim::avoid
