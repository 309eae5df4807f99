// h2rat_ros: the engine as a ROS 1 node. It keeps the newest camera frame encoded (an h2rat::Monitor) and
// answers each reminder, in microseconds, on the frame whose encoding had finished when the reminder came.
//
//   h2rat_ros [_image_topic:=/camera/image_raw] [_reminder_topic:=/h2rat/reminder] [_model:=FILE] [_trunk:=FILE]
//             [_backend:=auto] [_precision:=auto] [_algorithm:=auto] [_threads:=0] [_border:=-1]
//             [_allow_trunk_mismatch:=false] [_frame_timeout:=10.0]
//
// Subscribes ~image_topic (sensor_msgs/Image: bgr8, rgb8, mono8) and ~reminder_topic (std_msgs/String);
// publishes /h2rat/assessment (std_msgs/String: h2rat_infer's --json object plus "reminder" and "frame", the
// stamp, seq and frame_id of the image it was made on; {"error", "code", "reminder"} when a reminder cannot be
// answered) and /h2rat/overlay (sensor_msgs/Image bgr8: the frame with the attention heat map, when someone
// subscribes). A malformed image is logged (ROS error) and skipped; a missing model or trunk is a ROS fatal
// error and the node exits 1 without answering. docs/python-and-ros.md has the whole schema.
#include <chrono>
#include <cstdio>
#include <deque>
#include <memory>
#include <mutex>
#include <string>

#include <nlohmann/json.hpp>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/String.h>

#include "encoder_cli.h"
#include "h2rat/h2rat.h"
#include "h2rat/monitor.h"
#include "h2rat/vision.h"
#include "image_message.h"
#include "model_search.h"
#include "overlay.h"
#include "report.h"

namespace h2rat_ros {
namespace {

using Clock = std::chrono::steady_clock;

// What the node remembers of a pushed frame, to name it in the answer (and draw the overlay on it).
struct PushedFrame {
  std::uint64_t sequence = 0;        // the Monitor's: 1 for the first frame pushed
  std_msgs::Header header;
  sensor_msgs::ImageConstPtr message;  // kept only while /h2rat/overlay has subscribers (`image` may point into it)
  cv::Mat image;
  int width = 0, height = 0;           // of the image, for the answer's boxes in its pixels
};

struct Params {
  std::string image_topic = "/camera/image_raw", reminder_topic = "/h2rat/reminder";
  std::string assessment_topic = "/h2rat/assessment", overlay_topic = "/h2rat/overlay";
  std::string model, trunk, backend = "auto", precision = "auto", algorithm = "auto";
  int threads = 0, border = -1;
  bool allow_trunk_mismatch = false;
  double frame_timeout = 10.0;  // seconds a reminder waits for the first frame's encoding
};

Params read_params(const ros::NodeHandle& pnh) {
  Params p;
  pnh.param("image_topic", p.image_topic, p.image_topic);
  pnh.param("reminder_topic", p.reminder_topic, p.reminder_topic);
  pnh.param("assessment_topic", p.assessment_topic, p.assessment_topic);
  pnh.param("overlay_topic", p.overlay_topic, p.overlay_topic);
  pnh.param("model", p.model, p.model);
  pnh.param("trunk", p.trunk, p.trunk);
  pnh.param("backend", p.backend, p.backend);
  pnh.param("precision", p.precision, p.precision);
  pnh.param("algorithm", p.algorithm, p.algorithm);
  pnh.param("threads", p.threads, p.threads);
  pnh.param("border", p.border, p.border);
  pnh.param("allow_trunk_mismatch", p.allow_trunk_mismatch, p.allow_trunk_mismatch);
  pnh.param("frame_timeout", p.frame_timeout, p.frame_timeout);
  return p;
}

class Node {
 public:
  // Loads the model and opens the trunk (as h2rat_infer: the same default search); false after a ROS_FATAL.
  bool start(ros::NodeHandle& nh, const ros::NodeHandle& pnh) {
    p_ = read_params(pnh);
    std::string path = p_.model;
    if (path.empty()) {
      std::string searched;
      path = h2rat_infer::find_default_model(searched);
      if (path.empty()) {
        ROS_FATAL("h2rat_ros: no model at %s; set ~model or H2RAT_MODEL", searched.c_str());
        return false;
      }
    }
    if (h2rat::Status s = h2rat::Model::load(path, model_); !s) {
      ROS_FATAL("h2rat_ros: cannot load the model %s: %s", path.c_str(), s.message());
      return false;
    }
    model_path_ = path;
    if (p_.threads < 0) {
      ROS_FATAL("h2rat_ros: ~threads must be >= 0 (0 = all cores)");
      return false;
    }
    h2rat_cli::EncoderFlags flags;
    flags.trunk = p_.trunk;
    flags.backend = p_.backend;
    flags.precision = p_.precision;
    flags.algorithm = p_.algorithm;
    flags.threads = p_.threads;
    std::unique_ptr<h2rat::FrameEncoder> encoder;
    if (h2rat::Status s = h2rat_cli::open_encoder(flags, encoder); !s) {
      ROS_FATAL("h2rat_ros: cannot open the trunk: %s", s.message());
      return false;
    }
    h2rat::MonitorOptions options;
    options.allow_trunk_mismatch = p_.allow_trunk_mismatch;
    options.assess.border = p_.border;
    if (h2rat::Status s = h2rat::Monitor::open(model_, std::move(encoder), options, monitor_); !s) {
      ROS_FATAL("h2rat_ros: %s", s.message());
      return false;
    }
    const h2rat::EncoderInfo& info = monitor_->encoder_info();
    ROS_INFO("h2rat_ros: model %s, trunk %s (%s %s %s, %s); frames from %s, reminders from %s, answers on %s",
             path.c_str(), info.trunk_path.c_str(), h2rat::backend_name(info.backend),
             h2rat::precision_name(info.precision), h2rat::algorithm_name(info.algorithm), info.isa.c_str(), nh.resolveName(p_.image_topic).c_str(),
             nh.resolveName(p_.reminder_topic).c_str(), nh.resolveName(p_.assessment_topic).c_str());
    assessment_pub_ = nh.advertise<std_msgs::String>(p_.assessment_topic, 10);
    if (!p_.overlay_topic.empty()) overlay_pub_ = nh.advertise<sensor_msgs::Image>(p_.overlay_topic, 1);
    image_sub_ = nh.subscribe(p_.image_topic, 1, &Node::on_image, this, ros::TransportHints().tcpNoDelay());
    reminder_sub_ = nh.subscribe(p_.reminder_topic, 10, &Node::on_reminder, this);
    return true;
  }

