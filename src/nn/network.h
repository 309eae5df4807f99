// The H2R-AT head in Eigen: image projection, the reminder LSTM, two stacked attention layers and the answer
// softmax (the paper's equations 1-13; docs/model-format.md names every weight). Everything here works on
// buffers sized once (Weights at load, FrameFeatures and Scratch per frame/workspace): the functions called
// per reminder allocate nothing, which the allocation test in tests/core checks.
#pragma once

#include <array>
#include <cstddef>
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

// Which implementation of the reminder path runs: chosen once per process from the CPU (cpu_kernel()), stored in
// the Weights, and tested with a plain branch per reminder (no virtual call, no function pointer per token).
enum class Kernel : std::uint8_t {
  generic,  // portable C++/Eigen (SSE2 on x86-64): any CPU
  avx2,     // AVX2 + FMA intrinsics (kernels_avx2.cpp), compiled for that ISA whatever the build flags
  avx512,   // AVX-512 F/BW/VL/DQ intrinsics (kernels_avx512.cpp) for the recurrent products, the LSTM cell and
            // the context attention; the AVX2 functions for the rest
};
// The widest kernel this CPU runs: avx512, else avx2 (AVX2 + FMA), else generic. H2RAT_NN_KERNEL=generic or
// avx2 in the environment caps it (to compare the kernels on one machine, or to rule the wider ones out when
// chasing a bug); a kernel the CPU lacks is never chosen, whatever the variable says.
Kernel cpu_kernel() noexcept;
const char* kernel_name(Kernel kernel) noexcept;
bool cpu_supports(Kernel kernel) noexcept;

// An array on 64-byte (cache-line) boundaries, zero-initialised and copyable, for weights the SIMD kernels stream.
template <typename T>
class AlignedArray {
 public:
  AlignedArray() = default;
  explicit AlignedArray(std::size_t n);
  AlignedArray(const AlignedArray& other);
  AlignedArray& operator=(const AlignedArray& other);
  AlignedArray(AlignedArray&& other) noexcept;
  AlignedArray& operator=(AlignedArray&& other) noexcept;
  ~AlignedArray();
  T* data() noexcept { return data_; }
  const T* data() const noexcept { return data_; }
  std::size_t size() const noexcept { return size_; }

 private:
  T* data_ = nullptr;
  std::size_t size_ = 0;
};
using AlignedFloats = AlignedArray<float>;
extern template class AlignedArray<float>;
extern template class AlignedArray<std::uint16_t>;
extern template class AlignedArray<std::uint32_t>;
extern template class AlignedArray<std::int8_t>;

struct AttentionWeights {
  Matrix image;           // W_I [k, d]: applied to V once per frame (no bias)
  Matrix reminder;        // W_Q [k, d]
  Vector reminder_bias;   // b_Q [k]
  Vector score;           // W_P [k] (the single row of the [1, k] weight)
  float score_bias = 0;   // b_P; a constant shift of every region's score, kept for exact parity
  // Optional (ModelDims::position, context_kernel); empty when the model has no such term.
  Matrix position;        // P [k, 196], added to W_I V once per frame (free per reminder)
  Matrix context;         // C [K*K, k]: row a*K + b weighs h of the region (row + a - K/2, col + b - K/2)
  // What the SIMD context kernels multiply h by, row-major [K*K, k]: row 0 is W_P + C_c (the window's centre
  // offset c = (K/2, K/2) always reads the region's own h, so it folds into the score row: one row of k * 196
  // multiply-adds fewer per layer), then C_o for every other offset o in order. Empty without a context term.
  AlignedFloats score_rows;
  // W_Q in IEEE half, column-major with each column padded to a multiple of 8 rows: what q = W_Q u + b_Q reads
  // when W_hh is compact (Weights::precision), so the attention's largest weights also take half the bytes; made
  // by prepare_attention, freed by keep_only_recurrent for fp32.
  AlignedArray<std::uint16_t> reminder_fp16;
};


// W_hh is stored in panels of kPanelRows gate rows: panel p holds rows [p R, p R + R) as d consecutive
// columns of R floats, so one panel's product with h is a stream of contiguous loads into R / 8 AVX
// accumulators. The 4d gate rows are padded with zero rows to a multiple of R.
constexpr int kPanelRows = 64;

