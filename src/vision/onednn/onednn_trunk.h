// The oneDNN trunk backend: the same VGG16 trunk as the OpenCV dnn encoder (weights read from the same ONNX,
// checked against the manifest's SHA-256), run as 13 fused conv+ReLU and 5 max-pool primitives in oneDNN's
// blocked layouts, in fp32, bf16 (where the CPU has native bf16) or int8 (u8 activations, s8 per-channel
// weights, static scales from "<trunk>.int8-calibration.json", written by tools/trunk/calibrate_int8).
// Only compiled when H2RAT_WITH_ONEDNN; FrameEncoder::open calls it for Backend::onednn / auto.
#pragma once

#include <memory>

#include "h2rat/status.h"
#include "h2rat/vision.h"

namespace h2rat {

struct TrunkManifest;

// Builds every primitive and buffer once, so that encode() allocates nothing. Precision::auto_select picks
// the fastest accepted precision this CPU runs natively (bf16 where native, else fp32; int8 is not yet an
// auto choice, see docs/benchmarks.md). Returns unsupported for a precision the CPU cannot run natively
// (bf16 without avx512_core_bf16/AMX) or int8 without a calibration file, bad_trunk for a trunk whose
// weights are not the 13 VGG16 convolutions.
Status open_onednn_trunk(const EncoderOptions& options, const TrunkManifest& manifest,
                         std::unique_ptr<FrameEncoder>& out) noexcept;

}  // namespace h2rat