 private:
  static constexpr std::size_t kHistory = 32;  // frames remembered; the current one is at most a few behind

  bool want_overlay() const { return overlay_pub_ && overlay_pub_.getNumSubscribers() > 0; }

  void on_image(const sensor_msgs::ImageConstPtr& msg) {
    cv::Mat image;
    std::string error;
    if (!image_to_mat(*msg, image, error)) {
      ROS_ERROR("h2rat_ros: image %u on %s skipped: %s", msg->header.seq, image_sub_.getTopic().c_str(),
                error.c_str());
      return;
    }
    monitor_->push_frame(image, msg->header.stamp.toSec());
    PushedFrame f;
    f.sequence = ++pushed_;  // callbacks run one at a time (ros::spin), so this matches the Monitor's count
    f.header = msg->header;
    f.width = image.cols;
    f.height = image.rows;
    if (want_overlay()) {
      f.message = msg;
      f.image = image;
    }
    std::lock_guard<std::mutex> lock(history_mutex_);
    history_.push_back(std::move(f));
    if (history_.size() > kHistory) history_.pop_front();
  }

  void publish(const nlohmann::json& j) {
    std_msgs::String out;
    out.data = h2rat_infer::dump_line(j);
    assessment_pub_.publish(out);
  }

  void refuse(const std::string& reminder, const char* code, const std::string& message) {
    ROS_ERROR("h2rat_ros: reminder \"%s\" not answered: %s", reminder.c_str(), message.c_str());
    publish({{"error", message}, {"code", code}, {"reminder", reminder}});
  }

