// FrameEncoder::open (trunk search, manifest, backend choice) and the names of backends and precisions.
#include <cstdio>
#include <cstring>

#include "api/log.h"
#include "h2rat/vision.h"
#include "vision/opencv_trunk.h"
#include "vision/trunk_manifest.h"

// ---- oneDNN hook ------------------------------------------------------------------------------------------
// The oneDNN backend (src/vision/onednn/) plugs in here. It is compiled only with H2RAT_WITH_ONEDNN
// (CMake sets it when libdnnl-dev is found); without it, Backend::onednn is `unsupported` and auto means
// OpenCV dnn.
#if defined(H2RAT_WITH_ONEDNN)
#include "vision/onednn/onednn_trunk.h"
#endif

namespace h2rat {

const char* backend_name(Backend b) noexcept {
  switch (b) {
    case Backend::auto_select: return "auto";
    case Backend::opencv: return "opencv";
    case Backend::onednn: return "onednn";
  }
  return "unknown";
}

const char* precision_name(Precision p) noexcept {
  switch (p) {
    case Precision::auto_select: return "auto";
    case Precision::fp32: return "fp32";
    case Precision::bf16: return "bf16";
    case Precision::int8: return "int8";
  }
  return "unknown";
}

const char* algorithm_name(Algorithm a) noexcept {
  switch (a) {
    case Algorithm::auto_select: return "auto";
    case Algorithm::direct: return "direct";
    case Algorithm::winograd: return "winograd";
  }
  return "unknown";
}

bool parse_algorithm(const std::string& s, Algorithm& out) noexcept {
  for (Algorithm a : {Algorithm::auto_select, Algorithm::direct, Algorithm::winograd}) {
    if (s == algorithm_name(a)) {
      out = a;
      return true;
    }
  }
  return false;
}

bool parse_backend(const std::string& s, Backend& out) noexcept {
  for (Backend b : {Backend::auto_select, Backend::opencv, Backend::onednn}) {
    if (s == backend_name(b)) {
      out = b;
      return true;
    }
  }
  return false;
}

bool parse_precision(const std::string& s, Precision& out) noexcept {
  for (Precision p : {Precision::auto_select, Precision::fp32, Precision::bf16, Precision::int8}) {
    if (s == precision_name(p)) {
      out = p;
      return true;
    }
  }
  return false;
}

namespace {

Status open_onednn(const EncoderOptions& options, const TrunkManifest& manifest,
                   std::unique_ptr<FrameEncoder>& out) noexcept {
#if defined(H2RAT_WITH_ONEDNN)
  return open_onednn_trunk(options, manifest, out);
#else
  (void)options;
  (void)manifest;
  out.reset();
  return Status::Error(StatusCode::unsupported, "this libh2rat was built without the oneDNN backend "
                       "(libdnnl-dev not found, or H2RAT_WITH_ONEDNN=OFF): use the OpenCV backend");
#endif
}

// auto: oneDNN when this build has it, else OpenCV dnn. When oneDNN cannot open (a CPU or build it does not
// support, or a trunk that is not exactly VGG16's layers) and OpenCV dnn can serve the request (fp32), use
// OpenCV dnn and say why on stderr; when neither can, OpenCV dnn's error (the reference backend) is returned.
Status open_auto(const EncoderOptions& options, const TrunkManifest& manifest,
                 std::unique_ptr<FrameEncoder>& out) noexcept {
  EncoderOptions opencv = options;
  opencv.backend = Backend::opencv;
#if defined(H2RAT_WITH_ONEDNN)
  EncoderOptions onednn = options;
  onednn.backend = Backend::onednn;
  const Status s = open_onednn(onednn, manifest, out);
  if (s) return s;
  if (options.precision != Precision::auto_select && options.precision != Precision::fp32) return s;
  if (options.algorithm == Algorithm::winograd) return s;  // OpenCV dnn has no Winograd to fall back to
  const Status fallback = open_opencv_trunk(opencv, manifest, out);
  if (fallback) {
    log_message(LogLevel::warning, "oneDNN backend unavailable (%s); using OpenCV dnn", s.message());
  }
  return fallback;
#else
  return open_opencv_trunk(opencv, manifest, out);
#endif
}

}  // namespace

std::string trunk_capabilities() {
#if defined(H2RAT_WITH_ONEDNN)
  return "trunk backends: opencv, " + onednn::describe_capabilities();
#else
  return "trunk backends: opencv (this build has no oneDNN); fp32 convolution: direct";
#endif
}

Status FrameEncoder::open(const EncoderOptions& options, std::unique_ptr<FrameEncoder>& out) noexcept {
  out.reset();
  if (options.threads < 0) {
    return Status::Error(StatusCode::invalid_argument, "threads must be >= 0 (0 = all cores), got %d",
                         options.threads);
  }
  std::string path;
  if (Status s = find_trunk(options.trunk_path, path); !s) return s;
  TrunkManifest manifest;
  if (Status s = read_trunk_manifest(path, manifest); !s) return s;
  switch (options.backend) {
    case Backend::opencv: return open_opencv_trunk(options, manifest, out);
    case Backend::onednn: return open_onednn(options, manifest, out);
    case Backend::auto_select: return open_auto(options, manifest, out);
  }
  return Status::Error(StatusCode::invalid_argument, "unknown backend %d", static_cast<int>(options.backend));
}

}  // namespace h2rat
