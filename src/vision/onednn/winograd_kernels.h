// The transforms of the Winograd convolution F(4x4, 3x3) (Lavin and Gray, "Fast Algorithms for Convolutional
// Neural Networks", 2016): a 6x6 input patch d becomes V = B^T d B, a 3x3 filter g becomes U = G g G^T, and
// the 6x6 products M (summed over input channels by a GEMM, winograd_conv.h) become the 4x4 outputs
// Y = A^T M A. Activations are NHWC, so every transform works on a vector of consecutive channels at once.
//
// Three builds of the same code: portable C++ (any CPU), AVX2 + FMA (8 lanes) and AVX-512 (16 lanes), each in
// its own translation unit compiled for that ISA; winograd_kernels() picks one for this CPU. A vector kernel
// handles whole vectors only: the caller runs the portable one on a remainder of channels (run_* below).
//
// This header is included by the ISA-specific translation units, so it declares only plain data and
// functions: no inline code that another unit could end up sharing compiled for the wrong ISA.
#pragma once

#include <cstddef>

namespace h2rat::onednn::winograd {

constexpr int kTile = 4;    // outputs per tile side (m)
constexpr int kAlpha = 6;   // input patch side (m + r - 1)
constexpr int kPoints = 36; // kAlpha * kAlpha: the number of GEMMs per layer

// One 6x6 input patch, n channels: reads src (NHWC, already offset to the first channel) at rows y0..y0+5,
// columns x0..x0+5 (zero outside 0..height-1 / 0..width-1: the convolution's padding) and writes point p of
// channel c to dst[p * point_stride + c].
struct InputTile {
  const float* src;
  int height, width;
  size_t pixel_stride;  // floats between neighbouring pixels (the layer's input channels)
  int y0, x0;
  float* dst;
  size_t point_stride;
  int n;
};

// One tile's 6x6 products for n output channels (src[p * point_stride + c]) -> its 4x4 outputs, plus bias,
// ReLU, and with pool the 2x2 max of each 2x2 block (the tile origin is even, so pooling windows never straddle
// tiles). Writes dst (NHWC, already offset to the first channel): the outputs at rows y0.. / columns x0.. that
// lie inside height x width, or with pool the pooled outputs inside (height / 2) x (width / 2).
struct OutputTile {
  const float* src;
  size_t point_stride;
  const float* bias;
  float* dst;
  int height, width;    // the convolution's output (before pooling)
  size_t pixel_stride;  // floats between neighbouring output pixels (the layer's output channels)
  int y0, x0;           // the tile's first output row and column (multiples of kTile)
  bool pool;
  int n;
};

// One input channel of n filters: src holds the 3x3 taps of consecutive output channels as 9 rows of
// tap_stride floats (weights stored [in][tap][out]); writes point p of filter k to dst[p * point_stride + k].
struct FilterTaps {
  const float* src;
  size_t tap_stride;
  float* dst;
  size_t point_stride;
  int n;
};

// The 36 tile products of a block: for every point p, C_p = A_p B_p with A_p rows x inner, B_p inner x cols and
// C_p rows x cols, A and C row-major (A's rows `inner` apart, C's `cols`), the points a_point / b_point /
// c_point floats apart. B is row-major (`cols` apart) or, with b_packed, in column panels (pack_products_b).
// cols must be a multiple of 8. scratch: products_scratch_floats() floats, 64-byte aligned, for the packed
// copies of A (and of B when it is not packed).
struct TileProducts {
  int rows, inner, cols;
  const float* a;
  size_t a_point;
  const float* b;
  size_t b_point;
  bool b_packed;
  float* c;
  size_t c_point;
  float* scratch;
};

// One point's B (inner x cols, row-major) in column panels: 16 columns at a time (the last 8 where cols is
// an odd multiple of 8), each panel inner x width contiguous, panel j0 at j0 * inner.
void pack_products_b(const float* b, int inner, int cols, float* out) noexcept;
size_t products_scratch_floats(int rows, int inner, int cols, bool b_packed) noexcept;

struct Kernels {
  const char* name;  // "generic", "avx2", "avx512"
  int lanes;         // channels per vector; every n passed must be a multiple of it
  void (*input_tile)(const InputTile&);
  void (*output_tile)(const OutputTile&);
  void (*filter)(const FilterTaps&);
  // Our own products where oneDNN's matmul is not good enough (nullptr: oneDNN's). On AVX2, oneDNN 2.6's
  // matmul runs its generic jit sgemm, which allocates packing buffers on every call (20,000 a frame);
  // AVX-512 gets oneDNN's brgemm matmul, which takes our scratchpad and allocates nothing.
  void (*products)(const TileProducts&);
};

enum class KernelChoice { automatic, generic, avx2, avx512 };

const Kernels& generic_kernels() noexcept;
// nullptr when this build has no such kernel (not x86-64) or the CPU cannot run it.
const Kernels* avx2_kernels() noexcept;
const Kernels* avx512_kernels() noexcept;

// automatic: avx512 where the CPU has AVX-512F, else avx2 where it has AVX2 and FMA, else generic;
// H2RAT_WINOGRAD_KERNEL=generic|avx2|avx512 in the environment forces one (when the CPU runs it).
// nullptr for an explicit choice the CPU cannot run.
const Kernels* winograd_kernels(KernelChoice choice) noexcept;

// The kernel on whole vectors, then the portable kernel on the remaining channels.
void run_input_tile(const Kernels& k, InputTile a) noexcept;
void run_output_tile(const Kernels& k, OutputTile a) noexcept;
void run_filter(const Kernels& k, FilterTaps a) noexcept;

}  // namespace h2rat::onednn::winograd