// The compact forms of W_hh (Weights::precision; h2rat::Recurrent names them in the API), made at load from the
// file's float32 weights, in the same 64-row panels and with float32 products (h in float, float
// accumulators added to z in double every block of columns; the SIMD kernels then run the element-wise step in
// float, and attend reads W_Q in half: a compact form's answers are held to fp32's by the load-time probe, not
// by the fp32 path's parity):
//   fp16  each weight rounded to IEEE half (to nearest, ties to even), kPanelRows halves per column; widened by
//         the F16C conversion instruction. Half the bytes, 8x the precision of bf16 (10 mantissa bits, not 7)
//         for weights above 6e-5 (below, subnormal halves keep an absolute error under 3e-8).
//   bf16  each weight rounded to bfloat16 (to nearest, ties to even). Panel p holds, per pair of columns
//         (2m, 2m + 1), kPanelRows 32-bit words: the low half is row r's weight in column 2m, the high half in
//         column 2m + 1. A weight is then a float with one AND (high) or one shift (low): no conversion
//         instruction. An odd d gets a zero last column. Half the bytes of float32.
//   int8  each weight q = round(w / s) in [-127, 127] with one scale s = max |w| / 127 per row and block of
//         kInt8Block columns (the row's largest weight of the block keeps full 8-bit resolution). Panel p holds
//         kPanelRows bytes per column; its scales are in Weights::recurrent_scale. A quarter of the bytes (plus 1/16
//         for the scales at kInt8Block = 64).
constexpr int kInt8Block = 64;

struct Weights {
  ModelDims dims;
  Kernel kernel = cpu_kernel();
  // P = W_ih E^T + b_ih + b_hh, [4d, V], double. The LSTM input is always an embedding row, so its input
  // projection (a 4d x E GEMV per token, or one 4d x E x T GEMM per reminder) is a column lookup in this
  // table made at load time; a step then costs only W_hh h. Memory: 32 d V bytes (8 MiB for d = 256,
  // V = 1000); a reminder reads only its own T columns.
  //
  // Precision: W_hh h runs in float32 (the weights are float32 in the file, h is rounded to float for the
  // product, float accumulation): it is nearly all of the reminder path's FLOPs and reads 4 d^2 weights per
  // word, so its precision sets the speed. Everything else of the recurrence runs in double (z = P[:, id] +
  // W_hh h, the gates, c and h): float there is what breaks parity with the float64 reference, and the
  // element-wise part is O(d) per word against the product's O(d^2), so double costs little. The errors of
  // each choice are in docs/benchmarks.md ("reminder path").
  MatrixD input_table;
  // W_hh [4d, d] in panels (see kPanelRows); gate blocks i, f, g, o (PyTorch). Only the panels of `precision`
  // are kept once a model is loaded (the others are empty); the load-time tables below are made from the
  // float32 panels before they go.
  Recurrent precision = Recurrent::fp32;  // never Recurrent::automatic
  AlignedFloats recurrent;                          // fp32
  AlignedArray<std::uint16_t> recurrent_fp16;       // fp16
  AlignedArray<std::uint32_t> recurrent_bf16;       // bf16 column pairs
  AlignedArray<std::int8_t> recurrent_int8;         // int8 weights
  AlignedFloats recurrent_scale;                    // int8 scales [panel][block][kPanelRows]
  // The LSTM state after the first word, per vocabulary word: h = c = 0 before it, so h_1, c_1 and the
  // recurrent half of the second word's gates, W_hh h_1, depend on that word alone. Column `id` holds
  // [h_1 (d), c_1 (d), W_hh h_1 (4d)] in double (the product exact rather than float32), so a reminder starts
  // at its second word with z = P[:, id_2] + W_hh h_1 ready: one W_hh pass (a whole 4 d^2 weight read)
  // and one element-wise step fewer per reminder. Memory 48 d V bytes; built only when that is at most
  // kMaxFirstWordTableBytes (empty otherwise, and the LSTM starts from h = 0 as usual).
  MatrixD first_word;
  int gate_rows = 0;        // 4d padded to a multiple of kPanelRows
  Matrix image_proj;      // W_i [d, 512]
  Vector image_bias;      // b_i [d]
  std::array<AttentionWeights, kAttentionLayers> attention;
  Matrix answer;          // W_u [4, d]
  Vector answer_bias;     // b_u [4]
};

// Packs the row-major PyTorch W_hh [4d, d] into w.recurrent's panels (w.dims must be set).
void pack_recurrent(const float* weight_hh, Weights& w);
// Makes the fp16, bf16 or int8 panels from w.recurrent (which stays); does not change w.precision.
void pack_compact_recurrent(Weights& w, Recurrent precision);
// Frees the panels of every precision but w.precision (and the half W_Q for fp32).
void keep_only_recurrent(Weights& w);
// An IEEE half's value (the portable kernel's widening of the fp16 panels).
float fp16_to_float(std::uint16_t half) noexcept;
// Weight bytes one W_hh pass reads in w.precision (scales included).
double recurrent_pass_bytes(const Weights& w) noexcept;

// How a compact precision's answers differ from fp32's (w.precision and its panels must be there: both are
// kept while auto chooses). Seeded: two synthetic pool5-like frames and 64 reminders of 3 to 12 words drawn
// from the whole vocabulary, the same for every model and machine.
struct RecurrentProbe {
  int reminders = 0;
  int type_changes = 0;          // argmax type differs from fp32's
  double attention_l1 = 0;       // the largest L1 distance over the 196 regions, either layer
  double probability = 0;        // the largest |p - p_fp32| of a type
};
RecurrentProbe probe_recurrent(Weights& w, Recurrent candidate);

