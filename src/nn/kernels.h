// The SIMD kernels of the reminder path: AVX2 + FMA (kernels_avx2.cpp) and AVX-512 (kernels_avx512.cpp). Each
// is compiled for its ISA with a function attribute, so the library as a whole stays baseline x86-64;
// network.cpp calls them only when Weights::kernel says the CPU has that ISA. They use intrinsics only (no Eigen: Eigen picks its SIMD
// width from the compiler flags of the translation unit, and its templates are shared between units, so an
// AVX2 instantiation could end up called on a CPU without AVX2).
#pragma once

#include <cstdint>

#include "nn/network.h"

namespace h2rat::nn::avx2 {

bool cpu_has_avx2_fma() noexcept;

// The whole recurrence (see run_lstm): h, c in s.h / s.c, R as float in s.u.
void lstm(const Weights& w, const std::int32_t* ids, int count, Scratch& s) noexcept;

// y = A x (accumulate = false) or y += A x: A is column-major [rows, cols] with leading dimension lda.
void gemv(const float* A, int rows, int cols, int lda, const float* x, float* y, bool accumulate) noexcept;

// The same with A in IEEE half (widened by F16C), lda a multiple of 8.
void gemv_fp16(const std::uint16_t* A, int rows, int cols, int lda, const float* x, float* y, bool accumulate) noexcept;

// softmax of n values in place (nn::softmax's contract, its exp vectorised).
void softmax(float* values, int n) noexcept;

// scores[j] = score . tanh(projected[:, j] + q) + bias for the 196 regions; projected is [k, 196]
// column-major.
void attention_scores(const float* projected, int k, const float* q, const float* score, float bias,
                      float* scores) noexcept;

// The same scores from projected_exp = e^(2 W_I V) (FrameFeatures): exp_q[i] = e^(2 q_i), then per element
// X = projected_exp * exp_q and tanh = (X - 1) / (X + 1). Returns false (and writes no score) when some
// |q_i| > kExpFormLimit: the caller then uses attention_scores.
bool attention_scores_exp(const float* projected_exp, int k, const float* q, const float* score, float bias,
                          float* exp_q, float* scores) noexcept;

// out[i] = e^(2 q[i]) for i < n; returns false (out undefined) when some |q[i]| > kExpFormLimit.
bool exp_twice(const float* q, int n, float* out) noexcept;

// The context attention's dot products, vectorised over regions: for o < rows and every region j < kNumRegions
// (and the padding up to the kernel's vector width), dots[o * kRegionStride + j] = sum_i score_rows[o * k + i] h_i(j),
// h_i(j) = (X - 1) / (X + 1) with X = projected_exp_t[i * kRegionStride + j] * exp_q[i] (tanh(W_I V + q) in the exponential form).
void attention_dots_exp(const float* projected_exp_t, int k, const float* exp_q, const float* score_rows, int rows,
                        float* dots) noexcept;

// scores[j] += the K x K window sum, centre offset left out, of dots[col(o) kRegionStride + j'] (window offset
// o = dy K + dx, col(o) = o + 1 before the centre and o after it (AttentionWeights::score_rows), region j' = j's
// neighbour at (dy - K/2, dx - K/2), zero outside the grid), each region's terms added in the order dy, dx from
// zero before the sum joins scores[j]; a grid row per vector pair.
void window_sums(const float* dots, int kernel, float* scores) noexcept;

}  // namespace h2rat::nn::avx2

// The AVX-512 kernels (kernels_avx512.cpp, F + BW + VL + DQ): the same contracts as their AVX2 namesakes.
namespace h2rat::nn::avx512 {

bool cpu_has_avx512() noexcept;
void lstm(const Weights& w, const std::int32_t* ids, int count, Scratch& s) noexcept;
void attention_dots_exp(const float* projected_exp_t, int k, const float* exp_q, const float* score_rows, int rows,
                        float* dots) noexcept;

}  // namespace h2rat::nn::avx512
