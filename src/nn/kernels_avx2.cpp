// AVX2 + FMA kernels of the reminder path; see kernels.h for why they are intrinsics in function-level
// target attributes rather than Eigen in a translation unit built with -mavx2.
#include "nn/kernels.h"

#include <cmath>
#include <cstddef>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define H2RAT_HAVE_X86 1
#include <cpuid.h>
#define H2RAT_AVX2 __attribute__((target("avx2,fma,f16c")))
#else
#define H2RAT_HAVE_X86 0
#endif

namespace h2rat::nn::avx2 {

#if H2RAT_HAVE_X86

bool cpu_has_avx2_fma() noexcept {
  __builtin_cpu_init();
  unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
  const bool f16c = __get_cpuid(1, &eax, &ebx, &ecx, &edx) && (ecx & bit_F16C);  // the fp16 panels' widening
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && f16c;
}

namespace {

// ---- element-wise functions ---------------------------------------------------------------------------------
// exp by range reduction x = n ln2 + r, |r| <= ln2 / 2, then a Taylor polynomial for e^r and 2^n from the
// exponent bits. Float: degree 7 (< 6e-9, below float's half ulp); double: degree 10 (see exp_pd). ln2 is split in a high part with trailing
// zero bits and a low part (Cody-Waite) so n ln2 is subtracted without rounding. n is rounded by adding
// 1.5 2^m (m = mantissa bits), which leaves n in the low bits of the sum, so 2^n needs one integer add and
// shift. The polynomials are evaluated by Estrin's scheme (independent pairs, then powers of r^2) rather
// than Horner's: these loops are bound by the latency of one element's dependency chain over what the
// core's reorder window can overlap, and Estrin halves that chain.

// c0 + c1 r, one term pair of Estrin's scheme.
H2RAT_AVX2 inline __m256d pair_pd(__m256d r, double c0, double c1) {
  return _mm256_fmadd_pd(_mm256_set1_pd(c1), r, _mm256_set1_pd(c0));
}
H2RAT_AVX2 inline __m256 pair_ps(__m256 r, float c0, float c1) {
  return _mm256_fmadd_ps(_mm256_set1_ps(c1), r, _mm256_set1_ps(c0));
}

// tanh of N vectors at once: tanh(|x|) = (1 - t) / (1 + t) with t = e^(-2|x|) <= 1, sign restored; e^y
// (y <= 0) as above, degree 7. Each step runs over all N vectors before the next, so N independent chains
// sit side by side in the instruction stream: the core's floating-point scheduler holds only a few dozen
// waiting operations, too few to overlap the ~60-cycle chain of one vector with the next one's on its own
// (one vector at a time ran at ~22 cycles per vector, four side by side at about a third of that).
// The absolute error is about one float ulp of 1 (6e-8) for every x, which is what matters here: the
// values are summed into a score.
template <int N>
H2RAT_AVX2 inline void tanh_ps(__m256* x) {
  const __m256 sign = _mm256_set1_ps(-0.0f), one = _mm256_set1_ps(1.0f);
  const __m256 magic = _mm256_set1_ps(12582912.0f);  // 1.5 * 2^23
  __m256 y[N], k[N], r[N], t[N];
#pragma GCC unroll 8
  for (int i = 0; i < N; ++i) y[i] = _mm256_max_ps(_mm256_mul_ps(_mm256_andnot_ps(sign, x[i]), _mm256_set1_ps(-2.0f)),
                                                   _mm256_set1_ps(-87.0f));
#pragma GCC unroll 8
  for (int i = 0; i < N; ++i) k[i] = _mm256_fmadd_ps(y[i], _mm256_set1_ps(1.44269504088896341f), magic);
#pragma GCC unroll 8
  for (int i = 0; i < N; ++i) {
    const __m256 n = _mm256_sub_ps(k[i], magic);
    r[i] = _mm256_fnmadd_ps(n, _mm256_set1_ps(0.693359375f), y[i]);
    r[i] = _mm256_fnmadd_ps(n, _mm256_set1_ps(-2.12194440e-4f), r[i]);
  }
#pragma GCC unroll 8
  for (int i = 0; i < N; ++i) {
    const __m256 r2 = _mm256_mul_ps(r[i], r[i]);
    const __m256 lo = _mm256_fmadd_ps(pair_ps(r[i], 1.0f / 2, 1.0f / 6), r2, pair_ps(r[i], 1.0f, 1.0f));
    const __m256 hi = _mm256_fmadd_ps(pair_ps(r[i], 1.0f / 720, 1.0f / 5040), r2, pair_ps(r[i], 1.0f / 24, 1.0f / 120));
    t[i] = _mm256_fmadd_ps(hi, _mm256_mul_ps(r2, r2), lo);
  }
#pragma GCC unroll 8
  for (int i = 0; i < N; ++i) {
    const __m256i e = _mm256_slli_epi32(_mm256_add_epi32(_mm256_castps_si256(k[i]), _mm256_set1_epi32(127)), 23);
    t[i] = _mm256_mul_ps(t[i], _mm256_castsi256_ps(e));
  }
  // 1 / (1 + t) by the reciprocal estimate and one Newton step (relative error ~2e-7 after it, against
  // vdivps' several-cycle throughput); 1 + t lies in [1, 2], far from the estimate's edge cases.
#pragma GCC unroll 8
  for (int i = 0; i < N; ++i) {
    const __m256 den = _mm256_add_ps(one, t[i]);
    __m256 inv = _mm256_rcp_ps(den);
    inv = _mm256_mul_ps(inv, _mm256_fnmadd_ps(den, inv, _mm256_set1_ps(2.0f)));
    x[i] = _mm256_or_ps(_mm256_mul_ps(_mm256_sub_ps(one, t[i]), inv), _mm256_and_ps(x[i], sign));
  }
}

H2RAT_AVX2 inline float horizontal_sum(__m256 v) {
  __m128 s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  s = _mm_hadd_ps(s, s);
  s = _mm_hadd_ps(s, s);
  return _mm_cvtss_f32(s);
}

// ---- matrix-vector products ---------------------------------------------------------------------------------

// y[0, 8N) (=, +=) A[0, 8N) x over `cols` columns of A (column-major, leading dimension lda): 8N rows held in N
// AVX accumulators, one broadcast of x and N fused multiply-adds per column.
template <int N>
H2RAT_AVX2 inline void gemv_rows(const float* A, int cols, std::ptrdiff_t lda, const float* x, float* y,
                                 bool accumulate) {
  __m256 acc[N];
#pragma GCC unroll 8
  for (int i = 0; i < N; ++i) acc[i] = accumulate ? _mm256_loadu_ps(y + 8 * i) : _mm256_setzero_ps();
  for (int c = 0; c < cols; ++c) {
    const __m256 xc = _mm256_broadcast_ss(x + c);
    const float* a = A + c * lda;
#pragma GCC unroll 8
    for (int i = 0; i < N; ++i) acc[i] = _mm256_fmadd_ps(_mm256_loadu_ps(a + 8 * i), xc, acc[i]);
  }
#pragma GCC unroll 8
  for (int i = 0; i < N; ++i) _mm256_storeu_ps(y + 8 * i, acc[i]);
}

// z[0, 8N) += A[0, 8N) x for one panel of W_hh (column-major, leading dimension 8N), z in double. The sum
// runs in float over blocks of kBlock columns and each block's partial sum is added to z in double: a float
// sum of n terms done in one accumulator is off by about n/sqrt(2) float ulps of a term, in blocks by
// sqrt(n kBlock / 2), 2.8x better at d = 64 and 5.7x at d = 256. It costs a few conversions per block: about
// 5 % of the LSTM's time at kBlock 16, a little more at 8, the size at which a random d = 256 model's smallest
// components of R (|R_j| ~ 2e-4) stay within the parity tolerance (tests/core/kernel_test.cpp; 1.2e-5 at 16).
constexpr int kBlock = 8;

// z[0, 8N) += the N float accumulators, widened to double.
template <int N>
H2RAT_AVX2 inline void add_to_double(const __m256* acc, double* z) {
#pragma GCC unroll 8
  for (int i = 0; i < N; ++i) {
    double* zi = z + 8 * i;
    _mm256_storeu_pd(zi, _mm256_add_pd(_mm256_loadu_pd(zi), _mm256_cvtps_pd(_mm256_castps256_ps128(acc[i]))));
    _mm256_storeu_pd(zi + 4, _mm256_add_pd(_mm256_loadu_pd(zi + 4), _mm256_cvtps_pd(_mm256_extractf128_ps(acc[i], 1))));
  }
}

template <int N>
H2RAT_AVX2 inline void recurrent_rows(const float* A, int cols, const float* x, double* z) {
  for (int c0 = 0; c0 < cols; c0 += kBlock) {
    const int c1 = c0 + kBlock < cols ? c0 + kBlock : cols;
    __m256 acc[N];
#pragma GCC unroll 8
    for (int i = 0; i < N; ++i) acc[i] = _mm256_setzero_ps();
    for (int c = c0; c < c1; ++c) {
      const __m256 xc = _mm256_broadcast_ss(x + c);
      const float* a = A + static_cast<std::ptrdiff_t>(c) * (8 * N);
#pragma GCC unroll 8
      for (int i = 0; i < N; ++i) acc[i] = _mm256_fmadd_ps(_mm256_load_ps(a + 8 * i), xc, acc[i]);
    }
    add_to_double<N>(acc, z);
  }
}

// The compact panels (network.h): the weight error (2^-9 relative for bf16, 2^-12 for fp16, 1/254 of a block's
// largest weight for int8) is far above a float sum's, so the float sums run over 256 columns (a whole panel at
// d = 256) before z: at 64, widening the sums to double and adding them to z four times per panel was a
// measurable part of the fp16 LSTM (docs/benchmarks.md).
constexpr int kCompactBlock = 256;

// How far ahead of the 16-bit products their weights are prefetched: a pass finds part of W_hh beyond L2 (in 16
// bits it is as large as a Zen 3 L2), and the hardware prefetcher alone leaves the loads waiting; 512 B to 2 KiB
// ahead did about equally well (docs/benchmarks.md).
constexpr int kPrefetchBytes = 1024;

// fp16: each column's kPanelRows halves widened by vcvtph2ps.
H2RAT_AVX2 inline void recurrent_rows_fp16(const std::uint16_t* A, int cols, const float* x, double* z) {
  constexpr int N = kPanelRows / 8;
  for (int c0 = 0; c0 < cols; c0 += kCompactBlock) {
    const int c1 = c0 + kCompactBlock < cols ? c0 + kCompactBlock : cols;
    __m256 acc[N];
#pragma GCC unroll 8
    for (int i = 0; i < N; ++i) acc[i] = _mm256_setzero_ps();
    for (int c = c0; c < c1; ++c) {
      const __m256 xc = _mm256_broadcast_ss(x + c);
      const __m128i* a = reinterpret_cast<const __m128i*>(A + static_cast<std::ptrdiff_t>(c) * kPanelRows);
      // Part of W_hh is beyond L2 on a pass (see kPrefetchBytes): ask for the lines 8 columns ahead; past the
      // panel's end that is the next panel in memory, harmless when the pass goes the other way.
      _mm_prefetch(reinterpret_cast<const char*>(a) + kPrefetchBytes, _MM_HINT_T0);
      _mm_prefetch(reinterpret_cast<const char*>(a) + kPrefetchBytes + 64, _MM_HINT_T0);
#pragma GCC unroll 8
      for (int i = 0; i < N; ++i) acc[i] = _mm256_fmadd_ps(_mm256_cvtph_ps(_mm_load_si128(a + i)), xc, acc[i]);
    }
    add_to_double<N>(acc, z);
  }
}

// bf16: a 32-bit word holds the weights of two columns; the high one is the word with its low half cleared,
// the low one the word shifted left by 16.
H2RAT_AVX2 inline void recurrent_rows_bf16(const std::uint32_t* A, int pairs, const float* x, double* z) {
  constexpr int N = kPanelRows / 8;
  const __m256i high = _mm256_set1_epi32(static_cast<int>(0xffff0000u));
  for (int m0 = 0; m0 < pairs; m0 += kCompactBlock / 2) {
    const int m1 = m0 + kCompactBlock / 2 < pairs ? m0 + kCompactBlock / 2 : pairs;
    __m256 acc[N];
#pragma GCC unroll 8
    for (int i = 0; i < N; ++i) acc[i] = _mm256_setzero_ps();
    for (int m = m0; m < m1; ++m) {
      const __m256 x0 = _mm256_broadcast_ss(x + 2 * m), x1 = _mm256_broadcast_ss(x + 2 * m + 1);
      const __m256i* a = reinterpret_cast<const __m256i*>(A + static_cast<std::ptrdiff_t>(m) * kPanelRows);
      for (int l = 0; l < 4; ++l) _mm_prefetch(reinterpret_cast<const char*>(a) + 2 * kPrefetchBytes + 64 * l, _MM_HINT_T0);
#pragma GCC unroll 8
      for (int i = 0; i < N; ++i) {
        const __m256i v = _mm256_load_si256(a + i);
        acc[i] = _mm256_fmadd_ps(_mm256_castsi256_ps(_mm256_slli_epi32(v, 16)), x0, acc[i]);
        acc[i] = _mm256_fmadd_ps(_mm256_castsi256_ps(_mm256_and_si256(v, high)), x1, acc[i]);
      }
    }
    add_to_double<N>(acc, z);
  }
}

// int8: each column's kPanelRows bytes sign-extended and converted; a block's sums times its row scales.
H2RAT_AVX2 inline void recurrent_rows_int8(const std::int8_t* A, const float* scales, int cols, const float* x,
                                           double* z) {
  constexpr int N = kPanelRows / 8;
  for (int c0 = 0, b = 0; c0 < cols; c0 += kInt8Block, ++b) {
    const int c1 = c0 + kInt8Block < cols ? c0 + kInt8Block : cols;
    __m256 acc[N];
#pragma GCC unroll 8
    for (int i = 0; i < N; ++i) acc[i] = _mm256_setzero_ps();
    for (int c = c0; c < c1; ++c) {
      const __m256 xc = _mm256_broadcast_ss(x + c);
      const std::int8_t* a = A + static_cast<std::ptrdiff_t>(c) * kPanelRows;
#pragma GCC unroll 8
      for (int i = 0; i < N; ++i) {
        const __m256i q = _mm256_cvtepi8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(a + 8 * i)));
        acc[i] = _mm256_fmadd_ps(_mm256_cvtepi32_ps(q), xc, acc[i]);
      }
    }
    const float* s = scales + static_cast<std::ptrdiff_t>(b) * kPanelRows;
#pragma GCC unroll 8
    for (int i = 0; i < N; ++i) acc[i] = _mm256_mul_ps(acc[i], _mm256_load_ps(s + 8 * i));
    add_to_double<N>(acc, z);
  }
}

