// One 3x3, stride 1, pad 1 convolution + ReLU (+ the 2x2 max pool after it) by Winograd's F(4x4, 3x3), fp32:
// the input and output transforms are ours (winograd_kernels.h), the 36 tile products are one batched oneDNN
// matmul (36 x tiles x in_channels by 36 x in_channels x out_channels). Activations are NHWC.
//
// Two schedules, chosen per layer when it is created, so that memory stays bounded:
// - tile blocks (large images, few channels: conv1_2 ... conv3_3): the transformed filters U (36 x in x out)
//   are kept, packed once in oneDNN's layout. Each thread takes a block of tiles at a time: input transform
//   into its own buffer, one matmul, output transform (+ bias, ReLU, pool) straight into the next layer's input.
//   Blocks are sized so that a thread's buffers stay in its L2 cache.
// - output-channel blocks (small images, many channels: conv4_x, conv5_x, where U would be 19-38 MB a layer):
//   the whole layer's input transform is shared, and each thread takes a block of output channels at a time,
//   transforms those filters from the raw weights (a few percent of the layer's work), multiplies and
//   transforms the outputs. The raw weights are all that is kept.
// Every buffer comes from a Workspace the trunk plans once for all layers; run() allocates nothing.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "h2rat/status.h"
#include "vision/onednn/vgg16_weights.h"
#include "vision/onednn/winograd_kernels.h"

namespace dnnl {
struct engine;
}

namespace h2rat::onednn::winograd {

// What a layer needs from the shared workspace, in floats, and per-thread oneDNN scratchpad in bytes.
struct WorkspaceNeeds {
  size_t shared_floats = 0;
  size_t thread_floats = 0;
  size_t thread_scratchpad_bytes = 0;
};

// Buffers owned by the caller (64-byte aligned), one per thread of the team the layers were planned for.
struct Workspace {
  float* shared = nullptr;
  std::vector<float*> thread;
  std::vector<void*> thread_scratchpad;
};

class Conv {
 public:
  // height x width: the input (= output before pooling). threads: the largest OpenMP team run() will use.
  // Throws dnnl::error or std::bad_alloc (the trunk's builder reports them).
  static std::unique_ptr<Conv> create(const VggConv& conv, int height, int width, const Kernels& kernels,
                                      int threads, const dnnl::engine& engine);
  ~Conv();

  WorkspaceNeeds needs() const noexcept;
  // Points the layer at the workspace (sized by the largest needs() of every layer sharing it).
  void bind(const Workspace& workspace);
  // src: height x width x in_channels; dst: (pooled) height x width x out_channels.
  Status run(const float* src, float* dst) noexcept;

  // oneDNN matmul executions per run (one per block).
  int matmul_calls() const noexcept;
  int out_height() const noexcept;
  int out_width() const noexcept;
  std::string describe() const;

  struct Impl;

 private:
  explicit Conv(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace h2rat::onednn::winograd
