// h2rat::Monitor: the engine inside a controller loop. The camera thread pushes frames as they come; a
// background thread keeps the NEWEST one encoded (trunk + the head's frame half); a reminder is then answered
// at the cost of the reminder path only (tokenizer, LSTM, two attention layers: microseconds).
//
// Semantics (what "the frame the human saw" means here):
//   - push_frame() copies the frame into the single pending slot and returns; a frame still pending when the
//     next one arrives is dropped (counted in Stats::dropped). It never waits for the encoder: the only lock
//     it takes guards a pointer swap.
//   - the encoder thread takes the pending frame, encodes it, then publishes it as the current frame.
//   - assess() answers against the current frame at the moment of the call: the newest frame whose encoding
//     had FINISHED. It is therefore up to one encode time (plus the frame interval) older than the newest
//     pushed frame; FrameInfo says which frame it was (sequence number, the caller's timestamp, age), so a
//     controller can tell how stale the answer is. Frames pushed after the call never change its answer.
//   - memory is bounded: three image buffers (being copied in, pending, being encoded) and two encoded frames
//     (current and being built), whatever the push rate.
//   - assess() may be called from any thread; concurrent calls are serialised (each takes microseconds).
//
//   std::unique_ptr<h2rat::Monitor> monitor;
//   h2rat::Status st = h2rat::Monitor::open(model, h2rat::MonitorOptions{}, monitor);
//   camera thread:   monitor->push_frame(image, t);
//   reminder thread: h2rat::Assessment a; h2rat::FrameInfo seen;
//                    st = monitor->assess("you're about to knock the cup over", a, &seen);
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string_view>

#include <opencv2/core.hpp>

#include "h2rat/h2rat.h"
#include "h2rat/vision.h"

namespace h2rat {

struct MonitorOptions {
  EncoderOptions encoder;             // which trunk and backend the encoder thread uses
  bool allow_trunk_mismatch = false;  // see check_trunk()
  AssessOptions assess;               // border used by assess()
};

// Which frame an assessment was made on.
struct FrameInfo {
  std::uint64_t sequence = 0;  // 1 for the first frame pushed, 2 for the next...
  double timestamp = 0;        // as given to push_frame()
  double age_ms = 0;           // from that frame's push_frame() to the assess() call
};

struct MonitorStats {
  std::uint64_t pushed = 0;      // frames given to push_frame()
  std::uint64_t encoded = 0;     // frames encoded and published
  std::uint64_t dropped = 0;     // frames replaced in the pending slot before the encoder took them
  std::uint64_t failed = 0;      // frames the encoder refused (bad image...)
  double last_encode_ms = 0;     // trunk + head frame half of the last published frame
  Status last_error;             // the last encode failure (ok when none)
};

class H2RAT_API Monitor {
 public:
  // Opens the trunk (FrameEncoder::open), checks it against the model and starts the encoder thread.
  static Status open(std::shared_ptr<const Model> model, const MonitorOptions& options,
                     std::unique_ptr<Monitor>& out) noexcept;
  // Same with an encoder the caller made (another backend, a test double); the Monitor owns it.
  static Status open(std::shared_ptr<const Model> model, std::unique_ptr<FrameEncoder> encoder,
                     const MonitorOptions& options, std::unique_ptr<Monitor>& out) noexcept;
  ~Monitor();  // stops the encoder thread (waits for the frame it is encoding, if any)
  Monitor(const Monitor&) = delete;
  Monitor& operator=(const Monitor&) = delete;

  // Copies the frame (any image FrameEncoder::encode accepts) into the pending slot. region_entity, when given,
  // labels each region with an entity of the model (see EncodedFrame::region_entity) so corrections can be
  // named. Copying is the only work done here (about 1 ms for a 1280x720 frame).
  void push_frame(const cv::Mat& frame, double timestamp,
                  const std::array<std::int16_t, kNumRegions>* region_entity = nullptr);

  // Answers against the current frame (see above); invalid_argument before any frame was encoded or for a
  // reminder with no words. Allocates nothing and never throws.
  Status assess(std::string_view reminder, Assessment& out, FrameInfo* seen = nullptr) noexcept;

  // Waits until a frame with sequence >= min_sequence is published (true) or the timeout passes (false).
  bool wait_for_encoded(std::uint64_t min_sequence, std::chrono::milliseconds timeout);

  MonitorStats stats() const;
  const EncoderInfo& encoder_info() const noexcept;
  const Model& model() const noexcept;

  struct Impl;

 private:
  explicit Monitor(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace h2rat