// z += W_hh h for one panel in w.precision.
H2RAT_AVX2 inline void recurrent_panel(const Weights& w, int panel, const float* h, double* z) {
  const int d = w.dims.hidden_dim;
  const std::ptrdiff_t p = panel;
  switch (w.precision) {
    case Recurrent::fp16:
      recurrent_rows_fp16(w.recurrent_fp16.data() + p * kPanelRows * d, d, h, z);
      break;
    case Recurrent::bf16: {
      const int pairs = (d + 1) / 2;
      recurrent_rows_bf16(w.recurrent_bf16.data() + p * kPanelRows * pairs, pairs, h, z);
      break;
    }
    case Recurrent::int8: {
      const int blocks = (d + kInt8Block - 1) / kInt8Block;
      recurrent_rows_int8(w.recurrent_int8.data() + p * kPanelRows * d,
                          w.recurrent_scale.data() + p * kPanelRows * blocks, d, h, z);
      break;
    }
    default:
      recurrent_rows<kPanelRows / 8>(w.recurrent.data() + p * kPanelRows * d, d, h, z);
  }
}

// e^x of N vectors side by side (see tanh_ps for why side by side), double, degree 10 (truncation
// r^11 / 11! < 3e-13 relative: far below what parity asks, and 2 multiply-adds shorter than full double).
template <int N>
H2RAT_AVX2 inline void exp_pd(__m256d* x) {
  const __m256d magic = _mm256_set1_pd(6755399441055744.0);  // 1.5 * 2^52
  __m256d k[N], r[N];
#pragma GCC unroll 8
  for (int i = 0; i < N; ++i) {
    x[i] = _mm256_min_pd(_mm256_max_pd(x[i], _mm256_set1_pd(-708.0)), _mm256_set1_pd(708.0));
    k[i] = _mm256_fmadd_pd(x[i], _mm256_set1_pd(1.4426950408889634074), magic);
  }
#pragma GCC unroll 8
  for (int i = 0; i < N; ++i) {
    const __m256d n = _mm256_sub_pd(k[i], magic);
    r[i] = _mm256_fnmadd_pd(n, _mm256_set1_pd(6.93147180369123816490e-01), x[i]);
    r[i] = _mm256_fnmadd_pd(n, _mm256_set1_pd(1.90821492927058770002e-10), r[i]);
  }
#pragma GCC unroll 8
  for (int i = 0; i < N; ++i) {
    const __m256d r2 = _mm256_mul_pd(r[i], r[i]), r4 = _mm256_mul_pd(r2, r2);
    const __m256d p03 = _mm256_fmadd_pd(pair_pd(r[i], 1.0 / 2, 1.0 / 6), r2, pair_pd(r[i], 1.0, 1.0));
    const __m256d p47 = _mm256_fmadd_pd(pair_pd(r[i], 1.0 / 720, 1.0 / 5040), r2, pair_pd(r[i], 1.0 / 24, 1.0 / 120));
    const __m256d p810 = _mm256_fmadd_pd(_mm256_set1_pd(1.0 / 3628800), r2, pair_pd(r[i], 1.0 / 40320, 1.0 / 362880));
    const __m256d p = _mm256_fmadd_pd(_mm256_fmadd_pd(p810, r4, p47), r4, p03);
    const __m256i e = _mm256_slli_epi64(_mm256_add_epi64(_mm256_castpd_si256(k[i]), _mm256_set1_epi64x(1023)), 52);
    x[i] = _mm256_mul_pd(p, _mm256_castsi256_pd(e));
  }
}

