// FrameEncoder on oneDNN: the manifest's preprocessing (shared with OpenCV dnn) writes straight into the
// graph's input buffer, then the fused VGG16 chain writes the caller's feature array.
#include "vision/onednn/onednn_trunk.h"

#include <cstdio>

#include "api/log.h"
#include "vision/onednn/int8_calibration.h"
#include "vision/onednn/vgg16_graph.h"
#include "vision/onednn/vgg16_weights.h"
#include "vision/onednn/winograd_kernels.h"
#include "vision/preprocess.h"
#include "vision/trunk_manifest.h"

namespace h2rat {
namespace {

using onednn::GraphPrecision;


class OnednnFrameEncoder final : public FrameEncoder {
 public:
  OnednnFrameEncoder(const TrunkPreprocessing& preprocessing, std::unique_ptr<onednn::Vgg16Graph> graph,
                     EncoderInfo info)
      : preprocessor_(preprocessing), graph_(std::move(graph)), info_(std::move(info)) {}

  Status encode(const cv::Mat& image, float* features) noexcept override {
    if (features == nullptr) return Status::Error(StatusCode::invalid_argument, "encode: features is null");
    if (Status st = preprocessor_.run(image, graph_->input()); !st) return st;
    return graph_->run(features);
  }
  const EncoderInfo& info() const noexcept override { return info_; }

