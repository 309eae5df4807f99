// The AVX2 + FMA kernels of the reminder path (kernels_avx2.cpp). Each is compiled for that ISA with a
// function attribute, so the library as a whole stays baseline x86-64; network.cpp calls them only when
// Weights::kernel says the CPU has AVX2 and FMA. They use intrinsics only (no Eigen: Eigen picks its SIMD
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

// scores[j] = score . tanh(projected[:, j] + q) + bias for the 196 regions; projected is [k, 196]
// column-major.
void attention_scores(const float* projected, int k, const float* q, const float* score, float bias,
                      float* scores) noexcept;

// The same scores from projected_exp = e^(2 W_I V) (FrameFeatures): exp_q[i] = e^(2 q_i), then per element
// X = projected_exp * exp_q and tanh = (X - 1) / (X + 1). Returns false (and writes no score) when some
// |q_i| > kExpFormLimit: the caller then uses attention_scores.
bool attention_scores_exp(const float* projected_exp, int k, const float* q, const float* score, float bias,
                          float* exp_q, float* scores) noexcept;

}  // namespace h2rat::nn::avx2
