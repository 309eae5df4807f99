// Our Winograd F(4x4, 3x3) layer against an independent direct convolution (double sums, written here), layer
// by layer: odd sizes and channel counts (vector tails, partial tiles, odd pooling), both schedules (kept
// filters in tile blocks; filters made per output-channel block), every transform kernel this CPU runs
// (generic, avx2, avx512), 1 and 2 threads, fixed seeds. The whole trunk is in onednn_parity_test.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <vector>

#include <oneapi/dnnl/dnnl.hpp>

#include "vision/onednn/winograd_conv.h"
#include "vision/onednn/winograd_kernels.h"

namespace h2rat::onednn {
namespace {

using winograd::KernelChoice;

struct Case {
  int in_channels, out_channels, height, width;
  bool pool;
};

// NHWC in, NHWC out: 3x3, pad 1, stride 1, + bias, ReLU, then 2x2 max pool (floor) when asked.
std::vector<float> direct_reference(const VggConv& conv, const std::vector<float>& in, int h, int w) {
  const int c_in = conv.in_channels, c_out = conv.out_channels;
  std::vector<float> out(static_cast<size_t>(h) * w * c_out);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < c_out; ++k) {
        double sum = conv.bias[k];
        for (int u = 0; u < 3; ++u)
          for (int v = 0; v < 3; ++v) {
            const int yy = y + u - 1, xx = x + v - 1;
            if (yy < 0 || yy >= h || xx < 0 || xx >= w) continue;
            for (int c = 0; c < c_in; ++c)
              sum += static_cast<double>(in[(static_cast<size_t>(yy) * w + xx) * c_in + c]) *
                     conv.weight[((static_cast<size_t>(k) * c_in + c) * 3 + u) * 3 + v];
          }
        out[(static_cast<size_t>(y) * w + x) * c_out + k] = static_cast<float>(std::max(sum, 0.0));
      }
  if (!conv.pool_after) return out;
  const int ph = h / 2, pw = w / 2;
  std::vector<float> pooled(static_cast<size_t>(ph) * pw * c_out);
  for (int y = 0; y < ph; ++y)
    for (int x = 0; x < pw; ++x)
      for (int k = 0; k < c_out; ++k) {
        float m = 0.f;
        for (int dy = 0; dy < 2; ++dy)
          for (int dx = 0; dx < 2; ++dx)
            m = std::max(m, out[((static_cast<size_t>(2 * y + dy)) * w + 2 * x + dx) * c_out + k]);
        pooled[(static_cast<size_t>(y) * pw + x) * c_out + k] = m;
      }
  return pooled;
}

double relative_l2(const std::vector<float>& a, const std::vector<float>& b) {
  double num = 0, den = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    num += (static_cast<double>(a[i]) - b[i]) * (static_cast<double>(a[i]) - b[i]);
    den += static_cast<double>(b[i]) * b[i];
  }
  return std::sqrt(num / std::max(den, 1e-30));
}

VggConv random_conv(const Case& c, unsigned seed) {
  std::mt19937 rng(seed);
  // He-like scale, as trained VGG filters have; the bias shifts some outputs below zero (ReLU matters).
  std::normal_distribution<float> weight(0.f, std::sqrt(2.f / (9.f * c.in_channels)));
  std::normal_distribution<float> bias(0.f, 0.1f);
  VggConv conv;
  conv.name = "test";
  conv.in_channels = c.in_channels;
  conv.out_channels = c.out_channels;
  conv.pool_after = c.pool;
  conv.weight.resize(static_cast<size_t>(c.out_channels) * c.in_channels * 9);
  for (float& v : conv.weight) v = weight(rng);
  conv.bias.resize(c.out_channels);
  for (float& v : conv.bias) v = bias(rng);
  return conv;
}

struct AlignedFloats {
  float* data = nullptr;
  explicit AlignedFloats(size_t n) {
    data = static_cast<float*>(std::aligned_alloc(64, (std::max<size_t>(n, 16) * sizeof(float) + 63) / 64 * 64));
  }
  ~AlignedFloats() { std::free(data); }
};

