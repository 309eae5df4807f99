// The H2R-AT head; see network.h.
#include "nn/network.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>
#include <vector>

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

bool cpu_supports(Kernel kernel) noexcept {
  switch (kernel) {
    case Kernel::generic: return true;
    case Kernel::avx2: return avx2::cpu_has_avx2_fma();
    case Kernel::avx512: return avx512::cpu_has_avx512();
  }
  return false;
}

Kernel cpu_kernel() noexcept {
  // Decided once per process: the environment and the CPU do not change while it runs.
  static const Kernel kernel = [] {
    Kernel cap = Kernel::avx512;
    if (const char* forced = std::getenv("H2RAT_NN_KERNEL")) {
      if (std::strcmp(forced, "generic") == 0) cap = Kernel::generic;
      else if (std::strcmp(forced, "avx2") == 0) cap = Kernel::avx2;
    }
    for (Kernel k : {Kernel::avx512, Kernel::avx2})
      if (k <= cap && cpu_supports(k)) return k;
    return Kernel::generic;
  }();
  return kernel;
}

const char* kernel_name(Kernel kernel) noexcept {
  switch (kernel) {
    case Kernel::avx512: return "avx512";
    case Kernel::avx2: return "avx2";
    case Kernel::generic: break;
  }
  return "generic";
}

template <typename T>
AlignedArray<T>::AlignedArray(std::size_t n) : data_(n ? new (kCacheLine) T[n]() : nullptr), size_(n) {}
template <typename T>
AlignedArray<T>::AlignedArray(const AlignedArray& other) : AlignedArray(other.size_) {
  if (size_) std::memcpy(data_, other.data_, size_ * sizeof(T));
}
template <typename T>
AlignedArray<T>& AlignedArray<T>::operator=(const AlignedArray& other) {
  if (this != &other) *this = AlignedArray(other);
  return *this;
}
template <typename T>
AlignedArray<T>::AlignedArray(AlignedArray&& other) noexcept : data_(other.data_), size_(other.size_) {
  other.data_ = nullptr;
  other.size_ = 0;
}
template <typename T>
AlignedArray<T>& AlignedArray<T>::operator=(AlignedArray&& other) noexcept {
  std::swap(data_, other.data_);
  std::swap(size_, other.size_);
  return *this;
}
template <typename T>
AlignedArray<T>::~AlignedArray() {
  ::operator delete[](data_, kCacheLine);
}
template class AlignedArray<float>;
template class AlignedArray<std::uint16_t>;
template class AlignedArray<std::uint32_t>;
template class AlignedArray<std::int8_t>;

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

namespace {

std::uint16_t round_to_bf16(float value) {
  std::uint32_t bits;
  std::memcpy(&bits, &value, 4);
  const std::uint32_t rounded = bits + 0x7fffu + ((bits >> 16) & 1u);  // to nearest, ties to even
  // A finite weight within half a bf16 ulp of FLT_MAX would round to infinity: truncate it instead.
  if ((rounded & 0x7f800000u) == 0x7f800000u) return static_cast<std::uint16_t>(bits >> 16);
  return static_cast<std::uint16_t>(rounded >> 16);
}

// IEEE half, to nearest, ties to even (a finite float32 weight; beyond the half range it saturates to 65504).
std::uint16_t round_to_fp16(float value) {
  std::uint32_t x;
  std::memcpy(&x, &value, 4);
  const std::uint32_t sign = (x >> 16) & 0x8000u;
  const std::uint32_t magnitude = x & 0x7fffffffu;
  if (magnitude >= 0x477ff000u) return static_cast<std::uint16_t>(sign | 0x7bffu);  // >= 65520: largest half
  if (magnitude < 0x38800000u) {  // below 2^-14: a subnormal half (or zero), in units of 2^-24
    const float scaled = std::fabs(value) * 16777216.0f;  // exact: a power-of-two scaling
    return static_cast<std::uint16_t>(sign | static_cast<std::uint32_t>(std::nearbyint(scaled)));
  }
  // Rebias the exponent (127 -> 15) and round the 13 dropped mantissa bits to nearest even.
  std::uint32_t half = (magnitude - 0x38000000u) >> 13;
  const std::uint32_t rest = magnitude & 0x1fffu;
  if (rest > 0x1000u || (rest == 0x1000u && (half & 1u))) ++half;
  return static_cast<std::uint16_t>(sign | half);
}

}  // namespace

