// The Winograd transforms on AVX2 + FMA (8 lanes). This unit is compiled with -mavx2 -mfma and holds no code
// that runs before winograd_kernels() has checked the CPU: only the kernels and their table.
#include "vision/onednn/winograd_kernels.h"

#if defined(__x86_64__) && defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>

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

}  // namespace

extern const Kernels avx2_table;
const Kernels avx2_table{"avx2", kLanes, input_tile, output_tile, filter};

}  // namespace h2rat::onednn::winograd
#endif
