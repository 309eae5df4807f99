// h2rat::Monitor (include/h2rat/monitor.h): newest-frame encoding on a background thread, reminders answered
// on the last published frame. Sees OpenCV only through cv::Mat (the frames it is given) and FrameEncoder.
//
// Threads and locks (members of Monitor::Impl):
//   push_mutex     serialises callers of push_frame() (normally only the camera thread: uncontended);
//   slot_mutex     guards the pending slot, the stop flag and the counters (slot_cv wakes the encoder
//                  thread): held for pointer swaps only;
//   current_mutex  guards the published frame (published_cv tells waiters a new one is out): held by assess()
//                  for the reminder path (microseconds) and by the encoder thread for one swap.
// The only nesting is push_mutex -> slot_mutex (push_frame); slot_mutex and current_mutex are never held
// together (stats() takes one, lets it go, then takes the other), so no order can invert.
// Three cv::Mat buffers circulate (incoming -> pending -> working -> incoming...) and two EncodedFrames
// (current <-> building), so memory stays fixed however fast frames arrive.
#include "h2rat/monitor.h"

#include <condition_variable>
#include <mutex>
#include <new>
#include <thread>
#include <utility>
#include <vector>

namespace h2rat {

namespace {
using Clock = std::chrono::steady_clock;
using EntityLabels = std::array<std::int16_t, kNumRegions>;

EntityLabels no_entities() {
  EntityLabels e;
  e.fill(-1);
  return e;
}
}  // namespace

struct H2RAT_LOCAL Monitor::Impl {
  Impl(std::shared_ptr<const Model> m, std::unique_ptr<FrameEncoder> enc, const MonitorOptions& o)
      : model(std::move(m)), encoder(std::move(enc)), assess_options(o.assess), encode_ws(model), assess_ws(model),
        features(kFeatureCount), current(std::make_unique<EncodedFrame>(model)),
        building(std::make_unique<EncodedFrame>(model)) {}

  // A frame plus what push_frame() was told about it.
  struct Slot {
    cv::Mat image;
    std::uint64_t sequence = 0;
    double timestamp = 0;
    Clock::time_point pushed_at;
    EntityLabels entities = no_entities();
  };

  void encoder_loop();
  bool take_pending(Slot& working);
  void publish(const Slot& working, double encode_ms);

  std::shared_ptr<const Model> model;
  std::unique_ptr<FrameEncoder> encoder;
  AssessOptions assess_options;
  Workspace encode_ws;  // encoder thread only
  Workspace assess_ws;  // under current_mutex_
  std::vector<float> features;

  std::mutex push_mutex;
  Slot incoming;  // under push_mutex

  mutable std::mutex slot_mutex;
  std::condition_variable slot_cv;
  Slot pending;
  bool has_pending = false;
  bool stop = false;
  std::uint64_t pushed = 0, dropped = 0, failed = 0;
  Status last_error;

  mutable std::mutex current_mutex;
  std::condition_variable published_cv;
  std::unique_ptr<EncodedFrame> current;   // under current_mutex
  FrameInfo current_info;                  // under current_mutex (age_ms unused here)
  Clock::time_point current_pushed_at;     // under current_mutex
  std::uint64_t encoded = 0;               // under current_mutex
  double last_encode_ms = 0;               // under current_mutex
  std::unique_ptr<EncodedFrame> building;  // encoder thread only