float fp16_to_float(std::uint16_t h) noexcept {
  const std::uint32_t sign = static_cast<std::uint32_t>(h & 0x8000u) << 16;
  const std::uint32_t exponent = (h >> 10) & 0x1fu, mantissa = h & 0x3ffu;
  float out;
  if (exponent == 0) {
    out = static_cast<float>(mantissa) * (1.0f / 16777216.0f);  // subnormal (or zero): mantissa x 2^-24
    std::uint32_t bits;
    std::memcpy(&bits, &out, 4);
    bits |= sign;
    std::memcpy(&out, &bits, 4);
    return out;
  }
  const std::uint32_t bits = sign | (exponent == 31 ? 0x7f800000u | (mantissa << 13)
                                                    : ((exponent + 112u) << 23) | (mantissa << 13));
  std::memcpy(&out, &bits, 4);
  return out;
}

void pack_compact_recurrent(Weights& w, Recurrent precision) {
  const int d = w.dims.hidden_dim, panels = w.gate_rows / kPanelRows;
  const float* fp32 = w.recurrent.data();
  auto weight = [&](int panel, int row, int col) {  // 0 for the padding column of an odd d
    return col < d ? fp32[(static_cast<std::size_t>(panel) * d + col) * kPanelRows + row] : 0.f;
  };
  if (precision == Recurrent::fp16) {
    w.recurrent_fp16 = AlignedArray<std::uint16_t>(static_cast<std::size_t>(panels) * d * kPanelRows);
    for (std::size_t i = 0; i < w.recurrent_fp16.size(); ++i) w.recurrent_fp16.data()[i] = round_to_fp16(fp32[i]);
  } else if (precision == Recurrent::bf16) {
    const int pairs = (d + 1) / 2;
    w.recurrent_bf16 = AlignedArray<std::uint32_t>(static_cast<std::size_t>(panels) * pairs * kPanelRows);
    std::uint32_t* out = w.recurrent_bf16.data();
    for (int p = 0; p < panels; ++p)
      for (int m = 0; m < pairs; ++m)
        for (int r = 0; r < kPanelRows; ++r)
          out[(static_cast<std::size_t>(p) * pairs + m) * kPanelRows + r] =
              static_cast<std::uint32_t>(round_to_bf16(weight(p, r, 2 * m))) |
              static_cast<std::uint32_t>(round_to_bf16(weight(p, r, 2 * m + 1))) << 16;
  } else if (precision == Recurrent::int8) {
    const int blocks = (d + kInt8Block - 1) / kInt8Block;
    w.recurrent_int8 = AlignedArray<std::int8_t>(static_cast<std::size_t>(panels) * d * kPanelRows);
    w.recurrent_scale = AlignedFloats(static_cast<std::size_t>(panels) * blocks * kPanelRows);
    for (int p = 0; p < panels; ++p)
      for (int b = 0; b < blocks; ++b) {
        const int c0 = b * kInt8Block, c1 = std::min(d, c0 + kInt8Block);
        for (int r = 0; r < kPanelRows; ++r) {
          float top = 0.f;
          for (int c = c0; c < c1; ++c) top = std::max(top, std::fabs(weight(p, r, c)));
          const float scale = top / 127.f;
          w.recurrent_scale.data()[(static_cast<std::size_t>(p) * blocks + b) * kPanelRows + r] = scale;
          for (int c = c0; c < c1; ++c) {
            const float q = scale > 0.f ? std::nearbyint(weight(p, r, c) / scale) : 0.f;
            w.recurrent_int8.data()[(static_cast<std::size_t>(p) * d + c) * kPanelRows + r] =
                static_cast<std::int8_t>(std::clamp(q, -127.f, 127.f));
          }
        }
      }
  }
}

void keep_only_recurrent(Weights& w) {
  if (w.precision != Recurrent::fp32) w.recurrent = AlignedFloats();
  if (w.precision != Recurrent::fp16) w.recurrent_fp16 = AlignedArray<std::uint16_t>();
  if (w.precision != Recurrent::bf16) w.recurrent_bf16 = AlignedArray<std::uint32_t>();
  if (w.precision != Recurrent::int8) {
    w.recurrent_int8 = AlignedArray<std::int8_t>();
    w.recurrent_scale = AlignedFloats();
  }
  if (w.precision == Recurrent::fp32)
    for (AttentionWeights& a : w.attention) a.reminder_fp16 = AlignedArray<std::uint16_t>();
}