// The element-wise half of one LSTM step for hidden units [0, d), from z = P column + W_hh h, all in
// double (see Weights). With e_x = e^-z_x (e_g = e^-2z_g, e_c = e^-2c):
//   i g = (1 - e_g) / ((1 + e_i)(1 + e_g)),  f c = c / (1 + e_f),  h = (1 - e_c) / ((1 + e_o)(1 + e_c)),
// i.e. sigmoid(z_i) tanh(z_g) etc. with 3 divisions per unit instead of 5 (a double division is the
// slowest instruction here). e^x is clamped at 708, so the products stay finite or become inf, whose
// quotients are the right limits (0).
H2RAT_AVX2 void lstm_cell(const double* z, int d, double* c, double* h, float* h_float) {
  const __m256d one = _mm256_set1_pd(1.0), minus_one = _mm256_set1_pd(-1.0), minus_two = _mm256_set1_pd(-2.0);
  int j = 0;
  for (; j + 8 <= d; j += 8) {
    __m256d e[8];  // e_i, e_f, e_g, e_o for units j..j+3, then for j+4..j+7
    for (int half = 0; half < 2; ++half) {
      const int u = j + 4 * half;
      e[4 * half + 0] = _mm256_mul_pd(minus_one, _mm256_loadu_pd(z + u));
      e[4 * half + 1] = _mm256_mul_pd(minus_one, _mm256_loadu_pd(z + d + u));
      e[4 * half + 2] = _mm256_mul_pd(minus_two, _mm256_loadu_pd(z + 2 * d + u));
      e[4 * half + 3] = _mm256_mul_pd(minus_one, _mm256_loadu_pd(z + 3 * d + u));
    }
    exp_pd<8>(e);
    __m256d cn[2], ec[2];
    for (int half = 0; half < 2; ++half) {
      const int u = j + 4 * half;
      const __m256d* eh = e + 4 * half;
      const __m256d ig = _mm256_div_pd(_mm256_sub_pd(one, eh[2]),
                                       _mm256_mul_pd(_mm256_add_pd(one, eh[0]), _mm256_add_pd(one, eh[2])));
      const __m256d fc = _mm256_div_pd(_mm256_loadu_pd(c + u), _mm256_add_pd(one, eh[1]));
      cn[half] = _mm256_add_pd(fc, ig);
      ec[half] = _mm256_mul_pd(minus_two, cn[half]);
    }
    exp_pd<2>(ec);
    for (int half = 0; half < 2; ++half) {
      const int u = j + 4 * half;
      const __m256d hn = _mm256_div_pd(_mm256_sub_pd(one, ec[half]),
                                       _mm256_mul_pd(_mm256_add_pd(one, e[4 * half + 3]), _mm256_add_pd(one, ec[half])));
      _mm256_storeu_pd(c + u, cn[half]);
      _mm256_storeu_pd(h + u, hn);
      _mm_storeu_ps(h_float + u, _mm256_cvtpd_ps(hn));
    }
  }
  auto sigmoid = [](double x) { return 1.0 / (1.0 + std::exp(-x)); };
  for (; j < d; ++j) {
    c[j] = sigmoid(z[d + j]) * c[j] + sigmoid(z[j]) * (2.0 * sigmoid(2.0 * z[2 * d + j]) - 1.0);
    h[j] = sigmoid(z[3 * d + j]) * (2.0 * sigmoid(2.0 * c[j]) - 1.0);
    h_float[j] = static_cast<float>(h[j]);
  }
}

