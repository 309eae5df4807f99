// The Winograd transforms on AVX2 + FMA (8 lanes). This unit is compiled with -mavx2 -mfma and holds no code
// that runs before winograd_kernels() has checked the CPU: only the kernels and their table.
#include "vision/onednn/winograd_kernels.h"

#if defined(__x86_64__) && defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>

#include <cstddef>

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

// C[R x 8W] = A[R x K] B[K x 8W] for one block of R rows and W vectors of columns: R * W accumulators in
// registers (at most 6 x 2 = 12 of the 16), A's elements broadcast, B's rows loaded once per k for all R rows.
// Two FMAs a cycle need R * W >= 8 independent accumulators to hide the FMA latency; 6 x 2 keeps 4 registers
// for the broadcasts and B.
template <int R, int W>
inline void block(const float* a, int lda, const float* b, int ldb, float* c, int ldc, int k_count, bool first) {
  __m256 acc[R][W];
#pragma GCC unroll 6
  for (int r = 0; r < R; ++r)
#pragma GCC unroll 2
    for (int w = 0; w < W; ++w)
      acc[r][w] = first ? _mm256_setzero_ps() : _mm256_loadu_ps(c + static_cast<std::ptrdiff_t>(r) * ldc + 8 * w);
  for (int k = 0; k < k_count; ++k) {
    __m256 bk[W];
#pragma GCC unroll 2
    for (int w = 0; w < W; ++w) bk[w] = _mm256_loadu_ps(b + static_cast<std::ptrdiff_t>(k) * ldb + 8 * w);
#pragma GCC unroll 6
    for (int r = 0; r < R; ++r) {
      const __m256 ar = _mm256_broadcast_ss(a + static_cast<std::ptrdiff_t>(r) * lda + k);
#pragma GCC unroll 2
      for (int w = 0; w < W; ++w) acc[r][w] = _mm256_fmadd_ps(ar, bk[w], acc[r][w]);
    }
  }
#pragma GCC unroll 6
  for (int r = 0; r < R; ++r)
#pragma GCC unroll 2
    for (int w = 0; w < W; ++w) _mm256_storeu_ps(c + static_cast<std::ptrdiff_t>(r) * ldc + 8 * w, acc[r][w]);
}

template <int W>
inline void rows_block(int rows, const float* a, int lda, const float* b, int ldb, float* c, int ldc, int k,
                       bool first) {
  switch (rows) {
    case 6: block<6, W>(a, lda, b, ldb, c, ldc, k, first); break;
    case 5: block<5, W>(a, lda, b, ldb, c, ldc, k, first); break;
    case 4: block<4, W>(a, lda, b, ldb, c, ldc, k, first); break;
    case 3: block<3, W>(a, lda, b, ldb, c, ldc, k, first); break;
    case 2: block<2, W>(a, lda, b, ldb, c, ldc, k, first); break;
    default: block<1, W>(a, lda, b, ldb, c, ldc, k, first); break;
  }
}

// The inner dimension in chunks of kChunk (a panel of B, kChunk x 16 floats = 8 KiB, stays in L1 with the A
// rows it meets), column panels of 16 inside, row blocks of 6 innermost; C accumulates over the chunks.
constexpr int kChunk = 128;

void products(const TileProducts& t) {
  for (int p = 0; p < kPoints; ++p) {
    const float* a = t.a + p * t.a_point;
    const float* b = t.b + p * t.b_point;
    float* c = t.c + p * t.c_point;
    for (int k0 = 0; k0 < t.inner; k0 += kChunk) {
      const int k = t.inner - k0 < kChunk ? t.inner - k0 : kChunk;
      const float* bk = b + static_cast<std::ptrdiff_t>(k0) * t.cols;
      int j = 0;
      for (; j + 16 <= t.cols; j += 16)
        for (int i = 0; i < t.rows; i += 6)
          rows_block<2>(t.rows - i < 6 ? t.rows - i : 6, a + static_cast<std::ptrdiff_t>(i) * t.inner + k0, t.inner,
                        bk + j, t.cols, c + static_cast<std::ptrdiff_t>(i) * t.cols + j, t.cols, k, k0 == 0);
      for (; j + 8 <= t.cols; j += 8)
        for (int i = 0; i < t.rows; i += 6)
          rows_block<1>(t.rows - i < 6 ? t.rows - i : 6, a + static_cast<std::ptrdiff_t>(i) * t.inner + k0, t.inner,
                        bk + j, t.cols, c + static_cast<std::ptrdiff_t>(i) * t.cols + j, t.cols, k, k0 == 0);
    }
  }
}

}  // namespace

extern const Kernels avx2_table;
const Kernels avx2_table{"avx2", kLanes, input_tile, output_tile, filter, products};

}  // namespace h2rat::onednn::winograd
#endif
