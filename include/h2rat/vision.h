// h2rat frame encoding: a camera frame (any cv::Mat) -> VGG16 pool5 features (14x14x512, region-major), the
// input of Workspace::encode. The trunk is the ONNX file written by third_party_weights/get-vgg16-trunk.sh,
// described by the manifest beside it (preprocessing, SHA-256). Two backends share this interface: OpenCV dnn
// (the reference and fallback, always built) and oneDNN (fast, optional: H2RAT_WITH_ONEDNN).
//
// A FrameEncoder is not thread-safe: use one per thread (or a Monitor, h2rat/monitor.h). Weights are held once.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "h2rat/h2rat.h"

namespace h2rat {

enum class Backend { auto_select, opencv, onednn };
enum class Precision { auto_select, fp32, bf16, int8 };
// How the oneDNN backend computes the trunk's 3x3 convolutions: direct, or by Winograd's F(4x4, 3x3) in fp32
// (4x fewer multiplications; conv1_1, with 3 input channels, stays direct). OpenCV dnn runs direct only.
enum class Algorithm { auto_select, direct, winograd };
H2RAT_API const char* backend_name(Backend b) noexcept;      // "auto", "opencv", "onednn"
H2RAT_API const char* precision_name(Precision p) noexcept;  // "auto", "fp32", "bf16", "int8"
H2RAT_API const char* algorithm_name(Algorithm a) noexcept;  // "auto", "direct", "winograd"
H2RAT_API bool parse_backend(const std::string& s, Backend& out) noexcept;
H2RAT_API bool parse_precision(const std::string& s, Precision& out) noexcept;
H2RAT_API bool parse_algorithm(const std::string& s, Algorithm& out) noexcept;

struct EncoderOptions {
  // The trunk ONNX; "" = the default search ($H2RAT_TRUNK, then third_party_weights/ next to the working
  // directory, the source tree and the install prefix). The manifest is "<trunk>.manifest.json".
  std::string trunk_path;
  Backend backend = Backend::auto_select;
  Precision precision = Precision::auto_select;
  // auto: the fastest accurate choice for this CPU (int8 direct where the CPU has VNNI and the trunk a
  // calibration, else fp32 Winograd where this build has it; see FrameEncoder::open). winograd implies fp32.
  Algorithm algorithm = Algorithm::auto_select;
  int threads = 0;  // 0 = all cores
};

// What an encoder actually runs, for reports and --json.
struct EncoderInfo {
  Backend backend = Backend::opencv;
  Precision precision = Precision::fp32;
  Algorithm algorithm = Algorithm::direct;
  std::string isa;            // e.g. "avx512_core_amx", "avx2", "opencv-cpu"
  std::string convolution;    // how, in words, e.g. "winograd F(4x4,3x3), avx512 transforms"
  std::string trunk_path;
  std::string trunk_sha256;   // of the ONNX file, lower-case hex
};

class H2RAT_API FrameEncoder {
 public:
  virtual ~FrameEncoder() = default;
  static Status open(const EncoderOptions& options, std::unique_ptr<FrameEncoder>& out) noexcept;

  // Any 8-bit BGR, grey or BGRA image (16-bit is scaled to 8-bit, 32-bit float is read as 0..1), any size:
  // it is resized to 448x448 and preprocessed as the manifest says. Writes kFeatureCount floats,
  // region-major. bad_image for an empty or 0-sized image or another depth or channel count.
  virtual Status encode(const cv::Mat& image, float* features) noexcept = 0;
  virtual const EncoderInfo& info() const noexcept = 0;
};

// What this build and CPU offer the trunk, in one line for --version: the backends, oneDNN's ISA and the
// convolution fp32 runs by default, e.g. "trunk backends: opencv, onednn (avx512_core); fp32 convolution:
// winograd F(4x4,3x3), avx512 transforms". (What an open encoder runs is in its EncoderInfo.)
H2RAT_API std::string trunk_capabilities();

// Refuses (trunk_mismatch) an encoder whose trunk is not the one the model was trained on; with
// allow_mismatch the check only logs a warning (set_log_callback; stderr by default) and returns ok.
H2RAT_API Status check_trunk(const Model& model, const FrameEncoder& encoder, bool allow_mismatch) noexcept;

// Resolves a trunk path as every h2rat tool does: a non-empty request is used as is; "" searches $H2RAT_TRUNK,
// then ./third_party_weights/, the source tree's third_party_weights/ and the install data dir. On failure
// returns bad_trunk listing the places searched.
H2RAT_API Status find_trunk(const std::string& requested, std::string& path) noexcept;

// ---- static int8 calibration of the oneDNN trunk (what h2rat_calibrate runs) ------------------------------
// "<trunk_path>.int8-calibration.json": where an encoder opened with Precision::int8 looks for the scales.
H2RAT_API std::string int8_calibration_path(const std::string& trunk_path);

struct Int8CalibrationRequest {
  EncoderOptions encoder;                // trunk_path and threads are used; the fp32 oneDNN trunk runs
  std::vector<std::string> image_paths;  // the calibration frames (the simulator's camera frames, ideally)
  std::vector<std::string> image_names;  // how the file names them (e.g. relative to a dataset); empty = paths
  std::string frames_description;        // where the frames come from, in words (kept in the file)
  std::string output_path;               // "" = int8_calibration_path(trunk)
  std::function<void(int done, int total)> progress;  // after each trunk run; may be empty
};

struct Int8CalibrationReport {
  std::string output_path;
  std::vector<std::string> layers;  // the convolutions, in order
  std::vector<float> clip;          // each one's chosen ReLU-output clip (the value u8 255 stands for)
  std::vector<float> observed_max;  // the largest ReLU output seen
};

// Runs the fp32 oneDNN trunk over the frames, picks each convolution's clip and writes the file. unsupported
// in a build without oneDNN; bad_image names an unreadable frame; io_error when the file cannot be written.
H2RAT_API Status calibrate_int8(const Int8CalibrationRequest& request, Int8CalibrationReport& out) noexcept;

}  // namespace h2rat
