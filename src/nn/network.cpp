// The H2R-AT head; see network.h.
#include "nn/network.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>

#include "nn/kernels.h"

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

constexpr std::align_val_t kCacheLine{64};

}  // namespace

Kernel cpu_kernel() noexcept {
  // Decided once per process: the environment and the CPU do not change while it runs.
  static const Kernel kernel = [] {
    const char* forced = std::getenv("H2RAT_NN_KERNEL");
    if (forced && std::strcmp(forced, "generic") == 0) return Kernel::generic;
    return avx2::cpu_has_avx2_fma() ? Kernel::avx2 : Kernel::generic;
  }();
  return kernel;
}

const char* kernel_name(Kernel kernel) noexcept { return kernel == Kernel::avx2 ? "avx2" : "generic"; }

AlignedFloats::AlignedFloats(std::size_t n)
    : data_(n ? new (kCacheLine) float[n]() : nullptr), size_(n) {}
AlignedFloats::AlignedFloats(const AlignedFloats& other) : AlignedFloats(other.size_) {
  if (size_) std::memcpy(data_, other.data_, size_ * sizeof(float));
}
AlignedFloats& AlignedFloats::operator=(const AlignedFloats& other) {
  if (this != &other) *this = AlignedFloats(other);
  return *this;
}
AlignedFloats::AlignedFloats(AlignedFloats&& other) noexcept : data_(other.data_), size_(other.size_) {
  other.data_ = nullptr;
  other.size_ = 0;
}
AlignedFloats& AlignedFloats::operator=(AlignedFloats&& other) noexcept {
  std::swap(data_, other.data_);
  std::swap(size_, other.size_);
  return *this;
}
AlignedFloats::~AlignedFloats() { ::operator delete[](data_, kCacheLine); }

void pack_recurrent(const float* weight_hh, Weights& w) {
  const int d = w.dims.hidden_dim, G = 4 * d;
  w.gate_rows = (G + kPanelRows - 1) / kPanelRows * kPanelRows;
  w.recurrent = AlignedFloats(static_cast<std::size_t>(w.gate_rows) * d);  // padding rows stay 0
  float* out = w.recurrent.data();
  for (int row = 0; row < G; ++row) {
    const int panel = row / kPanelRows, within = row % kPanelRows;
    for (int col = 0; col < d; ++col)
      out[(static_cast<std::size_t>(panel) * d + col) * kPanelRows + within] =
          weight_hh[static_cast<std::size_t>(row) * d + col];
  }
}

void build_first_word_table(Weights& w) {
  const int d = w.dims.hidden_dim, V = w.dims.vocab_size, G = 4 * d;
  w.first_word.resize(0, 0);
  if (48.0 * d * V > kMaxFirstWordTableBytes) return;
  // h_1 and c_1 for every word at once: the gates of a zero state are the table columns themselves.
  auto sigmoid = [](const auto& x) { return (1.0 + (-x).exp()).inverse(); };
  const auto z = [&](int block) { return w.input_table.middleRows(block * d, d).array(); };
  const MatrixD c = (sigmoid(z(0)) * (2.0 * sigmoid(2.0 * z(2)) - 1.0)).matrix();
  const MatrixD h = (sigmoid(z(3)) * (2.0 * sigmoid(2.0 * c.array()) - 1.0)).matrix();
  MatrixD recurrent(G, d);  // W_hh in double, unpacked from the panels
  for (int row = 0; row < G; ++row)
    for (int col = 0; col < d; ++col)
      recurrent(row, col) =
          w.recurrent.data()[(static_cast<std::size_t>(row / kPanelRows) * d + col) * kPanelRows + row % kPanelRows];
  w.first_word.resize(6 * d, V);
  w.first_word.topRows(d) = h;
  w.first_word.middleRows(d, d) = c;
  w.first_word.bottomRows(G).noalias() = recurrent * h;
}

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
  for (auto& p : projected_exp) p.setOnes(dims.attention_dim, kNumRegions);
  exp_exact.fill(false);
}