  std::thread thread;
};

bool Monitor::Impl::take_pending(Slot& working) {
  std::unique_lock<std::mutex> lock(slot_mutex);
  slot_cv.wait(lock, [&] { return stop || has_pending; });
  if (stop) return false;
  std::swap(working, pending);  // the encoder's old buffer goes back to the pushers
  has_pending = false;
  return true;
}

void Monitor::Impl::publish(const Slot& working, double encode_ms) {
  {
    std::lock_guard<std::mutex> lock(current_mutex);
    std::swap(current, building);
    current_info.sequence = working.sequence;
    current_info.timestamp = working.timestamp;
    current_pushed_at = working.pushed_at;
    last_encode_ms = encode_ms;
    ++encoded;
  }
  published_cv.notify_all();
}

void Monitor::Impl::encoder_loop() {
  Slot working;
  while (take_pending(working)) {
    const auto start = Clock::now();
    Status s = encoder->encode(working.image, features.data());
    if (s) s = encode_ws.encode(features.data(), features.size(), *building);
    if (!s) {
      std::lock_guard<std::mutex> lock(slot_mutex);
      ++failed;
      last_error = s;
      continue;
    }
    building->region_entity = working.entities;  // after encode(), which clears them
    publish(working, std::chrono::duration<double, std::milli>(Clock::now() - start).count());
  }
}

Monitor::Monitor(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Monitor::~Monitor() {
  {
    std::lock_guard<std::mutex> lock(impl_->slot_mutex);
    impl_->stop = true;
  }
  impl_->slot_cv.notify_all();
  if (impl_->thread.joinable()) impl_->thread.join();
}

Status Monitor::open(std::shared_ptr<const Model> model, const MonitorOptions& options,
                     std::unique_ptr<Monitor>& out) noexcept {
  std::unique_ptr<FrameEncoder> encoder;
  if (Status s = FrameEncoder::open(options.encoder, encoder); !s) return s;
  return open(std::move(model), std::move(encoder), options, out);
}

Status Monitor::open(std::shared_ptr<const Model> model, std::unique_ptr<FrameEncoder> encoder,
                     const MonitorOptions& options, std::unique_ptr<Monitor>& out) noexcept {
  out.reset();
  if (!model) return Status::Error(StatusCode::invalid_argument, "Monitor: no model");
  if (!encoder) return Status::Error(StatusCode::invalid_argument, "Monitor: no encoder");
  if (options.assess.border < -1 || options.assess.border > 6)
    return Status::Error(StatusCode::invalid_argument, "Monitor: border %d is outside [-1, 6]", options.assess.border);
  if (Status s = check_trunk(*model, *encoder, options.allow_trunk_mismatch); !s) return s;
  try {
    auto impl = std::make_unique<Impl>(std::move(model), std::move(encoder), options);
    Impl* raw = impl.get();
    impl->thread = std::thread([raw] { raw->encoder_loop(); });
    out.reset(new Monitor(std::move(impl)));
  } catch (const std::bad_alloc&) {
    return Status::Error(StatusCode::internal, "Monitor: out of memory");
  } catch (const std::exception& e) {
    return Status::Error(StatusCode::internal, "Monitor: cannot start the encoder thread: %s", e.what());
  }
  return Status::Ok();
}

void Monitor::push_frame(const cv::Mat& frame, double timestamp, const EntityLabels* region_entity) {
  Impl& m = *impl_;
  std::lock_guard<std::mutex> push_lock(m.push_mutex);
  frame.copyTo(m.incoming.image);  // reuses the buffer once sizes settle: no allocation per frame
  m.incoming.timestamp = timestamp;
  m.incoming.pushed_at = Clock::now();
  m.incoming.entities = region_entity ? *region_entity : no_entities();
  {
    std::lock_guard<std::mutex> lock(m.slot_mutex);
    m.incoming.sequence = ++m.pushed;
    if (m.has_pending) ++m.dropped;  // the encoder never saw it: a newer frame replaces it
    std::swap(m.incoming, m.pending);
    m.has_pending = true;
  }
  m.slot_cv.notify_one();
}

Status Monitor::assess(std::string_view reminder, Assessment& out, FrameInfo* seen) noexcept {
  Impl& m = *impl_;
  std::lock_guard<std::mutex> lock(m.current_mutex);
  if (m.encoded == 0)
    return Status::Error(StatusCode::invalid_argument, "Monitor: no frame has been encoded yet");
  const Status s = m.assess_ws.assess(*m.current, reminder, out, m.assess_options);
  if (s && seen) {
    *seen = m.current_info;
    seen->age_ms = std::chrono::duration<double, std::milli>(Clock::now() - m.current_pushed_at).count();
  }
  return s;
}

bool Monitor::wait_for_encoded(std::uint64_t min_sequence, std::chrono::milliseconds timeout) {
  Impl& m = *impl_;
  std::unique_lock<std::mutex> lock(m.current_mutex);
  return m.published_cv.wait_for(lock, timeout,
                                 [&] { return m.encoded > 0 && m.current_info.sequence >= min_sequence; });
}

MonitorStats Monitor::stats() const {
  MonitorStats s;
  {
    std::lock_guard<std::mutex> lock(impl_->slot_mutex);
    s.pushed = impl_->pushed;
    s.dropped = impl_->dropped;
    s.failed = impl_->failed;
    s.last_error = impl_->last_error;
  }
  std::lock_guard<std::mutex> lock(impl_->current_mutex);
  s.encoded = impl_->encoded;
  s.last_encode_ms = impl_->last_encode_ms;
  return s;
}

const EncoderInfo& Monitor::encoder_info() const noexcept { return impl_->encoder->info(); }
const Model& Monitor::model() const noexcept { return *impl_->model; }

}  // namespace h2rat
