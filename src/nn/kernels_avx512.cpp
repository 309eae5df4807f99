// AVX-512 kernels of the reminder path (F + BW + VL + DQ, with FMA and F16C): the recurrent products of every
// precision, the LSTM's element-wise step in double, and the context attention's dot products. Same structure
// and order of operations as kernels_avx2.cpp (see there and kernels.h), twice the width; where a 64-row panel is
// only 4 zmm accumulators, alternate columns go to a second set so that the fused multiply-adds are not bound by
// their latency.
#include <cmath>
#include <cstddef>

#include "nn/kernels.h"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
// GCC 12 warns, wrongly, that the _mm512_undefined_* value inside its own intrinsics "may be used uninitialized".
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#define H2RAT_HAVE_X86 1
#define H2RAT_AVX512 __attribute__((target("avx512f,avx512bw,avx512vl,avx512dq,avx2,fma,f16c")))
#else
#define H2RAT_HAVE_X86 0
#endif

namespace h2rat::nn::avx512 {

#if H2RAT_HAVE_X86

bool cpu_has_avx512() noexcept {
  __builtin_cpu_init();
  // __builtin_cpu_supports also checks that the OS saves the zmm state (XCR0).
  return avx2::cpu_has_avx2_fma() && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
         __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512dq");
}

namespace {

constexpr int kVectors = kPanelRows / 16;  // zmm per panel column
constexpr int kBlock = 16;                 // fp32: columns per float sum (8 per accumulator set, as AVX2's 8)
constexpr int kCompactBlock = 64;          // compact panels: columns per float sum (AVX2 sums 256; see there)

// z[0, 64) += a + b, widened to double.
H2RAT_AVX512 inline void add_to_double(const __m512* a, const __m512* b, double* z) {
#pragma GCC unroll 4
  for (int i = 0; i < kVectors; ++i) {
    const __m512 sum = _mm512_add_ps(a[i], b[i]);
    double* zi = z + 16 * i;
    _mm512_storeu_pd(zi, _mm512_add_pd(_mm512_loadu_pd(zi), _mm512_cvtps_pd(_mm512_castps512_ps256(sum))));
    _mm512_storeu_pd(zi + 8, _mm512_add_pd(_mm512_loadu_pd(zi + 8),
                                           _mm512_cvtps_pd(_mm512_extractf32x8_ps(sum, 1))));
  }
}

H2RAT_AVX512 inline void zero(__m512* a) {
#pragma GCC unroll 4
  for (int i = 0; i < kVectors; ++i) a[i] = _mm512_setzero_ps();
}

H2RAT_AVX512 inline void rows_fp32(const float* A, int cols, const float* x, double* z) {
  for (int c0 = 0; c0 < cols; c0 += kBlock) {
    const int c1 = c0 + kBlock < cols ? c0 + kBlock : cols;
    __m512 even[kVectors], odd[kVectors];
    zero(even);
    zero(odd);
    int c = c0;
    for (; c + 2 <= c1; c += 2) {
      const __m512 x0 = _mm512_set1_ps(x[c]), x1 = _mm512_set1_ps(x[c + 1]);
      const float* a = A + static_cast<std::ptrdiff_t>(c) * kPanelRows;
#pragma GCC unroll 4
      for (int i = 0; i < kVectors; ++i) {
        even[i] = _mm512_fmadd_ps(_mm512_load_ps(a + 16 * i), x0, even[i]);
        odd[i] = _mm512_fmadd_ps(_mm512_load_ps(a + kPanelRows + 16 * i), x1, odd[i]);
      }
    }
    if (c < c1) {
      const __m512 x0 = _mm512_set1_ps(x[c]);
      const float* a = A + static_cast<std::ptrdiff_t>(c) * kPanelRows;
#pragma GCC unroll 4
      for (int i = 0; i < kVectors; ++i) even[i] = _mm512_fmadd_ps(_mm512_load_ps(a + 16 * i), x0, even[i]);
    }
    add_to_double(even, odd, z);
  }
}

H2RAT_AVX512 inline void rows_fp16(const std::uint16_t* A, int cols, const float* x, double* z) {
  for (int c0 = 0; c0 < cols; c0 += kCompactBlock) {
    const int c1 = c0 + kCompactBlock < cols ? c0 + kCompactBlock : cols;
    __m512 even[kVectors], odd[kVectors];
    zero(even);
    zero(odd);
    int c = c0;
    for (; c + 2 <= c1; c += 2) {
      const __m512 x0 = _mm512_set1_ps(x[c]), x1 = _mm512_set1_ps(x[c + 1]);
      const __m256i* a = reinterpret_cast<const __m256i*>(A + static_cast<std::ptrdiff_t>(c) * kPanelRows);
#pragma GCC unroll 4
      for (int i = 0; i < kVectors; ++i) {
        even[i] = _mm512_fmadd_ps(_mm512_cvtph_ps(_mm256_load_si256(a + i)), x0, even[i]);
        odd[i] = _mm512_fmadd_ps(_mm512_cvtph_ps(_mm256_load_si256(a + kVectors + i)), x1, odd[i]);
      }
    }
    if (c < c1) {
      const __m512 x0 = _mm512_set1_ps(x[c]);
      const __m256i* a = reinterpret_cast<const __m256i*>(A + static_cast<std::ptrdiff_t>(c) * kPanelRows);
#pragma GCC unroll 4
      for (int i = 0; i < kVectors; ++i) even[i] = _mm512_fmadd_ps(_mm512_cvtph_ps(_mm256_load_si256(a + i)), x0, even[i]);
    }
    add_to_double(even, odd, z);
  }
}

// bf16 column pairs: the low halves (even columns) and the high halves (odd columns) go to their own sets.
H2RAT_AVX512 inline void rows_bf16(const std::uint32_t* A, int pairs, const float* x, double* z) {
  const __m512i high = _mm512_set1_epi32(static_cast<int>(0xffff0000u));
  for (int m0 = 0; m0 < pairs; m0 += kCompactBlock / 2) {
    const int m1 = m0 + kCompactBlock / 2 < pairs ? m0 + kCompactBlock / 2 : pairs;
    __m512 even[kVectors], odd[kVectors];
    zero(even);
    zero(odd);
    for (int m = m0; m < m1; ++m) {
      const __m512 x0 = _mm512_set1_ps(x[2 * m]), x1 = _mm512_set1_ps(x[2 * m + 1]);
      const __m512i* a = reinterpret_cast<const __m512i*>(A + static_cast<std::ptrdiff_t>(m) * kPanelRows);
#pragma GCC unroll 4
      for (int i = 0; i < kVectors; ++i) {
        const __m512i v = _mm512_load_si512(a + i);
        even[i] = _mm512_fmadd_ps(_mm512_castsi512_ps(_mm512_slli_epi32(v, 16)), x0, even[i]);
        odd[i] = _mm512_fmadd_ps(_mm512_castsi512_ps(_mm512_and_si512(v, high)), x1, odd[i]);
      }
    }
    add_to_double(even, odd, z);
  }
}

// 16 int8 weights as floats.
H2RAT_AVX512 inline __m512 widen(const std::int8_t* a) {
  return _mm512_cvtepi32_ps(_mm512_cvtepi8_epi32(_mm_load_si128(reinterpret_cast<const __m128i*>(a))));
}

H2RAT_AVX512 inline void rows_int8(const std::int8_t* A, const float* scales, int cols, const float* x, double* z) {
  for (int c0 = 0, b = 0; c0 < cols; c0 += kInt8Block, ++b) {
    const int c1 = c0 + kInt8Block < cols ? c0 + kInt8Block : cols;
    __m512 even[kVectors], odd[kVectors];
    zero(even);
    zero(odd);
    int c = c0;
    for (; c + 2 <= c1; c += 2) {
      const __m512 x0 = _mm512_set1_ps(x[c]), x1 = _mm512_set1_ps(x[c + 1]);
      const std::int8_t* a = A + static_cast<std::ptrdiff_t>(c) * kPanelRows;
#pragma GCC unroll 4
      for (int i = 0; i < kVectors; ++i) {
        even[i] = _mm512_fmadd_ps(widen(a + 16 * i), x0, even[i]);
        odd[i] = _mm512_fmadd_ps(widen(a + kPanelRows + 16 * i), x1, odd[i]);
      }
    }
    if (c < c1) {
      const __m512 x0 = _mm512_set1_ps(x[c]);
      const std::int8_t* a = A + static_cast<std::ptrdiff_t>(c) * kPanelRows;
#pragma GCC unroll 4
      for (int i = 0; i < kVectors; ++i) even[i] = _mm512_fmadd_ps(widen(a + 16 * i), x0, even[i]);
    }
    const float* s = scales + static_cast<std::ptrdiff_t>(b) * kPanelRows;
#pragma GCC unroll 4
    for (int i = 0; i < kVectors; ++i) {
      even[i] = _mm512_mul_ps(_mm512_add_ps(even[i], odd[i]), _mm512_load_ps(s + 16 * i));
      odd[i] = _mm512_setzero_ps();
    }
    add_to_double(even, odd, z);
  }
}

H2RAT_AVX512 inline void recurrent_panel(const Weights& w, int panel, const float* h, double* z) {
  const int d = w.dims.hidden_dim;
  const std::ptrdiff_t p = panel;
  switch (w.precision) {
    case Recurrent::fp16:
      rows_fp16(w.recurrent_fp16.data() + p * kPanelRows * d, d, h, z);
      break;
    case Recurrent::bf16: {
      const int pairs = (d + 1) / 2;
      rows_bf16(w.recurrent_bf16.data() + p * kPanelRows * pairs, pairs, h, z);
      break;
    }
    case Recurrent::int8: {
      const int blocks = (d + kInt8Block - 1) / kInt8Block;
      rows_int8(w.recurrent_int8.data() + p * kPanelRows * d, w.recurrent_scale.data() + p * kPanelRows * blocks, d,
                h, z);
      break;
    }
    default:
      rows_fp32(w.recurrent.data() + p * kPanelRows * d, d, h, z);
  }
}

// e^x of N vectors of 8 doubles side by side: kernels_avx2.cpp's exp_pd, 8 wide.
H2RAT_AVX512 inline __m512d pair_pd(__m512d r, double c0, double c1) {
  return _mm512_fmadd_pd(_mm512_set1_pd(c1), r, _mm512_set1_pd(c0));
}

template <int N>
H2RAT_AVX512 inline void exp_pd(__m512d* x) {
  const __m512d magic = _mm512_set1_pd(6755399441055744.0);  // 1.5 * 2^52
  __m512d k[N], r[N];
#pragma GCC unroll 8
  for (int i = 0; i < N; ++i) {
    x[i] = _mm512_min_pd(_mm512_max_pd(x[i], _mm512_set1_pd(-708.0)), _mm512_set1_pd(708.0));
    k[i] = _mm512_fmadd_pd(x[i], _mm512_set1_pd(1.4426950408889634074), magic);
  }
#pragma GCC unroll 8
  for (int i = 0; i < N; ++i) {
    const __m512d n = _mm512_sub_pd(k[i], magic);
    r[i] = _mm512_fnmadd_pd(n, _mm512_set1_pd(6.93147180369123816490e-01), x[i]);
    r[i] = _mm512_fnmadd_pd(n, _mm512_set1_pd(1.90821492927058770002e-10), r[i]);
  }
#pragma GCC unroll 8
  for (int i = 0; i < N; ++i) {
    const __m512d r2 = _mm512_mul_pd(r[i], r[i]), r4 = _mm512_mul_pd(r2, r2);
    const __m512d p03 = _mm512_fmadd_pd(pair_pd(r[i], 1.0 / 2, 1.0 / 6), r2, pair_pd(r[i], 1.0, 1.0));
    const __m512d p47 = _mm512_fmadd_pd(pair_pd(r[i], 1.0 / 720, 1.0 / 5040), r2, pair_pd(r[i], 1.0 / 24, 1.0 / 120));
    const __m512d p810 = _mm512_fmadd_pd(_mm512_set1_pd(1.0 / 3628800), r2, pair_pd(r[i], 1.0 / 40320, 1.0 / 362880));
    const __m512d p = _mm512_fmadd_pd(_mm512_fmadd_pd(p810, r4, p47), r4, p03);
    const __m512i e = _mm512_slli_epi64(_mm512_add_epi64(_mm512_castpd_si512(k[i]), _mm512_set1_epi64(1023)), 52);
    x[i] = _mm512_mul_pd(p, _mm512_castsi512_pd(e));
  }
}

// The element-wise half of one LSTM step (kernels_avx2.cpp's lstm_cell, 16 units per iteration).
// Units [0, d) of a step whose gate blocks lie `stride` apart in z (stride = the model's d; d may be a tail).
H2RAT_AVX512 void lstm_cell(const double* z, int d, double* c, double* h, float* h_float, int stride) {
  const __m512d one = _mm512_set1_pd(1.0), minus_one = _mm512_set1_pd(-1.0), minus_two = _mm512_set1_pd(-2.0);
  int j = 0;
  for (; j + 16 <= d; j += 16) {
    __m512d e[8];
    for (int half = 0; half < 2; ++half) {
      const int u = j + 8 * half;
      e[4 * half + 0] = _mm512_mul_pd(minus_one, _mm512_loadu_pd(z + u));
      e[4 * half + 1] = _mm512_mul_pd(minus_one, _mm512_loadu_pd(z + stride + u));
      e[4 * half + 2] = _mm512_mul_pd(minus_two, _mm512_loadu_pd(z + 2 * stride + u));
      e[4 * half + 3] = _mm512_mul_pd(minus_one, _mm512_loadu_pd(z + 3 * stride + u));
    }
    exp_pd<8>(e);
    __m512d cn[2], ec[2];
    for (int half = 0; half < 2; ++half) {
      const int u = j + 8 * half;
      const __m512d* eh = e + 4 * half;
      const __m512d ig = _mm512_div_pd(_mm512_sub_pd(one, eh[2]),
                                       _mm512_mul_pd(_mm512_add_pd(one, eh[0]), _mm512_add_pd(one, eh[2])));
      const __m512d fc = _mm512_div_pd(_mm512_loadu_pd(c + u), _mm512_add_pd(one, eh[1]));
      cn[half] = _mm512_add_pd(fc, ig);
      ec[half] = _mm512_mul_pd(minus_two, cn[half]);
    }
    exp_pd<2>(ec);
    for (int half = 0; half < 2; ++half) {
      const int u = j + 8 * half;
      const __m512d hn = _mm512_div_pd(_mm512_sub_pd(one, ec[half]),
                                       _mm512_mul_pd(_mm512_add_pd(one, e[4 * half + 3]), _mm512_add_pd(one, ec[half])));
      _mm512_storeu_pd(c + u, cn[half]);
      _mm512_storeu_pd(h + u, hn);
      _mm256_storeu_ps(h_float + u, _mm512_cvtpd_ps(hn));
    }
  }
  auto sigmoid = [](double x) { return 1.0 / (1.0 + std::exp(-x)); };
  for (; j < d; ++j) {
    c[j] = sigmoid(z[stride + j]) * c[j] + sigmoid(z[j]) * (2.0 * sigmoid(2.0 * z[2 * stride + j]) - 1.0);
    h[j] = sigmoid(z[3 * stride + j]) * (2.0 * sigmoid(2.0 * c[j]) - 1.0);
    h_float[j] = static_cast<float>(h[j]);
  }
}

// e^x of N vectors of 16 floats, x clamped to [-87, 87] (kernels_avx2.cpp's float exp: degree 7, ~1 ulp).
template <int N>
H2RAT_AVX512 inline void exp_ps(__m512* x) {
  const __m512 magic = _mm512_set1_ps(12582912.0f);  // 1.5 * 2^23
  __m512 k[N], r[N];
#pragma GCC unroll 8
  for (int i = 0; i < N; ++i) {
    x[i] = _mm512_min_ps(_mm512_max_ps(x[i], _mm512_set1_ps(-87.0f)), _mm512_set1_ps(87.0f));
    k[i] = _mm512_fmadd_ps(x[i], _mm512_set1_ps(1.44269504088896341f), magic);
  }
#pragma GCC unroll 8
  for (int i = 0; i < N; ++i) {
    const __m512 n = _mm512_sub_ps(k[i], magic);
    r[i] = _mm512_fnmadd_ps(n, _mm512_set1_ps(0.693359375f), x[i]);
    r[i] = _mm512_fnmadd_ps(n, _mm512_set1_ps(-2.12194440e-4f), r[i]);
  }
#pragma GCC unroll 8
  for (int i = 0; i < N; ++i) {
    const __m512 r2 = _mm512_mul_ps(r[i], r[i]);
    const __m512 lo = _mm512_fmadd_ps(_mm512_fmadd_ps(_mm512_set1_ps(1.0f / 6), r[i], _mm512_set1_ps(0.5f)), r2,
                                      _mm512_add_ps(r[i], _mm512_set1_ps(1.0f)));
    const __m512 hi = _mm512_fmadd_ps(_mm512_fmadd_ps(_mm512_set1_ps(1.0f / 5040), r[i], _mm512_set1_ps(1.0f / 720)), r2,
                                      _mm512_fmadd_ps(_mm512_set1_ps(1.0f / 120), r[i], _mm512_set1_ps(1.0f / 24)));
    const __m512 t = _mm512_fmadd_ps(hi, _mm512_mul_ps(r2, r2), lo);
    const __m512i e = _mm512_slli_epi32(_mm512_add_epi32(_mm512_castps_si512(k[i]), _mm512_set1_epi32(127)), 23);
    x[i] = _mm512_mul_ps(t, _mm512_castsi512_ps(e));
  }
}

H2RAT_AVX512 inline __m512 load_float(const double* p) {
  return _mm512_insertf32x8(_mm512_castps256_ps512(_mm512_cvtpd_ps(_mm512_loadu_pd(p))), _mm512_cvtpd_ps(_mm512_loadu_pd(p + 8)), 1);
}

// The element-wise step in float, for a compact W_hh: its weights' rounding (2^-12 relative and more) is far above
// float's, so the gates need not be double. Same formulas as lstm_cell, 16 units per vector; c and h are kept in
// double storage (the exact widening of the float values).
H2RAT_AVX512 void lstm_cell_float(const double* z, int d, double* c, double* h, float* h_float) {
  const __m512 one = _mm512_set1_ps(1.0f), minus_one = _mm512_set1_ps(-1.0f), minus_two = _mm512_set1_ps(-2.0f);
  int j = 0;
  for (; j + 16 <= d; j += 16) {
    __m512 e[4] = {_mm512_mul_ps(minus_one, load_float(z + j)), _mm512_mul_ps(minus_one, load_float(z + d + j)),
                   _mm512_mul_ps(minus_two, load_float(z + 2 * d + j)),
                   _mm512_mul_ps(minus_one, load_float(z + 3 * d + j))};
    exp_ps<4>(e);
    const __m512 ig = _mm512_div_ps(_mm512_sub_ps(one, e[2]), _mm512_mul_ps(_mm512_add_ps(one, e[0]), _mm512_add_ps(one, e[2])));
    const __m512 cn = _mm512_add_ps(_mm512_div_ps(load_float(c + j), _mm512_add_ps(one, e[1])), ig);
    __m512 ec[1] = {_mm512_mul_ps(minus_two, cn)};
    exp_ps<1>(ec);
    const __m512 hn = _mm512_div_ps(_mm512_sub_ps(one, ec[0]), _mm512_mul_ps(_mm512_add_ps(one, e[3]), _mm512_add_ps(one, ec[0])));
    _mm512_storeu_pd(c + j, _mm512_cvtps_pd(_mm512_castps512_ps256(cn)));
    _mm512_storeu_pd(c + j + 8, _mm512_cvtps_pd(_mm512_extractf32x8_ps(cn, 1)));
    _mm512_storeu_pd(h + j, _mm512_cvtps_pd(_mm512_castps512_ps256(hn)));
    _mm512_storeu_pd(h + j + 8, _mm512_cvtps_pd(_mm512_extractf32x8_ps(hn, 1)));
    _mm512_storeu_ps(h_float + j, hn);
  }
  if (j < d) lstm_cell(z + j, d - j, c + j, h + j, h_float + j, d);
}

template <int R>
H2RAT_AVX512 inline void dots_block(const float* pe_t, int k, const float* exp_q, const float* rows, int j,
                                    float* dots) {
  const __m512 one = _mm512_set1_ps(1.0f), two = _mm512_set1_ps(2.0f);
  __m512 acc[R];
#pragma GCC unroll 16
  for (int o = 0; o < R; ++o) acc[o] = _mm512_setzero_ps();
  for (int i = 0; i < k; ++i) {
    const __m512 x = _mm512_mul_ps(_mm512_loadu_ps(pe_t + static_cast<std::ptrdiff_t>(i) * kRegionStride + j),
                                   _mm512_set1_ps(exp_q[i]));
    const __m512 den = _mm512_add_ps(x, one);
    // rcp14 and one Newton step: relative error ~1e-8, like AVX2's rcp + Newton (kernels_avx2.cpp).
    __m512 inv = _mm512_rcp14_ps(den);
    inv = _mm512_mul_ps(inv, _mm512_fnmadd_ps(den, inv, two));
    const __m512 h = _mm512_mul_ps(_mm512_sub_ps(x, one), inv);
#pragma GCC unroll 16
    for (int o = 0; o < R; ++o)
      acc[o] = _mm512_fmadd_ps(_mm512_set1_ps(rows[static_cast<std::ptrdiff_t>(o) * k + i]), h, acc[o]);
  }
#pragma GCC unroll 16
  for (int o = 0; o < R; ++o) _mm512_storeu_ps(dots + static_cast<std::ptrdiff_t>(o) * kRegionStride + j, acc[o]);
}

template <int R>
H2RAT_AVX512 void dots_rows(const float* pe_t, int k, const float* exp_q, const float* rows, float* dots) {
  for (int j = 0; j < kRegionStride; j += 16) dots_block<R>(pe_t, k, exp_q, rows, j, dots);
}

}  // namespace

H2RAT_AVX512 void lstm(const Weights& w, const std::int32_t* ids, int count, Scratch& s) noexcept {
  const int d = w.dims.hidden_dim, G = 4 * d;
  const int panels = w.gate_rows / kPanelRows;
  double* h = s.h.data();
  double* c = s.c.data();
  double* z = s.gates.data();
  float* h_float = s.h_float.data();
  int t = 0;
  bool have_recurrent = false;  // z holds W_hh h_1 from the first-word table
  if (w.first_word.size() > 0) {
    const double* first = w.first_word.data() + static_cast<std::ptrdiff_t>(ids[0]) * 6 * d;
    for (int j = 0; j < d; ++j) {
      h[j] = first[j];
      c[j] = first[d + j];
      h_float[j] = static_cast<float>(h[j]);
    }
    if (count > 1) {
      for (int r = 0; r < G; ++r) z[r] = first[2 * d + r];
      have_recurrent = true;
    }
    t = 1;
  } else {
    for (int j = 0; j < d; ++j) c[j] = 0.0;
  }
  for (; t < count; ++t) {
    const double* p = w.input_table.data() + static_cast<std::ptrdiff_t>(ids[t]) * G;
    if (have_recurrent) {
      for (int r = 0; r < G; ++r) z[r] += p[r];
      have_recurrent = false;
    } else {
      for (int r = 0; r < G; ++r) z[r] = p[r];
    }
    if (t > 1 || (t == 1 && w.first_word.size() == 0)) {
      // Alternating directions, as in kernels_avx2.cpp: each pass starts on the panels the last one left in L2.
      for (int q = 0; q < panels; ++q) {
        const int panel = (t & 1) ? q : panels - 1 - q;
        recurrent_panel(w, panel, h_float, z + panel * kPanelRows);
      }
    }
    if (w.precision == Recurrent::fp32)
      lstm_cell(z, d, c, h, h_float, d);
    else
      lstm_cell_float(z, d, c, h, h_float);
  }
  for (int j = 0; j < d; ++j) s.u[j] = h_float[j];
}

H2RAT_AVX512 void attention_dots_exp(const float* pe_t, int k, const float* exp_q, const float* rows, int count,
                                     float* dots) noexcept {
  constexpr int kChunk = 13;  // accumulators, with h, x and the constants in the 32 zmm registers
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
      case 10: dots_rows<10>(pe_t, k, exp_q, r, out); break;
      case 11: dots_rows<11>(pe_t, k, exp_q, r, out); break;
      case 12: dots_rows<12>(pe_t, k, exp_q, r, out); break;
      default: dots_rows<13>(pe_t, k, exp_q, r, out); break;
    }
  }
}

#else  // not x86: never chosen (cpu_kernel() checks cpu_has_avx512 first)

bool cpu_has_avx512() noexcept { return false; }
void lstm(const Weights&, const std::int32_t*, int, Scratch&) noexcept {}
void attention_dots_exp(const float*, int, const float*, const float*, int, float*) noexcept {}

#endif

}  // namespace h2rat::nn::avx512
