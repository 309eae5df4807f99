// Frame-encoding time of the VGG16 trunk on the oneDNN backend in each precision and convolution algorithm
// (direct; our Winograd F(4x4,3x3); oneDNN's own Winograd where the CPU has it; and what auto picks), beside
// OpenCV dnn fp32 (the reference), on the same frames in the same run; with each engine's error against OpenCV
// dnn (relative L2 of pool5). bench/trunk_peers.sh runs it together with PyTorch and ONNX Runtime on the same
// inputs.
//
//   build-dir/bench/onednn_trunk_bench [--rounds 3] [--threads 2] [--images tests/vision/images] [--trunk T] [--only ROWS]
//                                      [--json] [--dump-dir DIR]
//
// --dump-dir writes the preprocessed frames (inputs.f32: N x 3 x 448 x 448) and OpenCV dnn's features
// (reference.f32: N x 196 x 512) so that other engines can be timed and checked on exactly the same numbers.
// int8 uses the calibration beside the trunk when there is one, else calibrates on the benchmark's frames
// (in a scratch folder) and says so. Run from the source root. Shared machines vary between runs: compare
// engines only within one run.
#if !defined(H2RAT_WITH_ONEDNN)
// This build has no oneDNN backend (libdnnl-dev absent or H2RAT_WITH_ONEDNN=OFF): nothing to time.
#include <cstdio>
int main() {
  std::fprintf(stderr, "onednn_trunk_bench: this build has no oneDNN backend (H2RAT_WITH_ONEDNN=OFF)\n");
  return 2;
}
#else
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>

#include "h2rat/vision.h"
#include "trunk_bench_support.h"
#include "vision/onednn/int8_calibration.h"
#include "vision/onednn/onednn_trunk.h"
#include "vision/onednn/vgg16_graph.h"
#include "vision/preprocess.h"
#include "vision/trunk_manifest.h"

namespace {

namespace fs = std::filesystem;
using h2rat::bench::Timing;

struct Row {
  std::string engine, precision, algorithm = "direct", note;
  Timing per_frame;
  Timing cpu_per_frame;   // process CPU time (all threads): fairer than wall time on a loaded machine
  double max_error = -1;  // relative L2 vs OpenCV dnn fp32, worst frame
  bool ran = false;
};

double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double relative_l2(const std::vector<float>& a, const std::vector<float>& b) {
  double num = 0, den = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const double d = static_cast<double>(a[i]) - b[i];
    num += d * d;
    den += static_cast<double>(b[i]) * b[i];
  }
  return std::sqrt(num / std::max(den, 1e-30));
}

std::vector<std::string> list_images(const std::string& where) {
  std::vector<std::string> out;
  std::error_code ec;
  if (fs::is_directory(where, ec)) {
    for (const auto& e : fs::directory_iterator(where, ec)) {
      const std::string ext = e.path().extension().string();
      if (ext == ".png" || ext == ".jpg") out.push_back(e.path().string());
    }
    std::sort(out.begin(), out.end());
  } else {
    out.push_back(where);
  }
  return out;
}

// Encodes every frame `rounds` times after a warm-up pass, timing each encode; checks against the reference.
Row time_encoder(h2rat::FrameEncoder& encoder, const std::string& label, const std::vector<cv::Mat>& frames,
                 const std::vector<std::vector<float>>* reference, int rounds,
                 std::vector<std::vector<float>>* features_out) {
  Row row;
  row.engine = label;
  row.precision = h2rat::precision_name(encoder.info().precision);
  row.algorithm = h2rat::algorithm_name(encoder.info().algorithm);
  std::vector<float> f(h2rat::kFeatureCount);
  std::fprintf(stderr, "%s %s: warm-up...", label.c_str(), row.precision.c_str());
  for (size_t i = 0; i < frames.size(); ++i) {
    if (h2rat::Status st = encoder.encode(frames[i], f.data()); !st) {
      row.note = st.message();
      std::fprintf(stderr, " failed: %s\n", st.message());
      return row;
    }
    if (reference) row.max_error = std::max(row.max_error, relative_l2(f, (*reference)[i]));
    if (features_out) features_out->push_back(f);
  }
  for (int r = 0; r < rounds; ++r) {
    std::fprintf(stderr, "\r%s %s: round %d/%d   ", label.c_str(), row.precision.c_str(), r + 1, rounds);
    for (const cv::Mat& frame : frames) {
      const double cpu_start = process_cpu_seconds();
      const auto start = std::chrono::steady_clock::now();
      const bool ok = encoder.encode(frame, f.data()).ok();
      row.per_frame.seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      row.cpu_per_frame.seconds.push_back(process_cpu_seconds() - cpu_start);
      if (!ok) return row;
    }
  }
  std::fprintf(stderr, "\r%s %s: median %.3f s per frame\n", label.c_str(), row.precision.c_str(),
               row.per_frame.median());
  row.ran = true;
  return row;
}

