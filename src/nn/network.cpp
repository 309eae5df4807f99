// The H2R-AT head; see network.h.
#include "nn/network.h"

#include <algorithm>
#include <cmath>

namespace h2rat::nn {
namespace {

using ConstMatrixMap = Eigen::Map<const Matrix>;
using RowMajorMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Eigen's GEMM packs its operands into blocks of at most mc*kc (lhs) and kc*nc (rhs) floats. It puts each
// block on the stack when it fits in EIGEN_STACK_ALLOCATION_LIMIT (128 KiB) and on the heap otherwise. Tiling
// the product so that tile_rows * depth and depth * tile_cols stay within that limit keeps encode() free of
// heap allocation for any model whose depth is at most 4096 (the loader's cap).
constexpr int kStackLimitFloats = 131072 / static_cast<int>(sizeof(float));

int tile_for_depth(int depth) {
  const int tile = (kStackLimitFloats / std::max(depth, 1)) / 8 * 8;
  return std::clamp(tile, 8, 64);
}

// out = lhs * rhs, tile by tile (see above).
template <typename Lhs, typename Rhs>
void tiled_product(const Lhs& lhs, const Rhs& rhs, Matrix& out) {
  const int rows = static_cast<int>(lhs.rows()), cols = static_cast<int>(rhs.cols());
  const int tile = tile_for_depth(static_cast<int>(lhs.cols()));
  for (int c0 = 0; c0 < cols; c0 += tile) {
    const int nc = std::min(tile, cols - c0);
    for (int r0 = 0; r0 < rows; r0 += tile) {
      const int nr = std::min(tile, rows - r0);
      out.block(r0, c0, nr, nc).noalias() = lhs.middleRows(r0, nr) * rhs.middleCols(c0, nc);
    }
  }
}

}  // namespace

void build_input_table(const float* embedding, const float* weight_ih, const float* bias_ih,
                       const float* bias_hh, Weights& w) {
  const int V = w.dims.vocab_size, E = w.dims.embed_dim, G = 4 * w.dims.hidden_dim;
  using RowMajorD = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const RowMajorD emb = Eigen::Map<const RowMajorMatrix>(embedding, V, E).cast<double>();
  const RowMajorD wih = Eigen::Map<const RowMajorMatrix>(weight_ih, G, E).cast<double>();
  const Eigen::VectorXd bias = Eigen::Map<const Vector>(bias_ih, G).cast<double>() +
                               Eigen::Map<const Vector>(bias_hh, G).cast<double>();
  w.input_table = wih * emb.transpose();
  w.input_table.colwise() += bias;
}

void FrameFeatures::resize(const ModelDims& dims) {
  V.setZero(dims.hidden_dim, kNumRegions);
  for (auto& p : projected) p.setZero(dims.attention_dim, kNumRegions);
}

void Scratch::resize(const ModelDims& dims) {
  const int d = dims.hidden_dim, k = dims.attention_dim;
  gates.setZero(4 * d);
  gate.setZero(d);
  h.setZero(d);
  c.setZero(d);
  u.setZero(d);
  q.setZero(k);
  v.setZero(d);
  scores.setZero(kNumRegions);
  logits.setZero(kNumTypes);
}

void encode_frame(const Weights& w, const float* features, FrameFeatures& out) noexcept {
  // Region-major features are a column-major [512, 196] matrix: column j is region j's channels.
  const ConstMatrixMap F(features, kFeatureChannels, kNumRegions);
  tiled_product(w.image_proj, F, out.V);
  out.V = (out.V.colwise() + w.image_bias).array().tanh().matrix();
  for (int l = 0; l < kAttentionLayers; ++l) tiled_product(w.attention[l].image, out.V, out.projected[l]);
}

void run_lstm(const Weights& w, const std::int32_t* ids, int count, Scratch& s) noexcept {
  const Eigen::Index d = w.dims.hidden_dim;
  s.h.setZero();
  s.c.setZero();
  for (int t = 0; t < count; ++t) {
    // z = P[:, id] + W_hh h (h = 0 before the first token).
    s.gates = w.input_table.col(ids[t]);
    if (t > 0) s.gates.noalias() += w.recurrent * s.h;
    // PyTorch gate order: input, forget, cell (g), output. sigmoid(x) = 1 / (1 + e^-x) and
    // tanh(x) = 2 sigmoid(2x) - 1 use Eigen's vectorised double exp (its tanh is scalar for double).
    auto z = [&](int block) { return s.gates.segment(block * d, d).array(); };
    s.gate.array() = (1.0 + (-2.0 * z(2)).exp()).inverse() * 2.0 - 1.0;           // g = tanh(z_g)
    s.gate.array() *= (1.0 + (-z(0)).exp()).inverse();                            // i g
    s.c.array() = (1.0 + (-z(1)).exp()).inverse() * s.c.array() + s.gate.array();  // c = f c + i g
    s.h.array() = (1.0 + (-z(3)).exp()).inverse() * ((1.0 + (-2.0 * s.c.array()).exp()).inverse() * 2.0 - 1.0);
  }
  s.u = s.h.cast<float>();
}

void attend(const Weights& w, const FrameFeatures& frame, int layer, int border, float* attention,
            Scratch& s) noexcept {
  const AttentionWeights& a = w.attention[layer];
  s.q.noalias() = a.reminder * s.u;
  s.q += a.reminder_bias;
  // score_j = W_P tanh(W_I V_j + q) + b_P: the frame half W_I V was computed by encode_frame, the reminder
  // half q is one GEMV. Column by column, so Eigen vectorises the tanh (through a colwise-broadcast
  // expression it falls back to one scalar call per element, 2/3 of assess's time) and fuses it into the dot.
  const Matrix& projected = frame.projected[layer];
  for (Eigen::Index j = 0; j < kNumRegions; ++j)
    s.scores[j] = a.score.dot((projected.col(j) + s.q).array().tanh().matrix()) + a.score_bias;
  Eigen::Map<Vector> p(attention, kNumRegions);
  p = s.scores;
  softmax(attention, kNumRegions);
  border_filter(attention, border);
  s.v.noalias() = frame.V * p;
  s.u += s.v;
}

void answer(const Weights& w, Scratch& s, float* probabilities) noexcept {
  s.logits.noalias() = w.answer * s.u;
  s.logits += w.answer_bias;
  for (int i = 0; i < kNumTypes; ++i) probabilities[i] = s.logits[i];
  softmax(probabilities, kNumTypes);
}

void softmax(float* values, int n) noexcept {
  float top = values[0];
  for (int i = 1; i < n; ++i) top = std::max(top, values[i]);
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    values[i] = std::exp(values[i] - top);
    sum += values[i];
  }
  const float scale = static_cast<float>(1.0 / sum);
  for (int i = 0; i < n; ++i) values[i] *= scale;
}

void border_filter(float* p, int border) noexcept {
  if (border <= 0) return;
  double inner = 0;
  int inner_count = 0;
  for (int r = 0; r < kNumRegions; ++r) {
    if (in_border(r, border)) {
      p[r] = 0.f;
    } else {
      inner += p[r];
      ++inner_count;
    }
  }
  if (inner > 0) {
    const float scale = static_cast<float>(1.0 / inner);
    for (int r = 0; r < kNumRegions; ++r) p[r] *= scale;
  } else {
    for (int r = 0; r < kNumRegions; ++r) p[r] = in_border(r, border) ? 0.f : 1.f / inner_count;
  }
}

}  // namespace h2rat::nn