double recurrent_pass_bytes(const Weights& w) noexcept {
  switch (w.precision) {
    case Recurrent::fp16: return 2.0 * static_cast<double>(w.recurrent_fp16.size());
    case Recurrent::bf16: return 4.0 * static_cast<double>(w.recurrent_bf16.size());
    case Recurrent::int8: return static_cast<double>(w.recurrent_int8.size()) + 4.0 * static_cast<double>(w.recurrent_scale.size());
    default: return 4.0 * static_cast<double>(w.recurrent.size());
  }
}

void prepare_attention(Weights& w) {
  const int k = w.dims.attention_dim, window = w.dims.context_kernel * w.dims.context_kernel;
  const int centre = window / 2;  // (K/2, K/2) in a K x K window, K odd (3 or 5: the loader)
  for (AttentionWeights& a : w.attention) {
    a.score_rows = AlignedFloats(static_cast<std::size_t>(window) * k);
    float* rows = a.score_rows.data();
    if (window > 0)
      for (int i = 0; i < k; ++i) rows[i] = a.score[i] + a.context(centre, i);
    for (int o = 0, r = 1; o < window; ++o)
      if (o != centre) {
        for (int i = 0; i < k; ++i) rows[static_cast<std::size_t>(r) * k + i] = a.context(o, i);
        ++r;
      }
    const int k8 = (k + 7) / 8 * 8, d = static_cast<int>(a.reminder.cols());
    a.reminder_fp16 = AlignedArray<std::uint16_t>(static_cast<std::size_t>(k8) * d);  // padding rows stay 0
    for (int c = 0; c < d; ++c)
      for (int i = 0; i < k; ++i) a.reminder_fp16.data()[static_cast<std::size_t>(c) * k8 + i] = round_to_fp16(a.reminder(i, c));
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
  for (auto& p : projected_exp_t) p.setOnes(kRegionStride, dims.attention_dim);
  exp_exact.fill(false);
  for (int l = 0; l < kAttentionLayers; ++l)
    query_image[l].setZero(l > 0 ? dims.attention_dim : 0, l > 0 ? kNumRegions : 0);
  answer_image.setZero(kNumTypes, kNumRegions);
}

void Scratch::resize(const ModelDims& dims) {
  const int d = dims.hidden_dim, k = dims.attention_dim;
  const int gate_rows = (4 * d + kPanelRows - 1) / kPanelRows * kPanelRows;
  gates.setZero(gate_rows);
  gate.setZero(d);
  recurrent.setZero(gate_rows);
  h_float.setZero((d + 15) / 16 * 16);
  h.setZero(d);
  c.setZero(d);
  u.setZero(d);
  q.setZero(k);
  exp_q.setZero(k);
  v.setZero(d);
  scores.setZero(kNumRegions);
  attention_sum.setZero(kNumRegions);
  logits.setZero(kNumTypes);
  const int window = dims.context_kernel * dims.context_kernel;
  hidden.setZero(window ? k : 0, window ? kNumRegions : 0);
  context_dots.setZero(window, window ? kNumRegions : 0);
  dots.setZero(kRegionStride, std::max(window, 1));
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
    out.projected_exp_t[l].topRows(kNumRegions) = out.projected_exp[l].transpose();
    if (l > 0) tiled_product(w.attention[l].reminder, out.V, out.query_image[l]);
  }
  tiled_product(w.answer, out.V, out.answer_image);
}