  void on_reminder(const std_msgs::String::ConstPtr& msg) {
    const std::string& reminder = msg->data;
    if (pushed_ == 0) {
      refuse(reminder, "no_frame", "no camera frame received yet on " + image_sub_.getTopic());
      return;
    }
    // The first frame may still be in the trunk: wait for it (a later reminder never waits).
    if (monitor_->stats().encoded == 0 &&
        !monitor_->wait_for_encoded(1, std::chrono::milliseconds(static_cast<long long>(p_.frame_timeout * 1000)))) {
      const h2rat::MonitorStats s = monitor_->stats();
      refuse(reminder, "no_frame",
             s.failed > 0 ? std::string("no frame could be encoded: ") + s.last_error.message()
                          : "no frame encoded within ~frame_timeout");
      return;
    }
    h2rat::Assessment a;
    h2rat::FrameInfo seen;
    h2rat_infer::Timings t;
    const auto start = Clock::now();
    const h2rat::Status s = monitor_->assess(reminder, a, &seen);
    t.assess_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    if (!s) {
      refuse(reminder, h2rat::status_code_name(s.code()), s.message());
      return;
    }
    t.encode_ms = monitor_->stats().last_encode_ms;
    PushedFrame shown;
    const bool found = find(seen.sequence, shown);
    h2rat_infer::AnswerContext c =
        h2rat_infer::answer_context(model_path_, *model_, monitor_->encoder_info(), t, found ? shown.width : h2rat::kFrameSize,
                                    found ? shown.height : h2rat::kFrameSize);
    c.warnings = h2rat_infer::reminder_warnings(a);
    nlohmann::json j = h2rat_infer::assessment_json(*model_, a, c);
    j["reminder"] = reminder;
    nlohmann::json frame = {{"sequence", seen.sequence}, {"timestamp", seen.timestamp}, {"age_ms", seen.age_ms}};
    if (found) {
      frame["seq"] = shown.header.seq;
      frame["stamp"] = {{"secs", shown.header.stamp.sec}, {"nsecs", shown.header.stamp.nsec}};
      frame["frame_id"] = shown.header.frame_id;
    }
    j["frame"] = frame;
    publish(j);
    if (want_overlay()) publish_overlay(shown, a, reminder);
  }

  bool find(std::uint64_t sequence, PushedFrame& out) {
    std::lock_guard<std::mutex> lock(history_mutex_);
    for (const PushedFrame& f : history_)
      if (f.sequence == sequence) {
        out = f;
        return true;
      }
    return false;
  }

  void publish_overlay(const PushedFrame& shown, const h2rat::Assessment& a, const std::string& reminder) {
    if (shown.image.empty()) {
      ROS_WARN_THROTTLE(10, "h2rat_ros: no overlay: the frame answered on was pushed before %s had subscribers",
                        overlay_pub_.getTopic().c_str());
      return;
    }
    cv::Mat picture = h2rat_infer::render_overlay(shown.image, a, h2rat_infer::overlay_text(*model_, a, reminder));
    if (picture.type() != CV_8UC3) return;
    sensor_msgs::Image out;
    out.header = shown.header;
    out.height = static_cast<std::uint32_t>(picture.rows);
    out.width = static_cast<std::uint32_t>(picture.cols);
    out.encoding = "bgr8";
    out.is_bigendian = 0;
    out.step = static_cast<std::uint32_t>(picture.cols * 3);
    out.data.resize(out.step * out.height);
    for (int r = 0; r < picture.rows; ++r)
      std::copy(picture.ptr<std::uint8_t>(r), picture.ptr<std::uint8_t>(r) + out.step, &out.data[r * out.step]);
    overlay_pub_.publish(out);
  }

  Params p_;
  std::string model_path_;
  std::shared_ptr<const h2rat::Model> model_;
  std::unique_ptr<h2rat::Monitor> monitor_;
  ros::Publisher assessment_pub_, overlay_pub_;
  ros::Subscriber image_sub_, reminder_sub_;
  std::uint64_t pushed_ = 0;
  std::mutex history_mutex_;
  std::deque<PushedFrame> history_;
};

}  // namespace
}  // namespace h2rat_ros

int main(int argc, char** argv) {
  ros::init(argc, argv, "h2rat");
  ros::NodeHandle nh, pnh("~");
  h2rat_ros::Node node;
  if (!node.start(nh, pnh)) return 1;
  ros::spin();
  return 0;
}
