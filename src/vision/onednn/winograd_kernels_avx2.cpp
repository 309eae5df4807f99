// The Winograd transforms on AVX2 + FMA (8 lanes). This unit is compiled with -mavx2 -mfma and holds no code
// that runs before winograd_kernels() has checked the CPU: only the kernels and their table.
#include "vision/onednn/winograd_kernels.h"

#if defined(__x86_64__) && defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>

#include <cstddef>
#include <cstdint>

namespace h2rat::onednn::winograd {
namespace {

using V = __m256;
constexpr int kLanes = 8;
inline V load(const float* p) { return _mm256_loadu_ps(p); }
inline void store(float* p, V v) { _mm256_storeu_ps(p, v); }
inline V zero() { return _mm256_setzero_ps(); }
inline V add(V a, V b) { return _mm256_add_ps(a, b); }
inline V sub(V a, V b) { return _mm256_sub_ps(a, b); }
inline V scale(V a, float s) { return _mm256_mul_ps(a, _mm256_set1_ps(s)); }
inline V madd(V a, float s, V c) { return _mm256_fmadd_ps(a, _mm256_set1_ps(s), c); }
inline V vmax(V a, V b) { return _mm256_max_ps(a, b); }

#include "vision/onednn/winograd_transforms.inl"

// C[R x 8W] (+)= A[R x K] B[K x 8W] for one block of R rows and W vectors of columns, from packed panels: A as
// [k][R], B as [k][8W]. R * W accumulators stay in registers (at most 6 x 2 = 12 of the 16); two FMAs a cycle
// need at least 8 independent ones to hide the FMA latency, and 6 x 2 leaves 4 registers for the broadcasts
// and B's two vectors.
template <int R, int W>
inline void block(const float* a, int a_row, int a_k, const float* b, float* c, int ldc, int k_count, bool first) {
  __m256 acc[R][W];
#pragma GCC unroll 6
  for (int r = 0; r < R; ++r)
#pragma GCC unroll 2
    for (int w = 0; w < W; ++w)
      acc[r][w] = first ? _mm256_setzero_ps() : _mm256_loadu_ps(c + static_cast<std::ptrdiff_t>(r) * ldc + 8 * w);
#pragma GCC unroll 4
  for (int k = 0; k < k_count; ++k) {
    __m256 bk[W];
#pragma GCC unroll 2
    for (int w = 0; w < W; ++w) bk[w] = _mm256_loadu_ps(b + k * 8 * W + 8 * w);
#pragma GCC unroll 6
    for (int r = 0; r < R; ++r) {
      const __m256 ar = _mm256_broadcast_ss(a + k * a_k + r * a_row);
#pragma GCC unroll 2
      for (int w = 0; w < W; ++w) acc[r][w] = _mm256_fmadd_ps(ar, bk[w], acc[r][w]);
    }
  }
#pragma GCC unroll 6
  for (int r = 0; r < R; ++r)
#pragma GCC unroll 2
    for (int w = 0; w < W; ++w) _mm256_storeu_ps(c + static_cast<std::ptrdiff_t>(r) * ldc + 8 * w, acc[r][w]);
}

// A's element (r, k) is at a[r * a_row + k * a_k]: packed ([k][r]) or A's own rows.
template <int W>
inline void rows_block(int rows, const float* a, int a_row, int a_k, const float* b, float* c, int ldc, int k,
                       bool first) {
  switch (rows) {
    case 6: block<6, W>(a, a_row, a_k, b, c, ldc, k, first); break;
    case 5: block<5, W>(a, a_row, a_k, b, c, ldc, k, first); break;
    case 4: block<4, W>(a, a_row, a_k, b, c, ldc, k, first); break;
    case 3: block<3, W>(a, a_row, a_k, b, c, ldc, k, first); break;
    case 2: block<2, W>(a, a_row, a_k, b, c, ldc, k, first); break;
    default: block<1, W>(a, a_row, a_k, b, c, ldc, k, first); break;
  }
}

// A (rows x inner, row-major) in row blocks of 6 (the last one shorter), each inner x height contiguous as
// [k][r], block i0 at i0 * inner.
void pack_a(const float* a, int rows, int inner, float* out) {
  for (int i0 = 0; i0 < rows; i0 += 6) {
    const int height = rows - i0 < 6 ? rows - i0 : 6;
    float* blk = out + static_cast<std::ptrdiff_t>(i0) * inner;
    for (int r = 0; r < height; ++r) {
      const float* row = a + static_cast<std::ptrdiff_t>(i0 + r) * inner;
      for (int k = 0; k < inner; ++k) blk[k * height + r] = row[k];
    }
  }
}

// The inner dimension in chunks of kChunk (a panel of B, kChunk x 16 floats = 8 KiB, stays in L1 with the
// A block it meets), column panels inside, row blocks innermost; C accumulates over the chunks.
constexpr int kChunk = 128;

void products(const TileProducts& t) {
  auto aligned = [](float* p) {  // to 64 bytes (scratch has 32 floats of slack for the two)
    const std::uintptr_t u = reinterpret_cast<std::uintptr_t>(p);
    return reinterpret_cast<float*>((u + 63) & ~std::uintptr_t{63});
  };
  float* a_packed = aligned(t.scratch);
  float* b_scratch = aligned(a_packed + static_cast<std::ptrdiff_t>(t.rows) * t.inner);
  // A is packed where each block's A is new (tile blocks); in the channel-block schedule every block multiplies
  // the same whole-layer A, and repacking it per block cost more than its strided reads.
  const bool pack = t.b_packed;
  for (int p = 0; p < kPoints; ++p) {
    const float* a_point = t.a + p * t.a_point;
    if (pack) pack_a(a_point, t.rows, t.inner, a_packed);
    const float* b = t.b + p * t.b_point;
    if (!t.b_packed) {
      pack_products_b(b, t.inner, t.cols, b_scratch);
      b = b_scratch;
    }
    float* c = t.c + p * t.c_point;
    for (int k0 = 0; k0 < t.inner; k0 += kChunk) {
      const int k = t.inner - k0 < kChunk ? t.inner - k0 : kChunk;
      for (int j0 = 0; j0 < t.cols; j0 += 16) {
        const int width = t.cols - j0 >= 16 ? 16 : 8;
        const float* panel = b + static_cast<std::ptrdiff_t>(j0) * t.inner + static_cast<std::ptrdiff_t>(k0) * width;
        for (int i0 = 0; i0 < t.rows; i0 += 6) {
          const int height = t.rows - i0 < 6 ? t.rows - i0 : 6;
          const float* blk = pack ? a_packed + static_cast<std::ptrdiff_t>(i0) * t.inner + static_cast<std::ptrdiff_t>(k0) * height
                                  : a_point + static_cast<std::ptrdiff_t>(i0) * t.inner + k0;
          const int a_row = pack ? 1 : t.inner, a_k = pack ? height : 1;
          float* out = c + static_cast<std::ptrdiff_t>(i0) * t.cols + j0;
          if (width == 16) rows_block<2>(height, blk, a_row, a_k, panel, out, t.cols, k, k0 == 0);
          else rows_block<1>(height, blk, a_row, a_k, panel, out, t.cols, k, k0 == 0);
        }
      }
    }
  }
}

}  // namespace

extern const Kernels avx2_table;
const Kernels avx2_table{"avx2", kLanes, input_tile, output_tile, filter, products};

}  // namespace h2rat::onednn::winograd
#endif
