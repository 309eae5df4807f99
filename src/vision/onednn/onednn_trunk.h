// The oneDNN trunk backend: the same VGG16 trunk as the OpenCV dnn encoder (weights read from the same ONNX,
// checked against the manifest's SHA-256), run as 13 fused conv+ReLU and 5 max-pool primitives in oneDNN's
// blocked layouts, in fp32, bf16 (where the CPU has native bf16) or int8 (u8 activations, s8 per-channel
// weights, static scales from "<trunk>.int8-calibration.json", written by apps/h2rat_calibrate).
// Only compiled when H2RAT_WITH_ONEDNN; FrameEncoder::open calls it for Backend::onednn / auto.
#pragma once

#include <memory>

#include "h2rat/status.h"
#include "h2rat/vision.h"
#include "vision/onednn/vgg16_graph.h"

namespace h2rat {

struct TrunkManifest;

// Builds every primitive and buffer once, so that encode() allocates nothing. Precision::auto_select picks
// the fastest accepted precision this CPU runs natively (auto_graph_precision). Returns unsupported for a
// precision the CPU cannot run natively (bf16 without avx512_core_bf16/AMX) or int8 without a calibration
// file, bad_trunk for a trunk whose weights are not the 13 VGG16 convolutions.
Status open_onednn_trunk(const EncoderOptions& options, const TrunkManifest& manifest,
                         std::unique_ptr<FrameEncoder>& out) noexcept;

// The same with the convolution algorithm given instead of options.algorithm, e.g. oneDNN's own Winograd
// (ConvAlgorithm::onednn_winograd, which the public options do not offer: benchmarks compare it).
Status open_onednn_trunk(const EncoderOptions& options, const TrunkManifest& manifest,
                         onednn::ConvAlgorithm algorithm, std::unique_ptr<FrameEncoder>& out) noexcept;

namespace onednn {
// What Precision::auto_select runs on `cpu`: int8 where oneDNN reports VNNI (avx2_vnni, avx512_core_vnni and
// every ISA above it, AMX included) and the trunk has a usable calibration file (int8_calibrated), else bf16
// where the CPU has native bf16, else fp32. Why this order: onednn_trunk.cpp and docs/benchmarks.md.
GraphPrecision auto_graph_precision(const CpuCapabilities& cpu, bool int8_calibrated) noexcept;
// "onednn (<isa>); fp32 convolution: ..." for trunk_capabilities().
std::string describe_capabilities();
}  // namespace onednn

}  // namespace h2rat
