// The H2R-AT head in Eigen: image projection, the reminder LSTM, two stacked attention layers and the answer
// softmax (the paper's equations 1-13; docs/model-format.md names every weight). Everything here works on
// buffers sized once (Weights at load, FrameFeatures and Scratch per frame/workspace): the functions called
// per reminder allocate nothing, which the allocation test in tests/core checks.
#pragma once

#include <array>
#include <cstdint>

#include <Eigen/Core>

#include "h2rat/h2rat.h"

namespace h2rat::nn {

using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>;  // column-major
using Vector = Eigen::VectorXf;
using MatrixD = Eigen::MatrixXd;
using VectorD = Eigen::VectorXd;

constexpr int kAttentionLayers = 2;
// Ring widths 0..6 leave at least the 2x2 centre of the 14x14 grid.
constexpr int kMaxBorder = (kGridSize - 2) / 2;

struct AttentionWeights {
  Matrix image;           // W_I [k, d]: applied to V once per frame (no bias)
  Matrix reminder;        // W_Q [k, d]
  Vector reminder_bias;   // b_Q [k]
  Vector score;           // W_P [k] (the single row of the [1, k] weight)
  float score_bias = 0;   // b_P; a constant shift of every region's score, kept for exact parity
};

struct Weights {
  ModelDims dims;
  // P = W_ih E^T + b_ih + b_hh, [4d, V]. The LSTM input is always an embedding row, so its input projection
  // (a 4d x E GEMV per token, or one 4d x E x T GEMM per reminder) is a column lookup in this table made at
  // load time; a step then costs only W_hh h. Memory: 32 d V bytes (120 KiB for d = 64, V = 60).
  //
  // The recurrence runs in double: R's small components (|R_j| ~ 1e-3) come out of up to 32 steps of
  // cancelling sums, where float32 loses about 3e-8 absolute, i.e. 3e-5 relative (PyTorch's own float32
  // LSTM does the same), more than the 1e-5 the parity tests ask. In double R is float-exact. (Keeping W_hh
  // in float and widening it column by column inside the product measured 1.8x slower than Eigen's double
  // GEMV, even at d = 512 where the double matrix no longer fits the L2 cache.)
  MatrixD input_table;
  MatrixD recurrent;      // W_hh [4d, d], gate blocks i, f, g, o (PyTorch order)
  Matrix image_proj;      // W_i [d, 512]
  Vector image_bias;      // b_i [d]
  std::array<AttentionWeights, kAttentionLayers> attention;
  Matrix answer;          // W_u [4, d]
  Vector answer_bias;     // b_u [4]
};

// Builds the input table from the row-major PyTorch tensors embedding [V, E], W_ih [4d, E], b_ih, b_hh [4d].
// Accumulates in double so the table is the correctly rounded value of each column.
void build_input_table(const float* embedding, const float* weight_ih, const float* bias_ih,
                       const float* bias_hh, Weights& w);

// Everything that depends only on the frame.
struct FrameFeatures {
  Matrix V;                                             // [d, 196], column j = region j
  std::array<Matrix, kAttentionLayers> projected;       // W_I^l V, [k, 196]
  void resize(const ModelDims& dims);
};

// Per-workspace buffers for one reminder.
struct Scratch {
  VectorD gates, h, c;    // LSTM: [4d], [d], [d]; R = h after the last token
  VectorD gate;           // [d], one activated gate at a time
  Vector u, q, v;         // attention query [d], W_Q u + b_Q [k], attended image vector [d]
  Vector scores;          // [196]
  Vector logits;          // [4]
  void resize(const ModelDims& dims);
};

// V = tanh(W_i F + b_i) and W_I^l V. `features` is kFeatureCount floats, region-major.
void encode_frame(const Weights& w, const float* features, FrameFeatures& out) noexcept;

// Runs the LSTM over `count` >= 1 token ids (each < vocab_size) from h = c = 0; R is left in s.h and, as
// float, in s.u (the first attention layer's query u0 = R).
void run_lstm(const Weights& w, const std::int32_t* ids, int count, Scratch& s) noexcept;

// One attention layer: with u in s.u, writes the (border-filtered) distribution over the regions to
// `attention` and replaces s.u by v + u.
void attend(const Weights& w, const FrameFeatures& frame, int layer, int border, float* attention,
            Scratch& s) noexcept;

// softmax(W_u u + b_u) into probabilities[4].
void answer(const Weights& w, Scratch& s, float* probabilities) noexcept;

// Numerically stable softmax of n values, in place.
void softmax(float* values, int n) noexcept;

// Zeroes the ring of `border` regions along each edge of the 14x14 grid and renormalises the rest to sum 1
// (uniform over the inner regions if their mass underflowed to 0). border 0 leaves p unchanged.
void border_filter(float* p, int border) noexcept;

// True when region i lies in the suppressed ring.
inline bool in_border(int region, int border) noexcept {
  const int row = region / kGridSize, col = region % kGridSize;
  return row < border || col < border || row >= kGridSize - border || col >= kGridSize - border;
}

}  // namespace h2rat::nn