// e^x of N vectors side by side, x clamped to [-87, 87] (2^n stays a normal float): tanh_ps's reduction and
// degree-7 polynomial, ~1 float ulp.
template <int N>
H2RAT_AVX2 inline void exp_ps_n(__m256* x) {
  const __m256 magic = _mm256_set1_ps(12582912.0f);  // 1.5 * 2^23
  __m256 k[N], r[N];
#pragma GCC unroll 8
  for (int i = 0; i < N; ++i) {
    x[i] = _mm256_min_ps(_mm256_max_ps(x[i], _mm256_set1_ps(-87.0f)), _mm256_set1_ps(87.0f));
    k[i] = _mm256_fmadd_ps(x[i], _mm256_set1_ps(1.44269504088896341f), magic);
  }
#pragma GCC unroll 8
  for (int i = 0; i < N; ++i) {
    const __m256 n = _mm256_sub_ps(k[i], magic);
    r[i] = _mm256_fnmadd_ps(n, _mm256_set1_ps(0.693359375f), x[i]);
    r[i] = _mm256_fnmadd_ps(n, _mm256_set1_ps(-2.12194440e-4f), r[i]);
  }
#pragma GCC unroll 8
  for (int i = 0; i < N; ++i) {
    const __m256 r2 = _mm256_mul_ps(r[i], r[i]);
    const __m256 lo = _mm256_fmadd_ps(pair_ps(r[i], 1.0f / 2, 1.0f / 6), r2, pair_ps(r[i], 1.0f, 1.0f));
    const __m256 hi = _mm256_fmadd_ps(pair_ps(r[i], 1.0f / 720, 1.0f / 5040), r2, pair_ps(r[i], 1.0f / 24, 1.0f / 120));
    const __m256 t = _mm256_fmadd_ps(hi, _mm256_mul_ps(r2, r2), lo);
    const __m256i e = _mm256_slli_epi32(_mm256_add_epi32(_mm256_castps_si256(k[i]), _mm256_set1_epi32(127)), 23);
    x[i] = _mm256_mul_ps(t, _mm256_castsi256_ps(e));
  }
}

H2RAT_AVX2 inline __m256 load_float(const double* p) {
  return _mm256_set_m128(_mm256_cvtpd_ps(_mm256_loadu_pd(p + 4)), _mm256_cvtpd_ps(_mm256_loadu_pd(p)));
}

H2RAT_AVX2 inline void store_double(double* p, __m256 v) {
  _mm256_storeu_pd(p, _mm256_cvtps_pd(_mm256_castps256_ps128(v)));
  _mm256_storeu_pd(p + 4, _mm256_cvtps_pd(_mm256_extractf128_ps(v, 1)));
}

