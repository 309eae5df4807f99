// The Winograd transforms on AVX-512F (16 lanes). This unit is compiled with -mavx512f -mfma and holds no code
// that runs before winograd_kernels() has checked the CPU: only the kernels and their table.
#include "vision/onednn/winograd_kernels.h"

#if defined(__x86_64__) && defined(__AVX512F__)
#include <immintrin.h>

namespace h2rat::onednn::winograd {
namespace {

using V = __m512;
constexpr int kLanes = 16;
inline V load(const float* p) { return _mm512_loadu_ps(p); }
inline void store(float* p, V v) { _mm512_storeu_ps(p, v); }
inline V zero() { return _mm512_setzero_ps(); }
inline V add(V a, V b) { return _mm512_add_ps(a, b); }
inline V sub(V a, V b) { return _mm512_sub_ps(a, b); }
inline V scale(V a, float s) { return _mm512_mul_ps(a, _mm512_set1_ps(s)); }
inline V madd(V a, float s, V c) { return _mm512_fmadd_ps(a, _mm512_set1_ps(s), c); }
// (_mm512_max_ps merges into _mm512_undefined_ps(), which GCC 12 warns about as maybe uninitialized.)
inline V vmax(V a, V b) { return _mm512_maskz_max_ps(static_cast<__mmask16>(0xFFFF), a, b); }

#include "vision/onednn/winograd_transforms.inl"

}  // namespace

extern const Kernels avx512_table;
const Kernels avx512_table{"avx512", kLanes, input_tile, output_tile, filter, nullptr};

}  // namespace h2rat::onednn::winograd
#endif
