#include "video.h"

#include <cmath>
#include <deque>

#include <opencv2/videoio.hpp>

namespace h2rat_infer {

using h2rat::Status;
using h2rat::StatusCode;

Status read_video_frames(const std::string& path, double at, int count, VideoFrames& out) {
  out = VideoFrames{};
  if (!(at >= 0) || !std::isfinite(at)) return Status::Error(StatusCode::invalid_argument, "--at %g: must be >= 0", at);
  cv::VideoCapture cap;
  try {
    cap.open(path, cv::CAP_ANY);
  } catch (const cv::Exception& e) {
    return Status::Error(StatusCode::bad_image, "cannot open video %s: %s", path.c_str(), e.err.c_str());
  }
  if (!cap.isOpened())
    return Status::Error(StatusCode::bad_image, "cannot open video %s (missing, unreadable or not a video)", path.c_str());
  const double fps = cap.get(cv::CAP_PROP_FPS);
  if (!(fps > 0) || !std::isfinite(fps))
    return Status::Error(StatusCode::bad_image, "video %s has no frame rate", path.c_str());
  out.fps = fps;
  const long target = static_cast<long>(std::floor(at * fps + 1e-9));
  const int before = (count - 1) / 2, after = count - 1 - before;
  // Decode sequentially (seeking is approximate in many containers; our clips are short) and keep a window.
  std::deque<cv::Mat> window;
  long index = -1, first = 0;
  cv::Mat frame;
  while (index < target + after && cap.read(frame)) {
    if (frame.empty()) break;
    ++index;
    window.push_back(frame.clone());
    if (static_cast<int>(window.size()) > before + 1 + after) {
      window.pop_front();
      ++first;
    }
    if (index < target && static_cast<int>(window.size()) > before) {
      window.pop_front();
      ++first;
    }
  }
  if (index < 0) return Status::Error(StatusCode::bad_image, "video %s has no frames", path.c_str());
  if (index < target)
    return Status::Error(StatusCode::bad_image, "--at %g s is beyond the end of %s (%ld frames at %g fps = %.3f s)",
                         at, path.c_str(), index + 1, fps, (index + 1) / fps);
  out.first_index = static_cast<int>(first);
  out.centre = static_cast<int>(target - first);
  out.frames.assign(window.begin(), window.end());
  return Status::Ok();
}

}  // namespace h2rat_infer