// The element-wise step in float for a compact W_hh (kernels_avx512.cpp's lstm_cell_float, 8 units per vector):
// the weights' rounding (2^-12 relative and more) is far above float's, so the gates need not be double, and in
// float a vector holds twice the units. G vectors of units side by side (see tanh_ps). Clamped
// at +-87, a product of two e^x may overflow to inf, whose quotient is the right limit (0); no NaN arises.
template <int G>
H2RAT_AVX2 inline void cell_float_block(const double* z, int d, int j, double* c, double* h, float* h_float) {
  const __m256 one = _mm256_set1_ps(1.0f), minus_one = _mm256_set1_ps(-1.0f), minus_two = _mm256_set1_ps(-2.0f);
  __m256 e[4 * G], ec[G];
#pragma GCC unroll 4
  for (int g = 0; g < G; ++g) {
    const int u = j + 8 * g;
    e[4 * g + 0] = _mm256_mul_ps(minus_one, load_float(z + u));
    e[4 * g + 1] = _mm256_mul_ps(minus_one, load_float(z + d + u));
    e[4 * g + 2] = _mm256_mul_ps(minus_two, load_float(z + 2 * d + u));
    e[4 * g + 3] = _mm256_mul_ps(minus_one, load_float(z + 3 * d + u));
  }
  exp_ps_n<4 * G>(e);
  __m256 cn[G];
#pragma GCC unroll 4
  for (int g = 0; g < G; ++g) {
    const __m256* eg = e + 4 * g;
    const __m256 ig = _mm256_div_ps(_mm256_sub_ps(one, eg[2]), _mm256_mul_ps(_mm256_add_ps(one, eg[0]), _mm256_add_ps(one, eg[2])));
    cn[g] = _mm256_add_ps(_mm256_div_ps(load_float(c + j + 8 * g), _mm256_add_ps(one, eg[1])), ig);
    ec[g] = _mm256_mul_ps(minus_two, cn[g]);
  }
  exp_ps_n<G>(ec);
#pragma GCC unroll 4
  for (int g = 0; g < G; ++g) {
    const int u = j + 8 * g;
    const __m256 hn = _mm256_div_ps(_mm256_sub_ps(one, ec[g]),
                                    _mm256_mul_ps(_mm256_add_ps(one, e[4 * g + 3]), _mm256_add_ps(one, ec[g])));
    store_double(c + u, cn[g]);
    store_double(h + u, hn);
    _mm256_storeu_ps(h_float + u, hn);
  }
}

H2RAT_AVX2 void lstm_cell_float(const double* z, int d, double* c, double* h, float* h_float) {
  int j = 0;
  for (; j + 16 <= d; j += 16) cell_float_block<2>(z, d, j, c, h, h_float);
  for (; j + 8 <= d; j += 8) cell_float_block<1>(z, d, j, c, h, h_float);
  auto sigmoid = [](float x) { return 1.0f / (1.0f + std::exp(-x)); };
  for (; j < d; ++j) {
    const float cj = sigmoid(static_cast<float>(z[d + j])) * static_cast<float>(c[j]) +
                     sigmoid(static_cast<float>(z[j])) * std::tanh(static_cast<float>(z[2 * d + j]));
    const float hj = sigmoid(static_cast<float>(z[3 * d + j])) * std::tanh(cj);
    c[j] = cj;
    h[j] = hj;
    h_float[j] = hj;
  }
}

}  // namespace

H2RAT_AVX2 void gemv(const float* A, int rows, int cols, int lda, const float* x, float* y,
                     bool accumulate) noexcept {
  int r = 0;
  for (; r + 64 <= rows; r += 64) gemv_rows<8>(A + r, cols, lda, x, y + r, accumulate);
  for (; r + 8 <= rows; r += 8) gemv_rows<1>(A + r, cols, lda, x, y + r, accumulate);
  for (; r < rows; ++r) {
    float sum = accumulate ? y[r] : 0.f;
    for (int c = 0; c < cols; ++c) sum += A[static_cast<std::ptrdiff_t>(c) * lda + r] * x[c];
    y[r] = sum;
  }
}

namespace {

template <int N>
H2RAT_AVX2 inline void gemv_fp16_rows(const std::uint16_t* A, int cols, std::ptrdiff_t lda, const float* x, float* y,
                                      bool accumulate) {
  __m256 acc[N];
#pragma GCC unroll 8
  for (int i = 0; i < N; ++i) acc[i] = accumulate ? _mm256_loadu_ps(y + 8 * i) : _mm256_setzero_ps();
  for (int c = 0; c < cols; ++c) {
    const __m256 xc = _mm256_broadcast_ss(x + c);
    const __m128i* a = reinterpret_cast<const __m128i*>(A + c * lda);
#pragma GCC unroll 8
    for (int i = 0; i < N; ++i) acc[i] = _mm256_fmadd_ps(_mm256_cvtph_ps(_mm_loadu_si128(a + i)), xc, acc[i]);
  }
#pragma GCC unroll 8
  for (int i = 0; i < N; ++i) _mm256_storeu_ps(y + 8 * i, acc[i]);
}

}  // namespace

H2RAT_AVX2 void gemv_fp16(const std::uint16_t* A, int rows, int cols, int lda, const float* x, float* y,
                          bool accumulate) noexcept {
  int r = 0;
  for (; r + 64 <= rows; r += 64) gemv_fp16_rows<8>(A + r, cols, lda, x, y + r, accumulate);
  for (; r + 8 <= rows; r += 8) gemv_fp16_rows<1>(A + r, cols, lda, x, y + r, accumulate);
  for (; r < rows; ++r) {
    float sum = accumulate ? y[r] : 0.f;
    for (int c = 0; c < cols; ++c) sum += _cvtsh_ss(A[static_cast<std::ptrdiff_t>(c) * lda + r]) * x[c];
    y[r] = sum;
  }
}

H2RAT_AVX2 void softmax(float* values, int n) noexcept {
  __m256 top8 = _mm256_set1_ps(values[0]);
  int i = 0;
  for (; i + 8 <= n; i += 8) top8 = _mm256_max_ps(top8, _mm256_loadu_ps(values + i));
  alignas(32) float lanes[8];
  _mm256_store_ps(lanes, top8);
  float top = lanes[0];
  for (int l = 1; l < 8; ++l) top = top > lanes[l] ? top : lanes[l];
  for (; i < n; ++i) top = top > values[i] ? top : values[i];
  const __m256 shift = _mm256_set1_ps(top);
  __m256 sum8 = _mm256_setzero_ps();
  for (i = 0; i + 8 <= n; i += 8) {
    __m256 e[1] = {_mm256_sub_ps(_mm256_loadu_ps(values + i), shift)};
    exp_ps_n<1>(e);
    _mm256_storeu_ps(values + i, e[0]);
    sum8 = _mm256_add_ps(sum8, e[0]);
  }
  double sum = horizontal_sum(sum8);
  for (; i < n; ++i) {
    values[i] = std::exp(values[i] - top);
    sum += values[i];
  }
  const __m256 scale = _mm256_set1_ps(static_cast<float>(1.0 / sum));
  for (i = 0; i + 8 <= n; i += 8) _mm256_storeu_ps(values + i, _mm256_mul_ps(_mm256_loadu_ps(values + i), scale));
  for (; i < n; ++i) values[i] *= static_cast<float>(1.0 / sum);
}

