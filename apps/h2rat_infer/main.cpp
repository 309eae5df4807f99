// h2rat_infer: runs the engine on a camera frame from the command line.
//
//   h2rat_infer --image frame.png --dump-features features.npy [--trunk T.onnx] [--backend auto|opencv|onednn]
//               [--precision auto|fp32|bf16|int8] [--threads N]
//
// writes the frame's VGG16 pool5 features as a float32 .npy of shape (14, 14, 512), region-major. The
// reminder path (--reminder, --json, --overlay, ...) joins this tool with the trained model (issue 8).
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>

#include "exit_codes.h"
#include "h2rat/h2rat.h"
#include "h2rat/vision.h"
#include "npy.h"

namespace h2rat_infer {
namespace {

struct Options {
  std::string image;
  std::string dump_features;
  std::string trunk;
  std::string backend = "auto";
  std::string precision = "auto";
  int threads = 0;
};

void add_options(CLI::App& app, Options& o) {
  app.add_option("--image", o.image, "The camera frame (any image OpenCV reads: PNG, JPEG, 16-bit, grey...)");
  app.add_option("--dump-features", o.dump_features,
                 "Write the frame's pool5 features to this float32 .npy, shape (14, 14, 512), region-major");
  app.add_option("--trunk", o.trunk, "The VGG16 trunk ONNX (default: $H2RAT_TRUNK, then third_party_weights/)");
  app.add_option("--backend", o.backend, "Trunk backend: auto, opencv or onednn")
      ->check(CLI::IsMember({"auto", "opencv", "onednn"}));
  app.add_option("--precision", o.precision, "Trunk precision: auto, fp32, bf16 or int8")
      ->check(CLI::IsMember({"auto", "fp32", "bf16", "int8"}));
  app.add_option("--threads", o.threads, "Threads for the trunk (0 = all cores)")->check(CLI::NonNegativeNumber);
  app.set_version_flag("--version", std::string("h2rat_infer ") + h2rat::version());
  app.footer(kExitCodeHelp);
}

int fail(const char* what, const h2rat::Status& s) {
  std::fprintf(stderr, "h2rat_infer: %s: %s\n", what, s.message());
  return exit_code_for(s);
}

// Reads the frame as stored (16-bit and alpha kept: the encoder's preprocessing handles them).
int read_image(const std::string& path, cv::Mat& image) {
  try {
    image = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    std::fprintf(stderr, "h2rat_infer: cannot read image %s: %s\n", path.c_str(), e.err.c_str());
    return kExitUnreadableInput;
  }
  if (image.empty()) {
    std::fprintf(stderr, "h2rat_infer: cannot read image %s (missing, unreadable or not an image)\n",
                 path.c_str());
    return kExitUnreadableInput;
  }
  return kExitOk;
}

int open_encoder(const Options& o, std::unique_ptr<h2rat::FrameEncoder>& encoder) {
  h2rat::EncoderOptions eo;
  eo.trunk_path = o.trunk;
  eo.threads = o.threads;
  h2rat::parse_backend(o.backend, eo.backend);  // validated by CLI11 already
  h2rat::parse_precision(o.precision, eo.precision);
  const h2rat::Status s = h2rat::FrameEncoder::open(eo, encoder);
  return s ? kExitOk : fail("cannot open the trunk", s);
}

int dump_features(const Options& o) {
  cv::Mat image;
  if (int rc = read_image(o.image, image); rc != kExitOk) return rc;
  std::unique_ptr<h2rat::FrameEncoder> encoder;
  if (int rc = open_encoder(o, encoder); rc != kExitOk) return rc;
  std::vector<float> features(h2rat::kFeatureCount);
  const auto start = std::chrono::steady_clock::now();
  if (h2rat::Status s = encoder->encode(image, features.data()); !s) return fail("cannot encode the frame", s);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  const std::vector<int> shape{h2rat::kGridSize, h2rat::kGridSize, h2rat::kFeatureChannels};
  if (h2rat::Status s = write_npy_float32(o.dump_features, shape, features.data()); !s) {
    return fail("cannot write the features", s);
  }
  const h2rat::EncoderInfo& info = encoder->info();
  std::fprintf(stderr, "h2rat_infer: wrote %s (14x14x512 float32) in %.0f ms with %s %s (%s), trunk %.12s\n",
               o.dump_features.c_str(), ms, h2rat::backend_name(info.backend),
               h2rat::precision_name(info.precision), info.isa.c_str(), info.trunk_sha256.c_str());
  return kExitOk;
}

int run(const Options& o) {
  if (o.image.empty()) {
    std::fprintf(stderr, "h2rat_infer: --image is required (see --help)\n");
    return kExitUsage;
  }
  if (!o.dump_features.empty()) return dump_features(o);
  std::fprintf(stderr, "h2rat_infer: nothing to do: give --dump-features OUT.npy (see --help)\n");
  return kExitUsage;
}

}  // namespace
}  // namespace h2rat_infer

int main(int argc, char** argv) {
  CLI::App app{"h2rat_infer: human-to-robot attention transfer on a camera frame"};
  h2rat_infer::Options options;
  h2rat_infer::add_options(app, options);
  // Our messages say what failed; OpenCV's own warnings (imread's "can't open/read file") only repeat them.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 returns 0 for --help/--version and its own non-zero codes otherwise; ours is 2 for usage.
    const int rc = app.exit(e);
    return rc == 0 ? h2rat_infer::kExitOk : h2rat_infer::kExitUsage;
  }
  return h2rat_infer::run(options);
}