namespace {

// z += W_hh h for a compact W_hh, portably: per panel, float sums over a block of columns added to z in double
// (the SIMD kernels' order of operations, so the kernels agree closely).
void recurrent_compact_generic(const Weights& w, const float* h, double* z) {
  const int d = w.dims.hidden_dim, panels = w.gate_rows / kPanelRows;
  float acc[kPanelRows], widened[kPanelRows];
  if (w.precision == Recurrent::fp16) {
    constexpr int kColumnsPerBlock = 64;
    for (int p = 0; p < panels; ++p) {
      const std::uint16_t* panel = w.recurrent_fp16.data() + static_cast<std::size_t>(p) * d * kPanelRows;
      for (int c0 = 0; c0 < d; c0 += kColumnsPerBlock) {
        std::fill(acc, acc + kPanelRows, 0.f);
        for (int c = c0; c < std::min(d, c0 + kColumnsPerBlock); ++c) {
          const std::uint16_t* col = panel + static_cast<std::size_t>(c) * kPanelRows;
          // Widened without a branch per weight (the loop vectorises): a normal half is its bits moved into
          // float position with the exponent rebiased by 112; a subnormal half (exponent 0) is m x 2^-24.
          for (int r = 0; r < kPanelRows; ++r) {
            const std::uint32_t hb = col[r], magnitude = hb & 0x7fffu;
            const std::uint32_t normal = (magnitude << 13) + 0x38000000u;
            float value;
            std::memcpy(&value, &normal, 4);
            if (magnitude < 0x400u) value = static_cast<float>(magnitude) * (1.0f / 16777216.0f);
            widened[r] = (hb & 0x8000u) ? -value : value;
          }
          for (int r = 0; r < kPanelRows; ++r) acc[r] += widened[r] * h[c];
        }
        for (int r = 0; r < kPanelRows; ++r) z[p * kPanelRows + r] += acc[r];
      }
    }
  } else if (w.precision == Recurrent::bf16) {
    const int pairs = (d + 1) / 2;
    constexpr int kPairsPerBlock = 32;
    for (int p = 0; p < panels; ++p) {
      const std::uint32_t* panel = w.recurrent_bf16.data() + static_cast<std::size_t>(p) * pairs * kPanelRows;
      for (int m0 = 0; m0 < pairs; m0 += kPairsPerBlock) {
        std::fill(acc, acc + kPanelRows, 0.f);
        for (int m = m0; m < std::min(pairs, m0 + kPairsPerBlock); ++m) {
          const float x0 = h[2 * m], x1 = h[2 * m + 1];  // h is padded with a zero for an odd d
          const std::uint32_t* col = panel + static_cast<std::size_t>(m) * kPanelRows;
          for (int r = 0; r < kPanelRows; ++r) {
            const std::uint32_t lo_bits = col[r] << 16, hi_bits = col[r] & 0xffff0000u;
            float lo, hi;
            std::memcpy(&lo, &lo_bits, 4);
            std::memcpy(&hi, &hi_bits, 4);
            acc[r] += lo * x0;
            acc[r] += hi * x1;
          }
        }
        for (int r = 0; r < kPanelRows; ++r) z[p * kPanelRows + r] += acc[r];
      }
    }
  } else {
    const int blocks = (d + kInt8Block - 1) / kInt8Block;
    for (int p = 0; p < panels; ++p) {
      const std::int8_t* panel = w.recurrent_int8.data() + static_cast<std::size_t>(p) * d * kPanelRows;
      for (int b = 0; b < blocks; ++b) {
        std::fill(acc, acc + kPanelRows, 0.f);
        for (int c = b * kInt8Block; c < std::min(d, (b + 1) * kInt8Block); ++c) {
          const std::int8_t* col = panel + static_cast<std::size_t>(c) * kPanelRows;
          for (int r = 0; r < kPanelRows; ++r) acc[r] += static_cast<float>(col[r]) * h[c];
        }
        const float* scale = w.recurrent_scale.data() + (static_cast<std::size_t>(p) * blocks + b) * kPanelRows;
        for (int r = 0; r < kPanelRows; ++r) z[p * kPanelRows + r] += acc[r] * scale[r];
      }
    }
  }
}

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
        s.h_float.head(d) = s.h.cast<float>();
        if (w.precision == Recurrent::fp32) {
          for (int p = 0; p < panels; ++p) {
            const PanelMap panel(w.recurrent.data() + static_cast<std::ptrdiff_t>(p) * kPanelRows * d, kPanelRows, d);
            s.recurrent.segment<kPanelRows>(p * kPanelRows).noalias() = panel * s.h_float.head(d);
          }
          s.gates.head(4 * d) += s.recurrent.head(4 * d).cast<double>();
        } else {
          recurrent_compact_generic(w, s.h_float.data(), s.gates.data());
        }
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
  if (w.kernel == Kernel::avx512)
    avx512::lstm(w, ids, count, s);
  else if (w.kernel == Kernel::avx2)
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
// scores[j] += the K x K window sum of dot(o, j') (window offset o, region j'), zero outside the grid. Each
// region's terms are added in the order dy, dx, as a direct double loop would; the loops run over whole rows of
// valid columns (no test per term), which the compiler vectorises.
template <typename Dot>
void add_window_sums(int kernel, Scratch& s, Dot dot) {
  const int pad = kernel / 2;
  for (int row = 0; row < kGridSize; ++row) {
    float sum[kGridSize] = {};
    for (int dy = 0; dy < kernel; ++dy) {
      const int r = row + dy - pad;
      if (r < 0 || r >= kGridSize) continue;
      for (int dx = 0; dx < kernel; ++dx) {
        const int o = dy * kernel + dx, shift = dx - pad;
        const int first = std::max(0, -shift), last = std::min(kGridSize, kGridSize - shift);
        for (int col = first; col < last; ++col) sum[col] += dot(o, r * kGridSize + col + shift);
      }
    }
    for (int col = 0; col < kGridSize; ++col) s.scores[row * kGridSize + col] += sum[col];
  }
}

void context_scores(const AttentionWeights& a, const FrameFeatures& frame, int layer, int kernel, Scratch& s) {
  for_each_hidden(frame, layer, s, [&](Eigen::Index j, const auto& h) { s.hidden.col(j) = h; });
  s.scores.noalias() = s.hidden.transpose() * a.score;
  s.scores.array() += a.score_bias;
  tiled_product(a.context, s.hidden, s.context_dots);
  add_window_sums(kernel, s, [&](int o, int j) { return s.context_dots(o, j); });
}

// The same on the SIMD kernels, in the exponential form only: (W_P + C_centre) h_j and every other C_o h_j for all
// regions in one pass over h (never stored), vectorised over regions (see AttentionWeights::score_rows). Returns false (nothing written) where that form is not
// exact; the caller then runs context_scores. q is in s.q.
bool context_scores_simd(const Weights& w, const AttentionWeights& a, const FrameFeatures& frame, int layer,
                         Scratch& s) {
  const int k = w.dims.attention_dim, kernel = w.dims.context_kernel;
  if (!frame.exp_exact[layer]) return false;
  if (!avx2::exp_twice(s.q.data(), k, s.exp_q.data())) return false;
  const int rows = kernel * kernel;  // see AttentionWeights::score_rows
  if (w.kernel == Kernel::avx512)
    avx512::attention_dots_exp(frame.projected_exp_t[layer].data(), k, s.exp_q.data(), a.score_rows.data(), rows,
                               s.dots.data());
  else
    avx2::attention_dots_exp(frame.projected_exp_t[layer].data(), k, s.exp_q.data(), a.score_rows.data(), rows,
                             s.dots.data());
  for (int j = 0; j < kNumRegions; ++j) s.scores[j] = s.dots(j, 0) + a.score_bias;
  avx2::window_sums(s.dots.data(), kernel, s.scores.data());
  return true;
}

}  // namespace

