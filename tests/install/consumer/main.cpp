// Uses the installed libh2rat as a controller would: load a model, encode a frame's features once, answer a
// reminder, and run a Monitor on frames. Prints what it got; exit 0 only when every call succeeded.
//   h2rat_consumer MODEL.safetensors
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include <h2rat/h2rat.h>
#include <h2rat/monitor.h>
#include <h2rat/vision.h>

namespace {

// Features from the frame's mean colour: enough to drive a Monitor without the VGG16 trunk.
class MeanColourEncoder : public h2rat::FrameEncoder {
 public:
  explicit MeanColourEncoder(std::string sha) { info_.trunk_sha256 = std::move(sha); }
  h2rat::Status encode(const cv::Mat& image, float* features) noexcept override {
    if (image.empty()) return h2rat::Status::Error(h2rat::StatusCode::bad_image, "empty frame");
    const cv::Scalar m = cv::mean(image);
    for (int i = 0; i < h2rat::kFeatureCount; ++i) features[i] = static_cast<float>(std::fabs(std::sin(i * 0.01 + m[0])));
    return h2rat::Status::Ok();
  }
  const h2rat::EncoderInfo& info() const noexcept override { return info_; }

 private:
  h2rat::EncoderInfo info_;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: h2rat_consumer MODEL.safetensors\n");
    return 2;
  }
  std::printf("libh2rat %s\n", h2rat::version());
  std::shared_ptr<const h2rat::Model> model;
  h2rat::Status st = h2rat::Model::load(argv[1], model);
  if (!st) return std::fprintf(stderr, "load: %s\n", st.message()), 1;

  h2rat::Workspace ws(model);
  h2rat::EncodedFrame frame(model);
  std::vector<float> features(h2rat::kFeatureCount);
  for (int i = 0; i < h2rat::kFeatureCount; ++i) features[i] = static_cast<float>((i % 97) * 0.01);
  st = ws.encode(features.data(), features.size(), frame);
  h2rat::Assessment a;
  if (st) st = ws.assess(frame, "the gripper is too high", a);
  if (!st) return std::fprintf(stderr, "assess: %s\n", st.message()), 1;
  std::printf("workspace: %s %.3f, focus row %d col %d\n", h2rat::type_name(a.type),
              a.probabilities[static_cast<int>(a.type)], a.focus[0].row, a.focus[0].col);

  std::unique_ptr<h2rat::Monitor> monitor;
  st = h2rat::Monitor::open(model, std::make_unique<MeanColourEncoder>(model->trunk_sha256()), {}, monitor);
  if (!st) return std::fprintf(stderr, "monitor: %s\n", st.message()), 1;
  monitor->push_frame(cv::Mat(120, 160, CV_8UC3, cv::Scalar(20, 120, 200)), 0.0);
  if (!monitor->wait_for_encoded(1, std::chrono::seconds(30))) return std::fprintf(stderr, "monitor: no frame\n"), 1;
  h2rat::FrameInfo seen;
  st = monitor->assess("put it on the plate", a, &seen);
  if (!st) return std::fprintf(stderr, "monitor assess: %s\n", st.message()), 1;
  std::printf("monitor: frame %llu: %s %.3f\n", static_cast<unsigned long long>(seen.sequence),
              h2rat::type_name(a.type), a.probabilities[static_cast<int>(a.type)]);
  std::printf("ok\n");
  return 0;
}
