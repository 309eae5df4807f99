// h2rat_calibrate: picks the static int8 scales of the oneDNN trunk from a set of frames and writes them
// beside the trunk ("<trunk>.int8-calibration.json"), where --precision int8 finds them.
//
//   h2rat_calibrate [--trunk third_party_weights/vgg16-trunk.onnx] [--threads 2] IMAGE_OR_FOLDER...
//
// The frames should be what the encoder will see: the simulator's camera frames. Until the simulator
// exists, run it on the committed test images (tests/vision/images) and say so with --frames.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <unistd.h>

#include "h2rat/vision.h"
#include "vision/onednn/int8_calibration.h"
#include "vision/trunk_manifest.h"

namespace {

namespace fs = std::filesystem;

bool is_image(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" || ext == ".tiff";
}

// Files as given; folders contribute their images, sorted, so the calibration is reproducible.
bool expand_inputs(const std::vector<std::string>& inputs, std::vector<std::string>& images) {
  for (const std::string& in : inputs) {
    std::error_code ec;
    if (fs::is_directory(in, ec)) {
      std::vector<std::string> found;
      for (const auto& e : fs::directory_iterator(in, ec))
        if (e.is_regular_file() && is_image(e.path())) found.push_back(e.path().string());
      std::sort(found.begin(), found.end());
      if (found.empty()) {
        std::fprintf(stderr, "h2rat_calibrate: %s holds no images\n", in.c_str());
        return false;
      }
      images.insert(images.end(), found.begin(), found.end());
    } else if (fs::is_regular_file(in, ec)) {
      images.push_back(in);
    } else {
      std::fprintf(stderr, "h2rat_calibrate: %s: no such file or folder\n", in.c_str());
      return false;
    }
  }
  return true;
}

void draw_progress(int done, int total) {
  constexpr int kWidth = 30;
  const int fill = total > 0 ? kWidth * done / total : kWidth;
  std::string bar(static_cast<size_t>(fill), '#');
  bar.resize(kWidth, '.');
  const bool tty = ::isatty(2) != 0;
  std::fprintf(stderr, "%scalibrating [%s] %d/%d trunk runs%s", tty ? "\r" : "", bar.c_str(), done, total,
               tty && done < total ? "" : "\n");
  std::fflush(stderr);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Chooses the int8 scales of h2rat's oneDNN trunk from a set of frames."};
  std::string trunk, output;
  std::string frames = "user-supplied frames";
  int threads = 0;
  std::vector<std::string> inputs;
  app.add_option("--trunk", trunk, "trunk ONNX (default: the usual search, as h2rat_infer)");
  app.add_option("--output", output, "calibration file (default: <trunk>.int8-calibration.json)");
  app.add_option("--frames", frames, "where the frames come from, in words (recorded in the file)");
  app.add_option("--threads", threads, "threads (0 = all cores)")->check(CLI::NonNegativeNumber);
  app.add_option("images", inputs, "image files or folders of images")->required();
  CLI11_PARSE(app, argc, argv);

  std::vector<std::string> images;
  if (!expand_inputs(inputs, images)) return 2;
  std::string trunk_path;
  if (h2rat::Status st = h2rat::find_trunk(trunk, trunk_path); !st) {
    std::fprintf(stderr, "h2rat_calibrate: %s\n", st.message());
    return 3;
  }
  if (output.empty()) output = h2rat::onednn::int8_calibration_path(trunk_path);

  h2rat::EncoderOptions options;
  options.trunk_path = trunk_path;
  options.threads = threads;
  h2rat::onednn::Int8Calibration calibration;
  std::fprintf(stderr, "h2rat_calibrate: %zu frames, trunk %s\n", images.size(), trunk_path.c_str());
  const h2rat::Status st = h2rat::onednn::calibrate_int8(options, images, frames, calibration, draw_progress);
  if (!st) {
    std::fprintf(stderr, "h2rat_calibrate: %s\n", st.message());
    return st.code() == h2rat::StatusCode::bad_image ? 2 : 3;
  }
  if (const h2rat::Status w = h2rat::onednn::write_int8_calibration(output, calibration); !w) {
    std::fprintf(stderr, "h2rat_calibrate: %s\n", w.message());
    return 4;
  }
  std::printf("%-8s %10s %12s\n", "conv", "clip", "largest seen");
  for (size_t i = 0; i < calibration.layers.size(); ++i)
    std::printf("%-8s %10.2f %12.2f\n", calibration.layers[i].c_str(), calibration.ranges.conv_output_max[i],
                calibration.observed_max[i]);
  std::printf("wrote %s\n", output.c_str());
  return 0;
}
