#include "encoder_cli.h"

#include <cstdio>

#include <opencv2/imgcodecs.hpp>

namespace h2rat_cli {

using h2rat::Status;
using h2rat::StatusCode;

void add_encoder_flags(CLI::App& app, EncoderFlags& flags) {
  app.add_option("--trunk", flags.trunk, "The VGG16 trunk ONNX (default: $H2RAT_TRUNK, then third_party_weights/)");
  app.add_option("--backend", flags.backend, "Trunk backend: auto, opencv or onednn")
      ->check(CLI::IsMember({"auto", "opencv", "onednn"}));
  app.add_option("--precision", flags.precision, "Trunk precision: auto, fp32, bf16 or int8")
      ->check(CLI::IsMember({"auto", "fp32", "bf16", "int8"}));
  app.add_option("--algorithm", flags.algorithm,
                 "Trunk convolution: auto, direct or winograd (fp32 Winograd F(4x4,3x3), oneDNN backend)")
      ->check(CLI::IsMember({"auto", "direct", "winograd"}));
  app.add_option("--threads", flags.threads, "Threads for the trunk (0 = all cores)")->check(CLI::NonNegativeNumber);
}

void add_recurrent_flag(CLI::App& app, h2rat::Recurrent& recurrent) {
  app.add_option_function<std::string>(
         "--recurrent", [&recurrent](const std::string& name) { h2rat::parse_recurrent(name, recurrent); },
         std::string("The reminder path's recurrent weights: fp32 (as in the file), fp16, bf16, int8, or auto (the "
                     "smallest whose answers match fp32's on a probe at load; default ") +
             h2rat::recurrent_name(recurrent) + ")")
      ->check(CLI::IsMember({"fp32", "fp16", "bf16", "int8", "auto"}));
}

std::string reminder_path_version(h2rat::Recurrent recurrent) {
  return std::string(" (reminder path: ") + h2rat::reminder_kernel() + " kernel, --recurrent " +
         h2rat::recurrent_name(recurrent) + ")";
}

Status open_encoder(const EncoderFlags& flags, std::unique_ptr<h2rat::FrameEncoder>& out) noexcept {
  h2rat::EncoderOptions eo;
  eo.trunk_path = flags.trunk;
  eo.threads = flags.threads;
  if (!h2rat::parse_backend(flags.backend, eo.backend))
    return Status::Error(StatusCode::invalid_argument, "unknown backend '%s' (auto, opencv or onednn)",
                         flags.backend.c_str());
  if (!h2rat::parse_precision(flags.precision, eo.precision))
    return Status::Error(StatusCode::invalid_argument, "unknown precision '%s' (auto, fp32, bf16 or int8)",
                         flags.precision.c_str());
  if (!h2rat::parse_algorithm(flags.algorithm, eo.algorithm))
    return Status::Error(StatusCode::invalid_argument, "unknown algorithm '%s' (auto, direct or winograd)",
                         flags.algorithm.c_str());
  return h2rat::FrameEncoder::open(eo, out);
}

std::string cache_tag(const h2rat::EncoderInfo& info) {
  std::string tag = std::string(h2rat::backend_name(info.backend)) + "-" + h2rat::precision_name(info.precision);
  if (info.algorithm == h2rat::Algorithm::winograd) tag += "-winograd";
  return tag;
}

Status read_frame(const std::string& path, cv::Mat& image) noexcept {
  try {
    image = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return Status::Error(StatusCode::bad_image, "%s: %s", path.c_str(), e.err.c_str());
  } catch (const std::exception& e) {
    return Status::Error(StatusCode::bad_image, "%s: %s", path.c_str(), e.what());
  }
  if (image.empty()) return Status::Error(StatusCode::bad_image, "%s: missing or not an image", path.c_str());
  return Status::Ok();
}

int report_failure(const char* program, const Status& s) {
  std::fprintf(stderr, "%s: %s\n", program, s.message());
  return s.code() == StatusCode::invalid_argument || s.code() == StatusCode::not_found ? 2 : 1;
}

}  // namespace h2rat_cli