constexpr double kMaxFirstWordTableBytes = 64.0 * 1024 * 1024;
// Builds w.first_word from w.input_table and w.recurrent (call after both), or leaves it empty when it would
// exceed kMaxFirstWordTableBytes.
void build_first_word_table(Weights& w);

// Fills each layer's score_rows and reminder_fp16 from its weights (call after they are set).
void prepare_attention(Weights& w);

// Builds the input table from the row-major PyTorch tensors embedding [V, E], W_ih [4d, E], b_ih, b_hh [4d].
// Accumulates in double so the table is the correctly rounded value of each column.
void build_input_table(const float* embedding, const float* weight_ih, const float* bias_ih,
                       const float* bias_hh, Weights& w);

// Everything that depends only on the frame.
struct FrameFeatures {
  Matrix V;                                             // [d, 196], column j = region j
  std::array<Matrix, kAttentionLayers> projected;       // W_I^l V, [k, 196]
  // e^(2 W_I^l V), [k, 196]: with e^(2q) per reminder, tanh(W_I V + q) = (X - 1) / (X + 1), X = their product,
  // one multiply per element instead of a whole tanh (the AVX2 kernel's form; see attend). Exact (to float
  // rounding) only while |W_I V| <= kExpFormLimit, which exp_exact says per layer; otherwise the kernel
  // uses projected and a full tanh.
  std::array<Matrix, kAttentionLayers> projected_exp;
  // The same transposed, [kRegionStride, k]: column i holds e^(2 W_I V) of feature i for every region, padded
  // with ones (finite; the padded regions' results are never read), for the SIMD kernels that vectorise over regions (context attention).
  std::array<Matrix, kAttentionLayers> projected_exp_t;
  std::array<bool, kAttentionLayers> exp_exact{};
  // The SIMD kernels never form u_l = u_0 + V (p_0 + ... + p_(l-1)) (see attend): W_Q^l V [k, 196] for l >= 1
  // (entry 0 stays empty) and W_u V [4, 196] turn the V-sized products per layer into these smaller ones.
  std::array<Matrix, kAttentionLayers> query_image;
  Matrix answer_image;
  void resize(const ModelDims& dims);
};

// The 196 regions padded to a multiple of 16 floats (one AVX-512 vector).
constexpr int kRegionStride = 208;

// |W_I V| and |q| up to this keep e^(2 W_I V) e^(2q) <= e^86 < FLT_MAX and >= e^-86 > FLT_MIN.
constexpr float kExpFormLimit = 21.5f;

// Per-workspace buffers for one reminder.
struct Scratch {
  VectorD gates, h, c;    // LSTM: z [4d padded to Weights::gate_rows], h, c [d]; R = h after the last token
  VectorD gate;           // [d], one activated gate at a time
  Vector recurrent;       // W_hh h in float, [gate_rows]
  Vector h_float;         // h rounded to float, the product's input [d, padded with zeros to a multiple of 16]
  Vector u, q, v;         // attention query [d], W_Q u + b_Q [k], attended image vector [d]
  Vector exp_q;           // e^(2q) [k]
  Vector scores;          // [196]
  Vector attention_sum;   // SIMD kernels: p_0 + ... + p_l of the layers attended so far [196] (see attend)
  Vector logits;          // [4]
  Matrix hidden;          // h of every region [k, 196], kept only for a context term (else empty)
  Matrix context_dots;    // C h [K*K, 196]: each window offset's weights against each region's h
  Matrix dots;            // SIMD kernels: [kRegionStride, K*K], column r = score_rows row r times h_j
  void resize(const ModelDims& dims);
};

// V = tanh(W_i F + b_i) and W_I^l V. `features` is kFeatureCount floats, region-major.
void encode_frame(const Weights& w, const float* features, FrameFeatures& out) noexcept;

// Runs the LSTM over `count` >= 1 token ids (each < vocab_size) from h = c = 0; R is left in s.h and, as
// float, in s.u (the first attention layer's query u0 = R).
void run_lstm(const Weights& w, const std::int32_t* ids, int count, Scratch& s) noexcept;

// One attention layer (call for layers 0, 1, ... in order, after run_lstm): writes the (border-filtered)
// distribution over the regions to `attention`. The query is u_l = u_0 + V (p_0 + ... + p_(l-1)) (u_0 = R, the
// paper's v + u per layer). The portable kernel keeps u_l in s.u; the SIMD kernels leave u_0 there and keep the sum
// of the p in s.attention_sum, reading W_Q^l V and W_u V from the frame instead of V (half the bytes per layer).
void attend(const Weights& w, const FrameFeatures& frame, int layer, int border, float* attention,
            Scratch& s) noexcept;

// softmax(W_u u + b_u) into probabilities[4], u the query after the last layer.
void answer(const Weights& w, const FrameFeatures& frame, Scratch& s, float* probabilities) noexcept;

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