H2RAT_AVX2 void lstm(const Weights& w, const std::int32_t* ids, int count, Scratch& s) noexcept {
  const int d = w.dims.hidden_dim, G = 4 * d;
  const int panels = w.gate_rows / kPanelRows;
  double* h = s.h.data();
  double* c = s.c.data();
  double* z = s.gates.data();  // [gate_rows]: the padding rows get only W_hh's zero rows
  float* h_float = s.h_float.data();
  int t = 0;
  bool have_recurrent = false;  // z holds W_hh h_1 from the first-word table
  if (w.first_word.size() > 0) {
    const double* first = w.first_word.data() + static_cast<std::ptrdiff_t>(ids[0]) * 6 * d;
    int j = 0;
    for (; j + 4 <= d; j += 4) {
      const __m256d hj = _mm256_loadu_pd(first + j);
      _mm256_storeu_pd(h + j, hj);
      _mm256_storeu_pd(c + j, _mm256_loadu_pd(first + d + j));
      _mm_storeu_ps(h_float + j, _mm256_cvtpd_ps(hj));
    }
    for (; j < d; ++j) {
      h[j] = first[j];
      c[j] = first[d + j];
      h_float[j] = static_cast<float>(h[j]);
    }
    if (count > 1) {
      int r = 0;
      for (; r + 4 <= G; r += 4) _mm256_storeu_pd(z + r, _mm256_loadu_pd(first + 2 * d + r));
      for (; r < G; ++r) z[r] = first[2 * d + r];
      have_recurrent = true;
    }
    t = 1;
  } else {
    for (int j = 0; j < d; ++j) c[j] = 0.0;
  }
  for (; t < count; ++t) {
    const double* p = w.input_table.data() + static_cast<std::ptrdiff_t>(ids[t]) * G;
    // Explicit vectors: these loops are not vectorised at -O2 (z and p could alias).
    int r = 0;
    if (have_recurrent) {
      for (; r + 4 <= G; r += 4) _mm256_storeu_pd(z + r, _mm256_add_pd(_mm256_loadu_pd(z + r), _mm256_loadu_pd(p + r)));
      for (; r < G; ++r) z[r] += p[r];
      have_recurrent = false;
    } else {
      for (; r + 4 <= G; r += 4) _mm256_storeu_pd(z + r, _mm256_loadu_pd(p + r));
      for (; r < G; ++r) z[r] = p[r];
    }
    if (t > 1 || (t == 1 && w.first_word.size() == 0)) {
      // The next word's column of the input table (8 d doubles, from anywhere in a table of several MiB) is
      // fetched while this word's product runs: one cache line per panel and column block.
      const char* next = t + 1 < count ? reinterpret_cast<const char*>(w.input_table.data() +
                                                                      static_cast<std::ptrdiff_t>(ids[t + 1]) * G)
                                       : nullptr;
      const int lines = G * 8 / 64;
      // W_hh h, panel by panel, in alternating directions: W_hh (1 MiB at d = 256) is larger than a core's
      // L2, so a pass in one direction evicts its own beginning; the way back starts on the panels still in
      // L2 from the pass before.
      for (int q = 0; q < panels; ++q) {
        const int panel = (t & 1) ? q : panels - 1 - q;
        if (next)
          for (int l = q * lines / panels; l < (q + 1) * lines / panels; ++l) _mm_prefetch(next + 64 * l, _MM_HINT_T0);
        recurrent_panel(w, panel, h_float, z + panel * kPanelRows);
      }
    }
    if (w.precision == Recurrent::fp32)
      lstm_cell(z, d, c, h, h_float);
    else
      lstm_cell_float(z, d, c, h, h_float);
  }
  for (int j = 0; j < d; ++j) s.u[j] = h_float[j];
}

H2RAT_AVX2 void attention_scores(const float* projected, int k, const float* q, const float* score, float bias,
                                 float* scores) noexcept {
  constexpr int kWide = 4;  // vectors per step, see tanh_ps
  for (int region = 0; region < kNumRegions; ++region) {
    const float* col = projected + static_cast<std::ptrdiff_t>(region) * k;
    __m256 acc[kWide];
    for (int v = 0; v < kWide; ++v) acc[v] = _mm256_setzero_ps();
    int i = 0;
    for (; i + 8 * kWide <= k; i += 8 * kWide) {
      __m256 x[kWide];
#pragma GCC unroll 8
      for (int v = 0; v < kWide; ++v) x[v] = _mm256_add_ps(_mm256_loadu_ps(col + i + 8 * v), _mm256_loadu_ps(q + i + 8 * v));
      tanh_ps<kWide>(x);
#pragma GCC unroll 8
      for (int v = 0; v < kWide; ++v) acc[v] = _mm256_fmadd_ps(_mm256_loadu_ps(score + i + 8 * v), x[v], acc[v]);
    }
    for (; i + 8 <= k; i += 8) {
      __m256 x[1] = {_mm256_add_ps(_mm256_loadu_ps(col + i), _mm256_loadu_ps(q + i))};
      tanh_ps<1>(x);
      acc[0] = _mm256_fmadd_ps(_mm256_loadu_ps(score + i), x[0], acc[0]);
    }
    float sum = horizontal_sum(_mm256_add_ps(_mm256_add_ps(acc[0], acc[1]), _mm256_add_ps(acc[2], acc[3])));
    for (; i < k; ++i) sum += score[i] * std::tanh(col[i] + q[i]);
    scores[region] = sum + bias;
  }
}