// Runs the layer on a random post-ReLU-like input and returns its relative L2 error against the reference.
double layer_error(const Case& c, const winograd::Kernels& kernels, int threads, unsigned seed, bool* channel_blocks) {
  const VggConv conv = random_conv(c, seed);
  std::mt19937 rng(seed + 1);
  std::uniform_real_distribution<float> value(0.f, 2.f);
  std::vector<float> in(static_cast<size_t>(c.height) * c.width * c.in_channels);
  for (float& v : in) v = value(rng);

  const dnnl::engine engine(dnnl::engine::kind::cpu, 0);
  std::unique_ptr<winograd::Conv> layer = winograd::Conv::create(conv, c.height, c.width, kernels, threads, engine);
  const winograd::WorkspaceNeeds needs = layer->needs();
  if (channel_blocks) *channel_blocks = needs.shared_floats > 0;
  AlignedFloats shared(needs.shared_floats), per_thread(needs.thread_floats * threads),
      scratch((needs.thread_scratchpad_bytes / sizeof(float) + 16) * threads);
  winograd::Workspace w;
  w.shared = shared.data;
  for (int t = 0; t < threads; ++t) {
    w.thread.push_back(per_thread.data + t * needs.thread_floats);
    w.thread_scratchpad.push_back(scratch.data + t * (needs.thread_scratchpad_bytes / sizeof(float) + 16));
  }
  layer->bind(w);
  const int oh = c.pool ? c.height / 2 : c.height, ow = c.pool ? c.width / 2 : c.width;
  EXPECT_EQ(layer->out_height(), oh);
  EXPECT_EQ(layer->out_width(), ow);
  std::vector<float> out(static_cast<size_t>(oh) * ow * c.out_channels, -1.f);
  const Status st = layer->run(in.data(), out.data());
  EXPECT_TRUE(st.ok()) << st.message();
  return relative_l2(out, direct_reference(conv, in, c.height, c.width));
}

std::vector<KernelChoice> kernels_here() {
  std::vector<KernelChoice> k{KernelChoice::generic};
  if (winograd::avx2_kernels()) k.push_back(KernelChoice::avx2);
  if (winograd::avx512_kernels()) k.push_back(KernelChoice::avx512);
  return k;
}

// Lavin and Gray's F(4x4, 3x3) loses a few bits to its transforms; 1e-5 is ~100x float's epsilon, and about
// 10x what these layers measure.
constexpr double kLayerTolerance = 1e-5;

const Case kCases[] = {
    {5, 7, 13, 11, false},   // odd everything: partial tiles on both sides, channel tails in every kernel
    {3, 16, 4, 4, true},     // one tile, one pooled block
    {19, 24, 10, 7, true},   // odd width pooled (the last column is dropped)
    {64, 64, 37, 29, true},  // many tiles, several tile blocks
    {17, 33, 1, 1, false},   // a single pixel: only the centre tap sees data
};

TEST(WinogradLayer, MatchesDirectForEveryKernel) {
  for (KernelChoice choice : kernels_here()) {
    const winograd::Kernels* kernels = winograd::winograd_kernels(choice);
    ASSERT_NE(kernels, nullptr);
    unsigned seed = 7;
    for (const Case& c : kCases) {
      for (int threads : {1, 2}) {
        const double err = layer_error(c, *kernels, threads, seed++, nullptr);
        std::printf("  %-7s %3d->%3d %2dx%2d%s, %d thread(s): relative L2 %.2e\n", kernels->name, c.in_channels,
                    c.out_channels, c.height, c.width, c.pool ? " pool" : "     ", threads, err);
        EXPECT_LT(err, kLayerTolerance) << kernels->name << " " << c.in_channels << "->" << c.out_channels << " "
                                        << c.height << "x" << c.width;
      }
    }
  }
}

// Layers whose transformed filters would be too large to keep (as conv4_x and conv5_x): the filters are
// made per block of output channels on every run; 300 outputs leave a partial last block, 300 inputs a tail.
TEST(WinogradLayer, FiltersMadePerChannelBlockMatchDirect) {
  for (KernelChoice choice : kernels_here()) {
    const winograd::Kernels* kernels = winograd::winograd_kernels(choice);
    for (const Case& c : {Case{300, 300, 9, 7, true}, Case{320, 304, 8, 8, false}}) {
      bool channel_blocks = false;
      const double err = layer_error(c, *kernels, 2, 11, &channel_blocks);
      std::printf("  %-7s %3d->%3d %2dx%2d, filters per block: relative L2 %.2e\n", kernels->name, c.in_channels,
                  c.out_channels, c.height, c.width, err);
      EXPECT_TRUE(channel_blocks) << "this case was meant to exercise the output-channel schedule";
      EXPECT_LT(err, kLayerTolerance) << kernels->name;
    }
  }
}

TEST(WinogradKernels, AutomaticIsTheWidestThisCpuRuns) {
  const winograd::Kernels* k = winograd::winograd_kernels(KernelChoice::automatic);
  ASSERT_NE(k, nullptr);
  if (std::getenv("H2RAT_WINOGRAD_KERNEL") != nullptr) GTEST_SKIP() << "H2RAT_WINOGRAD_KERNEL is set";
  if (winograd::avx512_kernels())
    EXPECT_STREQ(k->name, "avx512");
  else if (winograd::avx2_kernels())
    EXPECT_STREQ(k->name, "avx2");
  else
    EXPECT_STREQ(k->name, "generic");
  EXPECT_EQ(winograd::generic_kernels().lanes, 1);
}

}  // namespace
}  // namespace h2rat::onednn