void Scratch::resize(const ModelDims& dims) {
  const int d = dims.hidden_dim, k = dims.attention_dim;
  const int gate_rows = (4 * d + kPanelRows - 1) / kPanelRows * kPanelRows;
  gates.setZero(gate_rows);
  gate.setZero(d);
  recurrent.setZero(gate_rows);
  h_float.setZero(d);
  h.setZero(d);
  c.setZero(d);
  u.setZero(d);
  q.setZero(k);
  exp_q.setZero(k);
  v.setZero(d);
  scores.setZero(kNumRegions);
  logits.setZero(kNumTypes);
  const int window = dims.context_kernel * dims.context_kernel;
  hidden.setZero(window ? k : 0, window ? kNumRegions : 0);
  context_dots.setZero(window, window ? kNumRegions : 0);
}

void encode_frame(const Weights& w, const float* features, FrameFeatures& out) noexcept {
  // Region-major features are a column-major [512, 196] matrix: column j is region j's channels.
  const ConstMatrixMap F(features, kFeatureChannels, kNumRegions);
  tiled_product(w.image_proj, F, out.V);
  out.V = (out.V.colwise() + w.image_bias).array().tanh().matrix();
  for (int l = 0; l < kAttentionLayers; ++l) {
    tiled_product(w.attention[l].image, out.V, out.projected[l]);
    if (w.attention[l].position.size() > 0) out.projected[l] += w.attention[l].position;
    out.exp_exact[l] = out.projected[l].cwiseAbs().maxCoeff() <= kExpFormLimit;
    out.projected_exp[l] = (2.f * out.projected[l].array().max(-kExpFormLimit).min(kExpFormLimit)).exp().matrix();
  }
}