H2RAT_AVX2 bool attention_scores_exp(const float* projected_exp, int k, const float* q, const float* score,
                                     float bias, float* exp_q, float* scores) noexcept {
  for (int i = 0; i < k; ++i) {
    if (!(std::fabs(q[i]) <= kExpFormLimit)) return false;
    exp_q[i] = std::exp(2.f * q[i]);
  }
  // tanh = (X - 1) / (1 + X) with 1 / (1 + X) by the reciprocal estimate and one Newton step (X + 1 lies in
  // [1, e^86], inside the estimate's normal range). The absolute error stays about 1e-7: X carries ~3 float
  // roundings (2e-7 relative), which move (X - 1) / (X + 1) by at most half that.
  constexpr int kWide = 4;
  const __m256 one = _mm256_set1_ps(1.0f), two = _mm256_set1_ps(2.0f);
  for (int region = 0; region < kNumRegions; ++region) {
    const float* col = projected_exp + static_cast<std::ptrdiff_t>(region) * k;
    __m256 acc[kWide];
    for (int v = 0; v < kWide; ++v) acc[v] = _mm256_setzero_ps();
    int i = 0;
    for (; i + 8 * kWide <= k; i += 8 * kWide) {
#pragma GCC unroll 8
      for (int v = 0; v < kWide; ++v) {
        const __m256 x = _mm256_mul_ps(_mm256_loadu_ps(col + i + 8 * v), _mm256_loadu_ps(exp_q + i + 8 * v));
        const __m256 den = _mm256_add_ps(x, one);
        __m256 inv = _mm256_rcp_ps(den);
        inv = _mm256_mul_ps(inv, _mm256_fnmadd_ps(den, inv, two));
        acc[v] = _mm256_fmadd_ps(_mm256_loadu_ps(score + i + 8 * v), _mm256_mul_ps(_mm256_sub_ps(x, one), inv), acc[v]);
      }
    }
    for (; i + 8 <= k; i += 8) {
      const __m256 x = _mm256_mul_ps(_mm256_loadu_ps(col + i), _mm256_loadu_ps(exp_q + i));
      const __m256 den = _mm256_add_ps(x, one);
      __m256 inv = _mm256_rcp_ps(den);
      inv = _mm256_mul_ps(inv, _mm256_fnmadd_ps(den, inv, two));
      acc[0] = _mm256_fmadd_ps(_mm256_loadu_ps(score + i), _mm256_mul_ps(_mm256_sub_ps(x, one), inv), acc[0]);
    }
    float sum = horizontal_sum(_mm256_add_ps(_mm256_add_ps(acc[0], acc[1]), _mm256_add_ps(acc[2], acc[3])));
    for (; i < k; ++i) {
      const float x = col[i] * exp_q[i];
      sum += score[i] * ((x - 1.f) / (x + 1.f));
    }
    scores[region] = sum + bias;
  }
  return true;
}

namespace {

// e^y for |y| <= 2 kExpFormLimit (so 2^n stays a normal float), as in tanh_ps: Cody-Waite reduction, degree 7.
H2RAT_AVX2 inline __m256 exp_ps(__m256 y) {
  const __m256 magic = _mm256_set1_ps(12582912.0f);  // 1.5 * 2^23
  const __m256 k = _mm256_fmadd_ps(y, _mm256_set1_ps(1.44269504088896341f), magic);
  const __m256 n = _mm256_sub_ps(k, magic);
  __m256 r = _mm256_fnmadd_ps(n, _mm256_set1_ps(0.693359375f), y);
  r = _mm256_fnmadd_ps(n, _mm256_set1_ps(-2.12194440e-4f), r);
  const __m256 r2 = _mm256_mul_ps(r, r);
  const __m256 lo = _mm256_fmadd_ps(pair_ps(r, 1.0f / 2, 1.0f / 6), r2, pair_ps(r, 1.0f, 1.0f));
  const __m256 hi = _mm256_fmadd_ps(pair_ps(r, 1.0f / 720, 1.0f / 5040), r2, pair_ps(r, 1.0f / 24, 1.0f / 120));
  const __m256 t = _mm256_fmadd_ps(hi, _mm256_mul_ps(r2, r2), lo);
  const __m256i e = _mm256_slli_epi32(_mm256_add_epi32(_mm256_castps_si256(k), _mm256_set1_epi32(127)), 23);
  return _mm256_mul_ps(t, _mm256_castsi256_ps(e));
}

// dots for R score rows and the 8 regions from j, with h = (X - 1) / (X + 1) = 1 - 2 / (X + 1): the block
// accumulates sum_i r_oi / (X_i + 1) and its dots are row_sum_o - 2 acc_o (the row sums passed in), so an h costs
// a multiply-add, the reciprocal estimate and its Newton step. The 1 / (X + 1) of kAhead features are computed
// into a buffer before their products: computed in the product loop, each one's chain of dependent steps held
// its R multiply-adds back (the loop ran at about twice its multiply-add bound); apart, the first loop's iterations are
// independent and the second is bound by its R multiply-adds alone.
template <int R>
H2RAT_AVX2 inline void dots_block(const float* pe_t, int k, const float* exp_q, const float* rows,
                                  const float* row_sums, int j, float* dots) {
  constexpr int kAhead = 32, kAheadLines = 16;
  const __m256 one = _mm256_set1_ps(1.0f), two = _mm256_set1_ps(2.0f);
  alignas(32) float inverse[kAhead * 8];
  __m256 acc[R];
#pragma GCC unroll 16
  for (int o = 0; o < R; ++o) acc[o] = _mm256_setzero_ps();
  for (int i0 = 0; i0 < k; i0 += kAhead) {
    const int n = k - i0 < kAhead ? k - i0 : kAhead;
    for (int i = 0; i < n; ++i) {
      // The frame's e^(2 W_I V) is read down a column of 8 regions, one line per feature 832 bytes apart, and
      // is out of L2 once the LSTM has streamed W_hh: fetched kAheadLines features ahead.
      _mm_prefetch(reinterpret_cast<const char*>(pe_t + static_cast<std::ptrdiff_t>(i0 + i + kAheadLines) * kRegionStride + j),
                   _MM_HINT_T0);
      const __m256 den = _mm256_fmadd_ps(_mm256_loadu_ps(pe_t + static_cast<std::ptrdiff_t>(i0 + i) * kRegionStride + j),
                                         _mm256_broadcast_ss(exp_q + i0 + i), one);
      const __m256 inv = _mm256_rcp_ps(den);
      _mm256_store_ps(inverse + 8 * i, _mm256_mul_ps(inv, _mm256_fnmadd_ps(den, inv, two)));
    }
    const float* r = rows + i0;
    for (int i = 0; i < n; ++i) {
      const __m256 inv = _mm256_load_ps(inverse + 8 * i);
#pragma GCC unroll 16
      for (int o = 0; o < R; ++o)
        acc[o] = _mm256_fmadd_ps(_mm256_broadcast_ss(r + static_cast<std::ptrdiff_t>(o) * k + i), inv, acc[o]);
    }
  }
  const __m256 minus_two = _mm256_set1_ps(-2.0f);
#pragma GCC unroll 16
  for (int o = 0; o < R; ++o)
    _mm256_storeu_ps(dots + static_cast<std::ptrdiff_t>(o) * kRegionStride + j,
                     _mm256_fmadd_ps(acc[o], minus_two, _mm256_set1_ps(row_sums[o])));
}

// Every region in blocks of 8: up to 200, the last block's 4 padding regions included (never read).
template <int R>
H2RAT_AVX2 void dots_rows(const float* pe_t, int k, const float* exp_q, const float* rows, float* dots) {
  float row_sums[R];
  for (int o = 0; o < R; ++o) {
    const float* r = rows + static_cast<std::ptrdiff_t>(o) * k;
    __m256 sum8 = _mm256_setzero_ps();
    int i = 0;
    for (; i + 8 <= k; i += 8) sum8 = _mm256_add_ps(sum8, _mm256_loadu_ps(r + i));
    float sum = horizontal_sum(sum8);
    for (; i < k; ++i) sum += r[i];
    row_sums[o] = sum;
  }
  for (int j = 0; j < kNumRegions; j += 8) dots_block<R>(pe_t, k, exp_q, rows, row_sums, j, dots);
}

}  // namespace

