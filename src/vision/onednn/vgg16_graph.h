// The VGG16 trunk as one chain of oneDNN primitives: 13 conv+ReLU (ReLU fused as a post-op) and 5 max pools,
// every tensor kept in the blocked layout the primitives chose (format_tag::any), so nothing is reordered
// between layers. Everything (primitives, weights in their final layout, two ping-pong activation buffers, one
// scratchpad) is created by build(), so run() creates no tensor, primitive or buffer.
//
// The 3x3 convolutions after conv1_1 can instead run by Winograd's F(4x4, 3x3) (fp32 only): ours
// (winograd_conv.h: NHWC activations, ReLU and max pool fused into the output transform) or oneDNN's own
// convolution_winograd (AVX-512 CPUs only). conv1_1, with its 3 input channels, always runs direct.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "h2rat/status.h"
#include "vision/onednn/vgg16_weights.h"
#include "vision/onednn/winograd_kernels.h"

namespace h2rat::onednn {

enum class GraphPrecision { fp32, bf16, int8 };
const char* graph_precision_name(GraphPrecision p) noexcept;

enum class ConvAlgorithm { direct, winograd, onednn_winograd };
const char* conv_algorithm_name(ConvAlgorithm a) noexcept;  // "direct", "winograd", "onednn-winograd"

// What the CPU offers, as oneDNN sees it (dnnl::get_effective_cpu_isa, honouring ONEDNN_MAX_CPU_ISA).
struct CpuCapabilities {
  std::string isa;           // "avx2", "avx512_core_bf16", "avx512_core_amx", ...
  bool native_bf16 = false;  // avx512_core_bf16 or AMX: bf16 dot products in hardware
  bool int8_vnni = false;    // VNNI (AVX-512 or AVX2): u8*s8 sums without 16-bit saturation
};
CpuCapabilities cpu_capabilities() noexcept;

// Static int8 scales: for each conv, the value its ReLU output is clipped at when quantized to u8 (the
// u8 code 255). Chosen by calibration (vision/onednn/int8_calibration.h).
struct Int8Ranges {
  std::array<float, kVggConvCount> conv_output_max{};
};

// Sees every conv's ReLU output during an fp32 run (calibration): n floats in the primitive's blocked layout
// (padding lanes are zero).
class ActivationObserver {
 public:
  virtual ~ActivationObserver() = default;
  virtual void observe(int conv_index, const float* data, size_t n) = 0;
};

class Vgg16Graph {
 public:
  // threads > 0 caps the OpenMP team oneDNN uses (set at build and before every run, on the calling thread).
  // int8 needs ranges; bf16 needs native bf16 (else unsupported). The Winograd algorithms need fp32
  // (else unsupported); onednn_winograd needs a CPU oneDNN has Winograd kernels for (else unsupported);
  // kernel picks the transforms of ours (automatic: the best this CPU runs; a kernel it cannot run is
  // unsupported).
  static Status build(const std::vector<VggConv>& convs, GraphPrecision precision, const Int8Ranges* ranges,
                      int threads, std::unique_ptr<Vgg16Graph>& out,
                      ConvAlgorithm algorithm = ConvAlgorithm::direct,
                      winograd::KernelChoice kernel = winograd::KernelChoice::automatic) noexcept;
  // The same, freeing each conv's weights as soon as its layer holds them in its own form, so that the
  // trunk's 59 MB of fp32 weights are never held twice (the encoder's path; memory peaks lower).
  static Status build(std::vector<VggConv>&& convs, GraphPrecision precision, const Int8Ranges* ranges,
                      int threads, std::unique_ptr<Vgg16Graph>& out, ConvAlgorithm algorithm,
                      winograd::KernelChoice kernel = winograd::KernelChoice::automatic) noexcept;
  ~Vgg16Graph();

  // The preprocessed image, 1x3x448x448 float NCHW, written by the caller before run().
  float* input() noexcept;
  // Runs the trunk on input() and writes the pool5 features region-major (196 x 512 floats).
  Status run(float* features) noexcept;
  // fp32 direct only: like run(), and shows every conv's ReLU output to the observer (for int8 calibration).
  Status run_observed(float* features, ActivationObserver& observer) noexcept;

  GraphPrecision precision() const noexcept;
  ConvAlgorithm algorithm() const noexcept;
  // The Winograd transforms' kernel ("avx512", "avx2", "generic"), or "" for the other algorithms.
  const char* winograd_kernel() const noexcept;
  // What multiplies the Winograd layers' tiles: "oneDNN matmul", or our kernel's name where we do.
  const char* winograd_products() const noexcept;
  const std::string& isa() const noexcept;
  // e.g. "conv1_1 jit:avx2 ..." one line per primitive, for benchmarks and bug reports.
  std::string describe() const;
  int primitive_count() const noexcept;
  // oneDNN primitive executions per run: one per primitive, plus our Winograd layers' matmul calls.
  int executions_per_run() const noexcept;
  // Reorders between layers (0 when every primitive accepted its predecessor's layout).
  int layout_reorders() const noexcept;

  struct Impl;

 private:
  explicit Vgg16Graph(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace h2rat::onednn