namespace {

void lstm_generic(const Weights& w, const std::int32_t* ids, int count, Scratch& s) {
  const Eigen::Index d = w.dims.hidden_dim;
  const int panels = w.gate_rows / kPanelRows;
  using PanelMap = Eigen::Map<const Eigen::Matrix<float, kPanelRows, Eigen::Dynamic>, Eigen::Aligned64>;
  s.h.setZero();
  s.c.setZero();
  int t = 0;
  bool have_recurrent = false;  // s.gates holds W_hh h_1 from the first-word table
  if (w.first_word.size() > 0) {
    const auto first = w.first_word.col(ids[0]);
    s.h = first.head(d);
    s.c = first.segment(d, d);
    if (count > 1) {
      s.gates.head(4 * d) = first.tail(4 * d);
      have_recurrent = true;
    }
    t = 1;
  }
  for (; t < count; ++t) {
    // z = P[:, id] + W_hh h (h = 0 before the first token); the product in float (see Weights).
    if (have_recurrent) {
      s.gates.head(4 * d) += w.input_table.col(ids[t]);
      have_recurrent = false;
    } else {
      s.gates.head(4 * d) = w.input_table.col(ids[t]);
      if (t > 0) {
        s.h_float = s.h.cast<float>();
        for (int p = 0; p < panels; ++p) {
          const PanelMap panel(w.recurrent.data() + static_cast<std::ptrdiff_t>(p) * kPanelRows * d, kPanelRows, d);
          s.recurrent.segment<kPanelRows>(p * kPanelRows).noalias() = panel * s.h_float;
        }
        s.gates.head(4 * d) += s.recurrent.head(4 * d).cast<double>();
      }
    }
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

}  // namespace

void run_lstm(const Weights& w, const std::int32_t* ids, int count, Scratch& s) noexcept {
  if (w.kernel == Kernel::avx2)
    avx2::lstm(w, ids, count, s);
  else
    lstm_generic(w, ids, count, s);
}

namespace {

// Calls visit(j, h_j) for every region j with h_j = tanh(W_I V_j + q), q already in s.q: in the exponential
// form where it is exact (see FrameFeatures; one multiply and a division per element instead of a tanh), else
// with a full tanh. Column by column, so Eigen vectorises the element-wise work (through a colwise-broadcast
// expression it falls back to one scalar call per element) and fuses it into what visit does with it.
template <typename Visit>
void for_each_hidden(const FrameFeatures& frame, int layer, Scratch& s, Visit visit) {
  if (frame.exp_exact[layer] && s.q.cwiseAbs().maxCoeff() <= kExpFormLimit) {
    s.exp_q = (2.f * s.q.array()).exp().matrix();
    const Matrix& e = frame.projected_exp[layer];
    for (Eigen::Index j = 0; j < kNumRegions; ++j) {
      const auto x = e.col(j).array() * s.exp_q.array();
      visit(j, ((x - 1.f) / (x + 1.f)).matrix());
    }
  } else {
    const Matrix& projected = frame.projected[layer];
    for (Eigen::Index j = 0; j < kNumRegions; ++j) visit(j, (projected.col(j) + s.q).array().tanh().matrix());
  }
}

// With a context term: h_j = tanh(W_I V_j + q) is kept for every region, because region j's score also reads
// its neighbours' h: score_j = W_P h_j + b_P + sum over the K x K window of C_o h_(j+o), zero outside the grid
// (PyTorch's Conv2d with padding K/2, a cross-correlation). C h for all regions is one [K*K, k] x [k, 196]
// product; the window sum is then K*K additions per region.
void context_scores(const AttentionWeights& a, const FrameFeatures& frame, int layer, int kernel, Scratch& s) {
  s.q.noalias() = a.reminder * s.u;
  s.q += a.reminder_bias;
  for_each_hidden(frame, layer, s, [&](Eigen::Index j, const auto& h) { s.hidden.col(j) = h; });
  s.scores.noalias() = s.hidden.transpose() * a.score;
  s.scores.array() += a.score_bias;
  tiled_product(a.context, s.hidden, s.context_dots);
  const int pad = kernel / 2;
  for (int row = 0; row < kGridSize; ++row) {
    for (int col = 0; col < kGridSize; ++col) {
      float sum = 0;
      for (int dy = 0; dy < kernel; ++dy) {
        const int r = row + dy - pad;
        if (r < 0 || r >= kGridSize) continue;
        for (int dx = 0; dx < kernel; ++dx) {
          const int c = col + dx - pad;
          if (c >= 0 && c < kGridSize) sum += s.context_dots(dy * kernel + dx, r * kGridSize + c);
        }
      }
      s.scores[row * kGridSize + col] += sum;
    }
  }
}

}  // namespace

void attend(const Weights& w, const FrameFeatures& frame, int layer, int border, float* attention,
            Scratch& s) noexcept {
  const AttentionWeights& a = w.attention[layer];
  const Matrix& projected = frame.projected[layer];
  const int d = w.dims.hidden_dim, k = w.dims.attention_dim;
  // score_j = W_P tanh(W_I V_j + q) + b_P with q = W_Q u + b_Q: the frame half W_I V was computed by
  // encode_frame, the reminder half q is one GEMV.
  if (w.dims.context_kernel > 0) {
    context_scores(a, frame, layer, w.dims.context_kernel, s);
  } else if (w.kernel == Kernel::avx2) {
    s.q = a.reminder_bias;
    avx2::gemv(a.reminder.data(), k, d, k, s.u.data(), s.q.data(), true);
    if (!frame.exp_exact[layer] ||
        !avx2::attention_scores_exp(frame.projected_exp[layer].data(), k, s.q.data(), a.score.data(), a.score_bias,
                                    s.exp_q.data(), s.scores.data()))
      avx2::attention_scores(projected.data(), k, s.q.data(), a.score.data(), a.score_bias, s.scores.data());
  } else {
    s.q.noalias() = a.reminder * s.u;
    s.q += a.reminder_bias;
    for_each_hidden(frame, layer, s,
                    [&](Eigen::Index j, const auto& h) { s.scores[j] = a.score.dot(h) + a.score_bias; });
  }
  Eigen::Map<Vector> p(attention, kNumRegions);
  p = s.scores;
  softmax(attention, kNumRegions);
  border_filter(attention, border);
  // u_next = V p + u.
  if (w.kernel == Kernel::avx2) {
    avx2::gemv(frame.V.data(), d, kNumRegions, d, attention, s.u.data(), true);
  } else {
    s.v.noalias() = frame.V * p;
    s.u += s.v;
  }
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