void attend(const Weights& w, const FrameFeatures& frame, int layer, int border, float* attention,
            Scratch& s) noexcept {
  const AttentionWeights& a = w.attention[layer];
  const Matrix& projected = frame.projected[layer];
  const int d = w.dims.hidden_dim, k = w.dims.attention_dim;
  const bool simd = w.kernel != Kernel::generic;
  // score_j = W_P tanh(W_I V_j + q) + b_P with q = W_Q u + b_Q: the frame half W_I V was computed by
  // encode_frame, the reminder half q is one GEMV. On the SIMD kernels u = u_0 + V sum stays unformed:
  // q = W_Q u_0 + (W_Q V) sum + b_Q, a [k, d] and a [k, 196] product where forming u would add a [d, 196] one per
  // layer (V: 196 KiB at d = 256, not in L2 after the LSTM has streamed W_hh).
  const bool half = w.precision != Recurrent::fp32 && a.reminder_fp16.size() > 0;
  if (simd) {
    s.q = a.reminder_bias;
    if (half)
      avx2::gemv_fp16(a.reminder_fp16.data(), k, d, (k + 7) / 8 * 8, s.u.data(), s.q.data(), true);
    else
      avx2::gemv(a.reminder.data(), k, d, k, s.u.data(), s.q.data(), true);
    if (layer > 0)
      avx2::gemv(frame.query_image[layer].data(), k, kNumRegions, k, s.attention_sum.data(), s.q.data(), true);
  } else if (half) {
    const int k8 = (k + 7) / 8 * 8;
    s.q = a.reminder_bias;
    for (int c = 0; c < d; ++c)
      for (int i = 0; i < k; ++i) s.q[i] += fp16_to_float(a.reminder_fp16.data()[static_cast<std::size_t>(c) * k8 + i]) * s.u[c];
  } else {
    s.q.noalias() = a.reminder * s.u;
    s.q += a.reminder_bias;
  }
  if (w.dims.context_kernel > 0) {
    if (!simd || !context_scores_simd(w, a, frame, layer, s)) context_scores(a, frame, layer, w.dims.context_kernel, s);
  } else if (simd) {
    if (!frame.exp_exact[layer] ||
        !avx2::attention_scores_exp(frame.projected_exp[layer].data(), k, s.q.data(), a.score.data(), a.score_bias,
                                    s.exp_q.data(), s.scores.data()))
      avx2::attention_scores(projected.data(), k, s.q.data(), a.score.data(), a.score_bias, s.scores.data());
  } else {
    for_each_hidden(frame, layer, s,
                    [&](Eigen::Index j, const auto& h) { s.scores[j] = a.score.dot(h) + a.score_bias; });
  }
  Eigen::Map<Vector> p(attention, kNumRegions);
  p = s.scores;
  if (simd)
    avx2::softmax(attention, kNumRegions);
  else
    softmax(attention, kNumRegions);
  border_filter(attention, border);
  if (simd) {
    if (layer == 0)
      s.attention_sum = p;
    else
      s.attention_sum += p;
  } else {
    s.v.noalias() = frame.V * p;  // u_next = V p + u
    s.u += s.v;
  }
}