H2RAT_AVX2 bool exp_twice(const float* q, int n, float* out) noexcept {
  for (int i = 0; i < n; ++i)
    if (!(std::fabs(q[i]) <= kExpFormLimit)) return false;
  int i = 0;
  for (; i + 8 <= n; i += 8) _mm256_storeu_ps(out + i, exp_ps(_mm256_add_ps(_mm256_loadu_ps(q + i), _mm256_loadu_ps(q + i))));
  for (; i < n; ++i) out[i] = std::exp(2.f * q[i]);
  return true;
}

H2RAT_AVX2 void attention_dots_exp(const float* pe_t, int k, const float* exp_q, const float* rows, int count,
                                   float* dots) noexcept {
  // At most 10 accumulators, with h, x and the constants in the 16 ymm registers.
  constexpr int kChunk = 10;
  for (int o0 = 0; o0 < count; o0 += kChunk) {
    const float* r = rows + static_cast<std::ptrdiff_t>(o0) * k;
    float* out = dots + static_cast<std::ptrdiff_t>(o0) * kRegionStride;
    switch (count - o0 < kChunk ? count - o0 : kChunk) {
      case 1: dots_rows<1>(pe_t, k, exp_q, r, out); break;
      case 2: dots_rows<2>(pe_t, k, exp_q, r, out); break;
      case 3: dots_rows<3>(pe_t, k, exp_q, r, out); break;
      case 4: dots_rows<4>(pe_t, k, exp_q, r, out); break;
      case 5: dots_rows<5>(pe_t, k, exp_q, r, out); break;
      case 6: dots_rows<6>(pe_t, k, exp_q, r, out); break;
      case 7: dots_rows<7>(pe_t, k, exp_q, r, out); break;
      case 8: dots_rows<8>(pe_t, k, exp_q, r, out); break;
      case 9: dots_rows<9>(pe_t, k, exp_q, r, out); break;
      default: dots_rows<10>(pe_t, k, exp_q, r, out); break;
    }
  }
}

H2RAT_AVX2 void window_sums(const float* dots, int kernel, float* scores) noexcept {
  static_assert(kGridSize > 8 && kGridSize <= 16, "a grid row is two vectors");
  const int pad = kernel / 2, centre = kernel * kernel / 2;
  const __m256 lane_lo = _mm256_setr_ps(0, 1, 2, 3, 4, 5, 6, 7), lane_hi = _mm256_setr_ps(8, 9, 10, 11, 12, 13, 14, 15);
  for (int row = 0; row < kGridSize; ++row) {
    __m256 lo = _mm256_setzero_ps(), hi = _mm256_setzero_ps();
    for (int dy = 0; dy < kernel; ++dy) {
      const int r = row + dy - pad;
      if (r < 0 || r >= kGridSize) continue;
      for (int dx = 0; dx < kernel; ++dx) {
        const int o = dy * kernel + dx, shift = dx - pad;
        if (o == centre) continue;
        // Columns col with col + shift inside the grid; the loads below stay inside the dots matrix (each column
        // has kRegionStride - kNumRegions >= 2 floats of padding and another column before it), and the lanes
        // outside the grid add zero.
        const __m256 first = _mm256_set1_ps(static_cast<float>(shift < 0 ? -shift : 0));
        const __m256 last = _mm256_set1_ps(static_cast<float>(kGridSize - (shift > 0 ? shift : 0)));
        const float* src = dots + static_cast<std::ptrdiff_t>(o < centre ? o + 1 : o) * kRegionStride + r * kGridSize + shift;
        const __m256 mask_lo = _mm256_and_ps(_mm256_cmp_ps(lane_lo, first, _CMP_GE_OQ), _mm256_cmp_ps(lane_lo, last, _CMP_LT_OQ));
        const __m256 mask_hi = _mm256_and_ps(_mm256_cmp_ps(lane_hi, first, _CMP_GE_OQ), _mm256_cmp_ps(lane_hi, last, _CMP_LT_OQ));
        lo = _mm256_add_ps(lo, _mm256_and_ps(_mm256_loadu_ps(src), mask_lo));
        hi = _mm256_add_ps(hi, _mm256_and_ps(_mm256_loadu_ps(src + 8), mask_hi));
      }
    }
    float* out = scores + row * kGridSize;
    _mm256_storeu_ps(out, _mm256_add_ps(_mm256_loadu_ps(out), lo));
    alignas(32) float rest[8];
    _mm256_store_ps(rest, hi);
    for (int col = 8; col < kGridSize; ++col) out[col] += rest[col - 8];
  }
}

#else  // not x86: the generic kernel is the only one (cpu_kernel() never picks these)

bool cpu_has_avx2_fma() noexcept { return false; }
void lstm(const Weights&, const std::int32_t*, int, Scratch&) noexcept {}
void gemv(const float*, int, int, int, const float*, float*, bool) noexcept {}
void attention_scores(const float*, int, const float*, const float*, float, float*) noexcept {}
bool attention_scores_exp(const float*, int, const float*, const float*, float, float*, float*) noexcept { return false; }
bool exp_twice(const float*, int, float*) noexcept { return false; }
void gemv_fp16(const std::uint16_t*, int, int, int, const float*, float*, bool) noexcept {}
void softmax(float*, int) noexcept {}
void window_sums(const float*, int, float*) noexcept {}
void attention_dots_exp(const float*, int, const float*, const float*, int, float*) noexcept {}

#endif

}  // namespace h2rat::nn::avx2