 private:
  FramePreprocessor preprocessor_;
  std::unique_ptr<onednn::Vgg16Graph> graph_;
  EncoderInfo info_;
};

// An explicit precision. bf16 without native support is refused rather than emulated (many times slower).
Status to_graph_precision(Precision requested, const onednn::CpuCapabilities& cpu, GraphPrecision& out) {
  switch (requested) {
    case Precision::auto_select: return Status::Error(StatusCode::internal, "auto is resolved by choose_auto");
    case Precision::fp32: out = GraphPrecision::fp32; return Status::Ok();
    case Precision::int8: out = GraphPrecision::int8; return Status::Ok();
    case Precision::bf16:
      if (!cpu.native_bf16)
        return Status::Error(StatusCode::unsupported,
                             "bf16 needs a CPU with native bf16 (avx512_core_bf16 or AMX); oneDNN reports %s: "
                             "use fp32 or int8",
                             cpu.isa.c_str());
      out = GraphPrecision::bf16;
      return Status::Ok();
  }
  return Status::Error(StatusCode::invalid_argument, "unknown precision %d", static_cast<int>(requested));
}

Status read_calibration(const TrunkManifest& manifest, onednn::Int8Calibration& calibration) {
  return onednn::read_int8_calibration(onednn::int8_calibration_path(manifest.trunk_path), manifest.sha256,
                                       calibration);
}

// auto reads the calibration file only where it would pick int8. Without a file (a trunk of one's own that
// was never calibrated) it quietly takes the next choice; a file that exists but cannot be used was made
// for a reason, so that is said on stderr before taking the next choice.
GraphPrecision choose_auto(const onednn::CpuCapabilities& cpu, const TrunkManifest& manifest,
                           onednn::Int8Calibration& calibration) {
  bool calibrated = false;
  if (cpu.int8_vnni) {
    const Status st = read_calibration(manifest, calibration);
    calibrated = st.ok();
    if (!st && st.code() != StatusCode::not_found)
      log_message(LogLevel::warning, "precision auto does not use int8: %s", st.message());
  }
  return onednn::auto_graph_precision(cpu, calibrated);
}

Precision to_precision(GraphPrecision p) {
  switch (p) {
    case GraphPrecision::fp32: return Precision::fp32;
    case GraphPrecision::bf16: return Precision::bf16;
    case GraphPrecision::int8: return Precision::int8;
  }
  return Precision::fp32;
}

// Our Winograd is the fp32 choice where its transforms have vector kernels (AVX2 or AVX-512); the portable
// kernel is there for correctness on other CPUs, where direct is kept.
bool winograd_pays(const onednn::CpuCapabilities&) {
  const onednn::winograd::Kernels* k = onednn::winograd::winograd_kernels(onednn::winograd::KernelChoice::automatic);
  return k != nullptr && k->lanes > 1;
}

// The algorithm for a resolved precision: Winograd runs fp32 only.
Status choose_algorithm(Algorithm requested, GraphPrecision precision, const onednn::CpuCapabilities& cpu,
                        onednn::ConvAlgorithm& out) {
  switch (requested) {
    case Algorithm::direct: out = onednn::ConvAlgorithm::direct; return Status::Ok();
    case Algorithm::winograd:
      if (precision != GraphPrecision::fp32)
        return Status::Error(StatusCode::unsupported, "the winograd algorithm runs fp32 only, not %s: use "
                             "--precision fp32 (or auto), or --algorithm direct",
                             onednn::graph_precision_name(precision));
      out = onednn::ConvAlgorithm::winograd;
      return Status::Ok();
    case Algorithm::auto_select:
      out = precision == GraphPrecision::fp32 && winograd_pays(cpu) ? onednn::ConvAlgorithm::winograd
                                                                     : onednn::ConvAlgorithm::direct;
      return Status::Ok();
  }
  return Status::Error(StatusCode::invalid_argument, "unknown algorithm %d", static_cast<int>(requested));
}

Algorithm to_algorithm(onednn::ConvAlgorithm a) {
  return a == onednn::ConvAlgorithm::direct ? Algorithm::direct : Algorithm::winograd;
}

std::string convolution_text(const onednn::Vgg16Graph& graph) {
  switch (graph.algorithm()) {
    case onednn::ConvAlgorithm::direct: return "direct (oneDNN)";
    case onednn::ConvAlgorithm::winograd:
      return std::string("winograd F(4x4,3x3), ") + graph.winograd_kernel() + " transforms, products " +
             graph.winograd_products();
    case onednn::ConvAlgorithm::onednn_winograd: return "winograd (oneDNN convolution_winograd)";
  }
  return "unknown";
}

Status check_geometry(const TrunkManifest& manifest) {
  const std::vector<int> in{1, 3, kFrameSize, kFrameSize}, out{1, kFeatureChannels, kGridSize, kGridSize};
  if (manifest.input_shape != in || manifest.output_shape != out || manifest.preprocessing.input_size != kFrameSize)
    return Status::Error(StatusCode::bad_trunk,
                         "%s: the oneDNN backend runs a 1x3x448x448 -> 1x512x14x14 trunk; the manifest says otherwise",
                         manifest.manifest_path.c_str());
  return Status::Ok();
}

}  // namespace

// The rule for auto: the fastest precision the CPU supports whose type and attention accuracy
// (h2rat_eval) are within one point of fp32 (docs/benchmarks.md has the measurements and commands).
// - int8 passes it with the simulator-frame calibration, and it is the fastest only with VNNI (vpdpbusd: 4
//   u8 x s8 products per 32-bit lane in one instruction; AMX tiles do more): without it, AVX2 needs three
//   instructions per 32 products, and int8 runs no faster than our fp32 Winograd trunk (0.64 against 0.63
//   CPU-s a frame on the project's Zen 3), which is exact, so such CPUs keep fp32.
// - bf16 where the CPU has native bf16 dot products. Every oneDNN ISA with bf16 also has VNNI, so bf16 is
//   chosen only for a trunk without a calibration file.
onednn::GraphPrecision onednn::auto_graph_precision(const CpuCapabilities& cpu, bool int8_calibrated) noexcept {
  if (cpu.int8_vnni && int8_calibrated) return GraphPrecision::int8;
  return cpu.native_bf16 ? GraphPrecision::bf16 : GraphPrecision::fp32;
}

namespace {
Status open_trunk(const EncoderOptions& options, const TrunkManifest& manifest,
                  const onednn::ConvAlgorithm* forced_algorithm, std::unique_ptr<FrameEncoder>& out) noexcept {
  try {
    if (Status st = check_geometry(manifest); !st) return st;
    const onednn::CpuCapabilities cpu = onednn::cpu_capabilities();
    GraphPrecision precision = GraphPrecision::fp32;
    onednn::Int8Calibration calibration;
    const bool winograd = forced_algorithm != nullptr ? *forced_algorithm != onednn::ConvAlgorithm::direct
                                                      : options.algorithm == Algorithm::winograd;
    if (options.precision == Precision::auto_select && winograd) {
      precision = GraphPrecision::fp32;  // what Winograd runs
    } else if (options.precision == Precision::auto_select) {
      precision = choose_auto(cpu, manifest, calibration);
    } else {
      if (Status st = to_graph_precision(options.precision, cpu, precision); !st) return st;
      if (precision == GraphPrecision::int8)
        if (Status st = read_calibration(manifest, calibration); !st)
          return Status::Error(st.code() == StatusCode::not_found ? StatusCode::unsupported : st.code(),
                               "int8: %s", st.message());
    }
    onednn::ConvAlgorithm algorithm = onednn::ConvAlgorithm::direct;
    if (forced_algorithm != nullptr)
      algorithm = *forced_algorithm;
    else if (Status st = choose_algorithm(options.algorithm, precision, cpu, algorithm); !st)
      return st;
    std::vector<onednn::VggConv> convs;
    if (Status st = onednn::read_vgg16_convs(manifest.trunk_path, convs); !st) return st;
    std::unique_ptr<onednn::Vgg16Graph> graph;
    const onednn::Int8Ranges* ranges = precision == GraphPrecision::int8 ? &calibration.ranges : nullptr;
    if (Status st = onednn::Vgg16Graph::build(std::move(convs), precision, ranges, options.threads, graph, algorithm);
        !st)
      return st;

    EncoderInfo info;
    info.backend = Backend::onednn;
    info.precision = to_precision(precision);
    info.algorithm = to_algorithm(graph->algorithm());
    info.convolution = convolution_text(*graph);
    info.isa = cpu.isa;
    info.trunk_path = manifest.trunk_path;
    info.trunk_sha256 = manifest.sha256;
    out = std::make_unique<OnednnFrameEncoder>(manifest.preprocessing, std::move(graph), std::move(info));
    return Status::Ok();
  } catch (const std::exception& e) {
    return Status::Error(StatusCode::internal, "opening the oneDNN trunk: %s", e.what());
  }
}
}  // namespace

std::string onednn::describe_capabilities() {
  const CpuCapabilities cpu = cpu_capabilities();
  std::string s = "onednn (" + cpu.isa + "); fp32 convolution: ";
  if (winograd_pays(cpu))
    s += std::string("winograd F(4x4,3x3), ") +
         winograd::winograd_kernels(winograd::KernelChoice::automatic)->name + " transforms";
  else
    s += "direct";
  return s;
}

Status open_onednn_trunk(const EncoderOptions& options, const TrunkManifest& manifest,
                         std::unique_ptr<FrameEncoder>& out) noexcept {
  return open_trunk(options, manifest, nullptr, out);
}

Status open_onednn_trunk(const EncoderOptions& options, const TrunkManifest& manifest,
                         onednn::ConvAlgorithm algorithm, std::unique_ptr<FrameEncoder>& out) noexcept {
  return open_trunk(options, manifest, &algorithm, out);
}

}  // namespace h2rat