void answer(const Weights& w, const FrameFeatures& frame, Scratch& s, float* probabilities) noexcept {
  s.logits.noalias() = w.answer * s.u;
  s.logits += w.answer_bias;
  if (w.kernel != Kernel::generic) s.logits.noalias() += frame.answer_image * s.attention_sum;  // see attend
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

RecurrentProbe probe_recurrent(Weights& w, Recurrent candidate) {
  // splitmix64: the same numbers from every standard library (std::*_distribution is implementation-defined).
  std::uint64_t state = 0x243f6a8885a308d3ull;
  auto next = [&state] {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  };
  auto uniform = [&] { return (static_cast<double>(next() >> 11) + 0.5) * (1.0 / 9007199254740992.0); };
  constexpr int kFrames = 2, kRemindersPerFrame = 32;
  const Recurrent saved = w.precision;
  RecurrentProbe probe;
  FrameFeatures frame;
  frame.resize(w.dims);
  Scratch s;
  s.resize(w.dims);
  std::vector<float> features(kFeatureCount);
  std::vector<std::int32_t> ids;
  std::vector<float> a1(kNumRegions), a2(kNumRegions), b1(kNumRegions), b2(kNumRegions);
  std::array<float, kNumTypes> pa{}, pb{};
  auto run = [&](Recurrent precision, float* p1, float* p2, float* probabilities) {
    w.precision = precision;
    run_lstm(w, ids.data(), static_cast<int>(ids.size()), s);
    attend(w, frame, 0, 0, p1, s);
    attend(w, frame, 1, 0, p2, s);
    answer(w, frame, s, probabilities);
  };
  for (int f = 0; f < kFrames; ++f) {
    // pool5-like: a rectified normal (Box-Muller), half zeros, as the benchmarks' synthetic frames.
    for (float& v : features) {
      const double n = std::sqrt(-2.0 * std::log(uniform())) * std::cos(6.283185307179586 * uniform());
      v = static_cast<float>(std::max(0.0, 2.0 * n));
    }
    encode_frame(w, features.data(), frame);
    for (int r = 0; r < kRemindersPerFrame; ++r) {
      ids.resize(3 + next() % 10);
      for (std::int32_t& id : ids) id = static_cast<std::int32_t>(2 + next() % static_cast<std::uint64_t>(w.dims.vocab_size - 2));
      run(Recurrent::fp32, a1.data(), a2.data(), pa.data());
      run(candidate, b1.data(), b2.data(), pb.data());
      double l1 = 0, l2 = 0;
      for (int j = 0; j < kNumRegions; ++j) {
        l1 += std::fabs(double(a1[j]) - double(b1[j]));
        l2 += std::fabs(double(a2[j]) - double(b2[j]));
      }
      probe.attention_l1 = std::max({probe.attention_l1, l1, l2});
      int ta = 0, tb = 0;
      for (int t = 0; t < kNumTypes; ++t) {
        probe.probability = std::max(probe.probability, std::fabs(double(pa[t]) - double(pb[t])));
        if (pa[t] > pa[ta]) ta = t;
        if (pb[t] > pb[tb]) tb = t;
      }
      probe.type_changes += ta != tb;
      ++probe.reminders;
    }
  }
  w.precision = saved;
  return probe;
}

}  // namespace h2rat::nn
