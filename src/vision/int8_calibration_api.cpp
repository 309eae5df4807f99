// The public face of the oneDNN trunk's int8 calibration (h2rat/vision.h): what h2rat_calibrate runs. The
// work is in vision/onednn/int8_calibration.cpp; this file only translates, so a build without oneDNN still
// links and answers `unsupported`.
#include "h2rat/vision.h"

#if H2RAT_WITH_ONEDNN
#include "vision/onednn/int8_calibration.h"
#endif

namespace h2rat {

std::string int8_calibration_path(const std::string& trunk_path) { return trunk_path + ".int8-calibration.json"; }

Status calibrate_int8(const Int8CalibrationRequest& request, Int8CalibrationReport& out) noexcept {
#if H2RAT_WITH_ONEDNN
  try {
    std::string trunk;
    if (Status st = find_trunk(request.encoder.trunk_path, trunk); !st) return st;
    EncoderOptions options = request.encoder;
    options.trunk_path = trunk;
    onednn::Int8Calibration calibration;
    const std::function<void(int, int)> progress = request.progress ? request.progress : [](int, int) {};
    if (Status st = onednn::calibrate_int8(options, request.image_paths, request.frames_description, calibration,
                                           progress);
        !st)
      return st;
    if (!request.image_names.empty()) {
      if (request.image_names.size() != request.image_paths.size())
        return Status::Error(StatusCode::invalid_argument, "%zu image names for %zu images",
                             request.image_names.size(), request.image_paths.size());
      calibration.images = request.image_names;  // as the caller names them: the file reads the same anywhere
    }
    out.output_path = request.output_path.empty() ? int8_calibration_path(trunk) : request.output_path;
    if (Status st = onednn::write_int8_calibration(out.output_path, calibration); !st) return st;
    out.layers = calibration.layers;
    out.clip.assign(calibration.ranges.conv_output_max.begin(), calibration.ranges.conv_output_max.end());
    out.observed_max.assign(calibration.observed_max.begin(), calibration.observed_max.end());
    return Status::Ok();
  } catch (const std::exception& e) {
    return Status::Error(StatusCode::internal, "int8 calibration: %s", e.what());
  }
#else
  (void)request;
  (void)out;
  return Status::Error(StatusCode::unsupported, "int8 calibration needs the oneDNN backend (built without it)");
#endif
}

}  // namespace h2rat