// Removed at exit: the scratch folder int8_trunk() may create.
struct ScratchDir {
  fs::path path;
  ~ScratchDir() {
    std::error_code ec;
    if (!path.empty()) fs::remove_all(path, ec);
  }
};

// int8 needs a calibration file beside the trunk. Without one, calibrate on these frames in a scratch folder
// holding links to the trunk (the user's folder is left alone).
std::string int8_trunk(const std::string& trunk, const std::string& sha, const std::vector<std::string>& images,
                       int threads, ScratchDir& scratch, std::string& note) {
  h2rat::onednn::Int8Calibration existing;
  if (h2rat::onednn::read_int8_calibration(h2rat::onednn::int8_calibration_path(trunk), sha, existing)) {
    note = "calibration beside the trunk (" + existing.frames + ")";
    return trunk;
  }
  const fs::path dir = fs::temp_directory_path() / ("h2rat-bench-int8-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  scratch.path = dir;
  const fs::path linked = dir / fs::path(trunk).filename();
  std::error_code ec;
  fs::create_symlink(fs::absolute(trunk), linked, ec);
  fs::create_symlink(fs::absolute(trunk + ".manifest.json"), linked.string() + ".manifest.json", ec);
  h2rat::EncoderOptions o;
  o.trunk_path = linked.string();
  o.threads = threads;
  h2rat::onednn::Int8Calibration c;
  std::fprintf(stderr, "int8: no calibration beside the trunk; calibrating on the %zu benchmark frames\n",
               images.size());
  if (h2rat::Status st = h2rat::onednn::calibrate_int8(o, images, "benchmark frames", c, nullptr); !st) {
    note = st.message();
    return "";
  }
  if (h2rat::Status st = h2rat::onednn::write_int8_calibration(h2rat::onednn::int8_calibration_path(o.trunk_path), c);
      !st) {
    note = st.message();
    return "";
  }
  note = "calibrated on the benchmark frames";
  return o.trunk_path;
}

bool write_floats(const fs::path& path, const std::vector<std::vector<float>>& rows) {
  std::ofstream out(path, std::ios::binary);
  for (const auto& r : rows) out.write(reinterpret_cast<const char*>(r.data()), r.size() * sizeof(float));
  return static_cast<bool>(out);
}

int run(int rounds, int threads, const std::string& images_where, const std::string& trunk_request, bool json_output,
        const std::string& dump_dir, const std::vector<std::string>& only) {
  std::string trunk;
  if (h2rat::Status s = h2rat::find_trunk(trunk_request, trunk); !s) {
    std::fprintf(stderr, "onednn_trunk_bench: %s\n", s.message());
    return 5;
  }
  h2rat::TrunkManifest manifest;
  if (h2rat::Status s = h2rat::read_trunk_manifest(trunk, manifest); !s) {
    std::fprintf(stderr, "onednn_trunk_bench: %s\n", s.message());
    return 5;
  }
  const std::vector<std::string> image_paths = list_images(images_where);
  std::vector<cv::Mat> frames;
  for (const std::string& p : image_paths) {
    frames.push_back(cv::imread(p, cv::IMREAD_UNCHANGED));
    if (frames.back().empty()) {
      std::fprintf(stderr, "onednn_trunk_bench: cannot read %s\n", p.c_str());
      return 3;
    }
  }
  if (frames.empty()) {
    std::fprintf(stderr, "onednn_trunk_bench: no images in %s\n", images_where.c_str());
    return 3;
  }
  const h2rat::bench::Machine machine = h2rat::bench::describe_machine();
  const h2rat::onednn::CpuCapabilities cpu = h2rat::onednn::cpu_capabilities();

  auto open = [&](h2rat::Backend backend, h2rat::Precision precision, const std::string& path,
                  std::unique_ptr<h2rat::FrameEncoder>& out) {
    h2rat::EncoderOptions o;
    o.trunk_path = path;
    o.backend = backend;
    o.precision = precision;
    o.threads = threads;
    return h2rat::FrameEncoder::open(o, out);
  };

  std::vector<Row> rows;
  std::vector<std::vector<float>> reference;
  {
    std::unique_ptr<h2rat::FrameEncoder> encoder;
    if (h2rat::Status s = open(h2rat::Backend::opencv, h2rat::Precision::fp32, trunk, encoder); !s) {
      std::fprintf(stderr, "onednn_trunk_bench: %s\n", s.message());
      return 5;
    }
    rows.push_back(time_encoder(*encoder, "OpenCV dnn " CV_VERSION, frames, nullptr, rounds, &reference));
    if (!rows.back().ran) return 1;
    rows.back().max_error = 0;
  }
  ScratchDir scratch;
  // Each configuration: engine label, precision, algorithm (ours or oneDNN's own Winograd; "auto" = the
  // default options, as h2rat_infer runs with no flags).
  struct Config {
    std::string label;
    h2rat::Precision precision;
    std::string algorithm;  // "direct", "winograd", "onednn-winograd", "auto"
  };
  const std::string onednn_label = "oneDNN " + cpu.isa;
  const Config configs[] = {
      {onednn_label, h2rat::Precision::fp32, "direct"},
      {onednn_label, h2rat::Precision::bf16, "direct"},
      {onednn_label, h2rat::Precision::int8, "direct"},
      {"h2rat Winograd F(4x4,3x3)", h2rat::Precision::fp32, "winograd"},
      {onednn_label + " convolution_winograd", h2rat::Precision::fp32, "onednn-winograd"},
      {"h2rat default (auto)", h2rat::Precision::auto_select, "auto"},
  };
  for (const Config& config : configs) {
    const h2rat::Precision p = config.precision;
    const std::string key = std::string(h2rat::precision_name(p)) + "-" + config.algorithm;
    if (!only.empty() && std::find(only.begin(), only.end(), key) == only.end()) continue;
    std::string path = trunk, note;
    // int8, and auto where it would pick int8, use the calibration beside the trunk (or make one).
    if (p == h2rat::Precision::int8 || (p == h2rat::Precision::auto_select && cpu.int8_vnni))
      path = int8_trunk(trunk, manifest.sha256, image_paths, threads, scratch, note);
    std::unique_ptr<h2rat::FrameEncoder> encoder;
    h2rat::Status s = h2rat::Status::Error(h2rat::StatusCode::unsupported, "%s", note.c_str());
    if (!path.empty()) {
      h2rat::EncoderOptions o;
      o.trunk_path = path;
      o.backend = config.algorithm == "auto" ? h2rat::Backend::auto_select : h2rat::Backend::onednn;
      o.precision = p;
      o.threads = threads;
      if (config.algorithm == "onednn-winograd") {
        h2rat::TrunkManifest m = manifest;
        m.trunk_path = path;
        s = h2rat::open_onednn_trunk(o, m, h2rat::onednn::ConvAlgorithm::onednn_winograd, encoder);
      } else {
        h2rat::parse_algorithm(config.algorithm, o.algorithm);
        s = h2rat::FrameEncoder::open(o, encoder);
      }
    }
    if (!s) {
      Row skipped;
      skipped.engine = config.label;
      skipped.precision = h2rat::precision_name(p);
      skipped.algorithm = config.algorithm;
      skipped.note = s.message();
      std::fprintf(stderr, "%s %s: not run: %s\n", config.label.c_str(), skipped.precision.c_str(), s.message());
      rows.push_back(skipped);
      continue;
    }
    rows.push_back(time_encoder(*encoder, config.label, frames, &reference, rounds, nullptr));
    if (config.algorithm == "onednn-winograd") rows.back().algorithm = "onednn-winograd";
    if (!note.empty()) rows.back().note = note + "; ";
    rows.back().note += encoder->info().convolution;
  }

  if (!dump_dir.empty()) {
    fs::create_directories(dump_dir);
    h2rat::FramePreprocessor preprocessor(manifest.preprocessing);
    std::vector<std::vector<float>> inputs;
    for (const cv::Mat& f : frames) {
      inputs.emplace_back(preprocessor.output_count());
      if (!preprocessor.run(f, inputs.back().data())) return 3;
    }
    if (!write_floats(fs::path(dump_dir) / "inputs.f32", inputs) ||
        !write_floats(fs::path(dump_dir) / "reference.f32", reference)) {
      std::fprintf(stderr, "onednn_trunk_bench: cannot write to %s\n", dump_dir.c_str());
      return 4;
    }
  }

  const double opencv_median = rows.front().per_frame.median();
  if (json_output) {
    nlohmann::json j;
    h2rat::bench::add_machine_json(j, machine);
    j["onednn_isa"] = cpu.isa;
    j["threads"] = threads;
    j["frames"] = image_paths;
    j["rounds"] = rounds;
    j["trunk_sha256"] = manifest.sha256;
    j["results"] = nlohmann::json::array();
    for (const Row& r : rows) {
      nlohmann::json e{{"engine", r.engine}, {"precision", r.precision}, {"algorithm", r.algorithm},
                       {"ran", r.ran}, {"note", r.note}};
      if (r.ran) {
        e["median_s"] = r.per_frame.median();
        e["min_s"] = r.per_frame.min();
        e["cpu_median_s"] = r.cpu_per_frame.median();
        e["max_s"] = r.per_frame.max();
        e["max_rel_l2_vs_opencv"] = r.max_error;
        e["speedup_vs_opencv_fp32"] = opencv_median / r.per_frame.median();
      }
      j["results"].push_back(e);
    }
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("VGG16 trunk (pool5), %zu frames x %d rounds, %d thread(s), encode() incl. preprocessing\n",
              frames.size(), rounds, threads);
  std::printf("CPU: %s (%s), oneDNN ISA %s; 1-min load average at start %.1f\n", machine.cpu.c_str(),
              machine.simd.c_str(), cpu.isa.c_str(), machine.load_average);
  std::printf("\n| engine | precision | algorithm | median s/frame | range | CPU s/frame | x OpenCV fp32 | rel L2 vs OpenCV | note |\n"
              "|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows) {
    if (!r.ran) {
      std::printf("| %s | %s | %s | - | - | - | - | - | not run: %s |\n", r.engine.c_str(), r.precision.c_str(),
                  r.algorithm.c_str(), r.note.c_str());
      continue;
    }
    std::printf("| %s | %s | %s | %.3f | %.3f-%.3f | %.3f | %.2f | %.2g | %s |\n", r.engine.c_str(),
                r.precision.c_str(), r.algorithm.c_str(), r.per_frame.median(), r.per_frame.min(), r.per_frame.max(),
                r.cpu_per_frame.median(), opencv_median / r.per_frame.median(), r.max_error, r.note.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Time the oneDNN trunk backend in each precision beside OpenCV dnn fp32 (same frames, same run)"};
  int rounds = 3, threads = 2;
  std::string images = "tests/vision/images", trunk, dump_dir;
  bool json_output = false;
  std::vector<std::string> only;
  app.add_option("--rounds", rounds, "Timed passes over the frames per engine")->check(CLI::Range(1, 1000));
  app.add_option("--threads", threads, "Threads for every engine")->check(CLI::PositiveNumber);
  app.add_option("--images", images, "An image, or a folder of .png/.jpg frames");
  app.add_option("--trunk", trunk, "The trunk ONNX (default: the usual search)");
  app.add_option("--dump-dir", dump_dir, "Write inputs.f32 and reference.f32 here for other engines");
  app.add_flag("--json", json_output, "Print one JSON object instead of the table");
  app.add_option("--only", only, "Time only these oneDNN rows (OpenCV dnn always runs): fp32-direct, bf16-direct, "
                                 "int8-direct, fp32-winograd, fp32-onednn-winograd, auto-auto")
      ->delimiter(',');
  CLI11_PARSE(app, argc, argv);
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
  return run(rounds, threads, images, trunk, json_output, dump_dir, only);
}
#endif  // H2RAT_WITH_ONEDNN
