// The SIMD kernels (src/nn/kernels_avx2.cpp, kernels_avx512.cpp) against the portable one (the Eigen path in
// network.cpp) on the cases the parity fixture does not reach: sizes that are not multiples of the SIMD widths
// (every tail loop), attention inputs too large for the exponential form of tanh (|W_I V| or |q| >
// kExpFormLimit), where the SIMD path must fall back to a full tanh, and the context attention. And every
// compact form of W_hh (fp16, bf16, int8) on every kernel: R against a float64 LSTM run on the same rounded
// weights (rounded here, independently of the engine's packing), the rest against the portable kernel, and
// how far the answers move from fp32's. Fixed seeds; each SIMD kernel is skipped on a CPU without it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>

#include "api/model_impl.h"
#include "model_builder.h"
#include "nn/kernels.h"
#include "nn/network.h"

namespace h2rat {
namespace {

constexpr double kTolerance = 1e-5;  // the parity tests' relative tolerance, for R against a float64 reference
// The attention maps and probabilities of the two kernels are compared with each other: each is within
// kTolerance of the exact value, so they are within twice that of each other.
constexpr double kCrossTolerance = 2 * kTolerance;
constexpr double kFloor = 1e-7;
// A compact form's R against float64 on the same rounded weights: its products sum in float over 64 or 256 columns
// (kernels_avx2.cpp), 1e-7 or so absolute; rounding the weights moves R by 1e-4 to 1e-2 (CompactRecurrentStaysNearFp32),
// so a wrong weight, column or scale fails this by orders of magnitude.
constexpr double kCompactTolerance = 1e-6;

double worst_absolute(const float* a, const float* b, int n) {
  double w = 0;
  for (int i = 0; i < n; ++i) w = std::max(w, std::fabs(double(a[i]) - double(b[i])));
  return w;
}

// R from the model's own float32 tensors, in float64 (what the parity fixture's reference does in PyTorch).
// W_hh as the compact form holds it, rounded by rules written here (not the engine's): row-major [4d, d] in double.
std::vector<double> rounded_whh(const testing::ModelSpec& spec, Recurrent precision) {
  const std::vector<float>& w = const_cast<testing::ModelSpec&>(spec).find("lstm.weight_hh_l0")->values;
  const int d = spec.dims.hidden_dim;
  std::vector<double> out(w.begin(), w.end());
  if (precision == Recurrent::fp16) {
    for (std::size_t i = 0; i < w.size(); ++i) {
      const std::uint16_t h = testing::float_to_half(w[i]);  // the test helper's own rounding
      const int e = (h >> 10) & 31, m = h & 1023;
      const double v = e == 0 ? std::ldexp(m, -24) : std::ldexp(1024 + m, e - 25);
      out[i] = (h & 0x8000) ? -v : v;
    }
  } else if (precision == Recurrent::bf16) {
    for (std::size_t i = 0; i < w.size(); ++i) {
      // Nearest of the two bf16 neighbours, ties to the even one.
      std::uint32_t bits;
      std::memcpy(&bits, &w[i], 4);
      const std::uint32_t down = bits & 0xffff0000u, up = down + 0x10000u;
      float fd, fu;
      std::memcpy(&fd, &down, 4);
      std::memcpy(&fu, &up, 4);
      const double ed = std::fabs(double(w[i]) - fd), eu = std::fabs(double(fu) - w[i]);
      out[i] = (ed < eu || (ed == eu && ((down >> 16) & 1) == 0)) ? fd : fu;
    }
  } else if (precision == Recurrent::int8) {
    for (int r = 0; r < 4 * d; ++r)
      for (int c0 = 0; c0 < d; c0 += nn::kInt8Block) {
        const int c1 = std::min(d, c0 + nn::kInt8Block);
        float top = 0;
        for (int c = c0; c < c1; ++c) top = std::max(top, std::fabs(w[r * d + c]));
        const float scale = top / 127.f;
        for (int c = c0; c < c1; ++c)
          out[r * d + c] = scale > 0 ? double(std::nearbyint(w[r * d + c] / scale)) * double(scale) : 0.0;
      }
  }
  return out;
}

std::vector<double> reference_R(const testing::ModelSpec& spec, const std::vector<std::int32_t>& ids,
                                Recurrent precision = Recurrent::fp32) {
  const int E = spec.dims.embed_dim, d = spec.dims.hidden_dim;
  auto t = [&](const char* name) { return const_cast<testing::ModelSpec&>(spec).find(name)->values; };
  const std::vector<float> emb = t("embedding.weight"), wih = t("lstm.weight_ih_l0"),
                           bih = t("lstm.bias_ih_l0"), bhh = t("lstm.bias_hh_l0");
  const std::vector<double> whh = rounded_whh(spec, precision);
  std::vector<double> h(d, 0.0), c(d, 0.0), z(4 * d);
  auto sigmoid = [](double x) { return 1.0 / (1.0 + std::exp(-x)); };
  for (std::int32_t id : ids) {
    for (int r = 0; r < 4 * d; ++r) {
      double sum = double(bih[r]) + double(bhh[r]);
      for (int e = 0; e < E; ++e) sum += double(wih[r * E + e]) * double(emb[id * E + e]);
      for (int j = 0; j < d; ++j) sum += whh[r * d + j] * h[j];
      z[r] = sum;
    }
    for (int j = 0; j < d; ++j) {
      c[j] = sigmoid(z[d + j]) * c[j] + sigmoid(z[j]) * std::tanh(z[2 * d + j]);
      h[j] = sigmoid(z[3 * d + j]) * std::tanh(c[j]);
    }
  }
  return h;
}

double worst_relative(const float* a, const float* b, int n) {
  double w = 0;
  int where = 0;
  for (int i = 0; i < n; ++i) {
    const double e = std::fabs(double(a[i]) - double(b[i])) / std::max(std::fabs(double(b[i])), kFloor);
    if (e > w) w = e, where = i;
  }
  if (getenv("H2RAT_KERNEL_TEST_VERBOSE")) std::printf("worst %.3g at %d: %.9g vs %.9g\n", w, where, a[where], b[where]);
  return w;
}

std::shared_ptr<const Model> load(const testing::ModelSpec& spec, Recurrent precision = Recurrent::fp32) {
  const std::vector<std::uint8_t> bytes = spec.bytes();
  std::shared_ptr<const Model> model;
  LoadOptions options;
  options.recurrent = precision;
  const Status s = Model::load_from_memory(bytes.data(), bytes.size(), model, options);
  EXPECT_TRUE(s) << s.message();
  return model;
}

void scale(testing::ModelSpec& spec, const std::string& name, float factor) {
  testing::TensorSpec* t = spec.find(name);
  ASSERT_NE(t, nullptr) << name;
  for (float& v : t->values) v *= factor;
}

struct Outputs {
  std::vector<float> R, p1, p2, probabilities;
};

Outputs run(const nn::Weights& w, const nn::FrameFeatures& frame, const std::vector<std::int32_t>& ids) {
  nn::Scratch s;
  s.resize(w.dims);
  Outputs o;
  o.p1.resize(kNumRegions);
  o.p2.resize(kNumRegions);
  o.probabilities.resize(kNumTypes);
  nn::run_lstm(w, ids.data(), static_cast<int>(ids.size()), s);
  o.R.assign(s.u.data(), s.u.data() + s.u.size());
  nn::attend(w, frame, 0, 0, o.p1.data(), s);
  nn::attend(w, frame, 1, 1, o.p2.data(), s);
  nn::answer(w, frame, s, o.probabilities.data());
  return o;
}

std::vector<nn::Kernel> simd_kernels() {
  std::vector<nn::Kernel> kernels;
  for (nn::Kernel k : {nn::Kernel::avx2, nn::Kernel::avx512})
    if (nn::cpu_supports(k)) kernels.push_back(k);
  return kernels;
}

std::vector<std::int32_t> test_ids(const Model& model) {
  std::vector<std::int32_t> ids;
  for (int t = 0; t < 13; ++t) ids.push_back(2 + (t * 5) % (model.dims().vocab_size - 2));
  return ids;
}

// Runs every SIMD kernel and the portable one on the same weights (W_hh in `precision`) and frame: R against the
// float64 reference on the same rounded weights, the rest against the portable kernel.
void expect_kernels_agree(const testing::ModelSpec& spec, bool expect_exp_form,
                          Recurrent precision = Recurrent::fp32) {
  const std::vector<nn::Kernel> kernels = simd_kernels();
  if (kernels.empty()) GTEST_SKIP() << "this CPU has no AVX2 + FMA";
  const std::shared_ptr<const Model> model = load(spec, precision);
  ASSERT_TRUE(model);
  ASSERT_EQ(model->recurrent(), precision);
  nn::Weights portable = impl_of(*model).weights;
  portable.kernel = nn::Kernel::generic;
  nn::FrameFeatures frame;
  frame.resize(model->dims());
  const std::vector<float> features = testing::random_features(5);
  nn::encode_frame(portable, features.data(), frame);
  EXPECT_EQ(frame.exp_exact[0], expect_exp_form);
  const std::vector<std::int32_t> ids = test_ids(*model);
  const Outputs b = run(portable, frame, ids);
  const int d = model->dims().hidden_dim;
  const std::vector<double> R = reference_R(spec, ids, precision);
  std::vector<float> R_float(R.begin(), R.end());
  auto R_error = [&](const Outputs& o) {
    return precision == Recurrent::fp32 ? worst_relative(o.R.data(), R_float.data(), d) / kTolerance
                                        : worst_absolute(o.R.data(), R_float.data(), d) / kCompactTolerance;
  };
  EXPECT_LE(R_error(b), 1.0) << "generic, in units of the tolerance";
  for (nn::Kernel kernel : kernels) {
    SCOPED_TRACE(nn::kernel_name(kernel));
    nn::Weights fast = impl_of(*model).weights;
    fast.kernel = kernel;
    const Outputs a = run(fast, frame, ids);
    EXPECT_LE(R_error(a), 1.0) << "in units of the tolerance";
    EXPECT_LE(worst_relative(a.p1.data(), b.p1.data(), kNumRegions), kCrossTolerance);
    EXPECT_LE(worst_relative(a.p2.data(), b.p2.data(), kNumRegions), kCrossTolerance);
    EXPECT_LE(worst_relative(a.probabilities.data(), b.probabilities.data(), kNumTypes), kCrossTolerance);
  }
}

ModelDims odd_dims() {
  ModelDims d;
  d.vocab_size = 30;
  d.embed_dim = 7;
  d.hidden_dim = 21;     // 4d = 84 gate rows: one full 64-row panel and a padded one; 21 = 2 x 8 + 5 units
  d.attention_dim = 45;  // 32 + 8 + 5: the 4-wide, the 1-wide and the scalar loops
  return d;
}

TEST(Kernels, SimdMatchesGenericOnOddSizes) { expect_kernels_agree(testing::random_model(odd_dims(), 3), true); }

ModelDims trainer_dims() {
  ModelDims d;
  d.vocab_size = 40;
  d.embed_dim = 64;
  d.hidden_dim = 256;
  d.attention_dim = 128;
  return d;
}

TEST(Kernels, SimdMatchesGenericOnTheTrainerSize) { expect_kernels_agree(testing::random_model(trainer_dims(), 4), true); }

// The context attention (the SIMD kernels' own dot-product kernel) with both window sizes, and the position term.
TEST(Kernels, SimdMatchesGenericWithContext) {
  for (int window : {3, 5}) {
    SCOPED_TRACE(window);
    ModelDims d = odd_dims();
    d.context_kernel = window;
    d.position = 1;
    testing::ModelSpec spec = testing::random_model(d, 11);
    scale(spec, "attention.0.context.weight", 10.f);  // random_model draws C small: make it matter
    scale(spec, "attention.1.context.weight", 10.f);
    expect_kernels_agree(spec, true);
    d = trainer_dims();
    d.context_kernel = window;
    d.position = 1;
    expect_kernels_agree(testing::random_model(d, 12), true);
  }
}

TEST(Kernels, LargeImageProjectionFallsBackToTanhWithContext) {
  ModelDims d = odd_dims();
  d.context_kernel = 3;
  testing::ModelSpec spec = testing::random_model(d, 13);
  scale(spec, "attention.0.image.weight", 60.f);
  expect_kernels_agree(spec, false);
}

// Every compact form on every kernel, on odd sizes (every tail: an odd d pads bf16's last column pair) and on the
// trainer size: R within 1e-5 of float64 on the same rounded weights.
TEST(Kernels, CompactRecurrentMatchesItsReference) {
  for (Recurrent precision : {Recurrent::fp16, Recurrent::bf16, Recurrent::int8}) {
    SCOPED_TRACE(recurrent_name(precision));
    expect_kernels_agree(testing::random_model(odd_dims(), 21), true, precision);
    expect_kernels_agree(testing::random_model(trainer_dims(), 22), true, precision);
    ModelDims d = trainer_dims();
    d.hidden_dim = 200;  // 3 int8 blocks and an 8-column tail, 100 bf16 pairs, 800 gate rows: a padded panel
    d.context_kernel = 3;
    expect_kernels_agree(testing::random_model(d, 23), true, precision);
  }
}

// How far each compact form moves the answers from fp32's, per kernel, on a trainer-size head: a bound that
// fails if the rounding were much coarser than the form says (an int8 scale off by 2x, bf16 truncation...).
TEST(Kernels, CompactRecurrentStaysNearFp32) {
  const testing::ModelSpec spec = testing::random_model(trainer_dims(), 31);
  const std::shared_ptr<const Model> reference = load(spec);
  ASSERT_TRUE(reference);
  const std::vector<std::int32_t> ids = test_ids(*reference);
  std::vector<nn::Kernel> kernels = simd_kernels();
  kernels.push_back(nn::Kernel::generic);
  struct Bound {
    Recurrent precision;
    double R;  // largest |R - R_fp32|
  };
  for (const Bound& bound : {Bound{Recurrent::fp16, 2e-5}, Bound{Recurrent::bf16, 2e-4}, Bound{Recurrent::int8, 5e-4}}) {
    const std::shared_ptr<const Model> model = load(spec, bound.precision);
    ASSERT_TRUE(model);
    for (nn::Kernel kernel : kernels) {
      SCOPED_TRACE(std::string(recurrent_name(bound.precision)) + " " + nn::kernel_name(kernel));
      nn::Weights w = impl_of(*model).weights, w32 = impl_of(*reference).weights;
      w.kernel = w32.kernel = kernel;
      nn::FrameFeatures frame;
      frame.resize(model->dims());
      const std::vector<float> features = testing::random_features(6);
      nn::encode_frame(w32, features.data(), frame);
      const Outputs a = run(w, frame, ids), b = run(w32, frame, ids);
      double dR = 0, moved = 0;
      for (int j = 0; j < model->dims().hidden_dim; ++j) dR = std::max(dR, std::fabs(double(a.R[j]) - b.R[j]));
      for (int j = 0; j < kNumRegions; ++j) moved += std::fabs(double(a.p2[j]) - b.p2[j]);
      if (getenv("H2RAT_KERNEL_TEST_VERBOSE")) std::printf("max |dR| %.3g, attention L1 %.3g\n", dR, moved);
      EXPECT_LE(dR, bound.R);
      EXPECT_GT(dR, 0.0) << "the compact form should round something";
    }
  }
}

TEST(Kernels, LargeImageProjectionFallsBackToTanh) {
  testing::ModelSpec spec = testing::random_model(odd_dims(), 5);
  scale(spec, "attention.0.image.weight", 60.f);  // |W_I V| far beyond kExpFormLimit
  expect_kernels_agree(spec, false);
}

TEST(Kernels, LargeQueryFallsBackToTanh) {
  testing::ModelSpec spec = testing::random_model(odd_dims(), 6);
  scale(spec, "attention.0.reminder.bias", 200.f);  // |q| beyond kExpFormLimit
  scale(spec, "attention.1.reminder.weight", 200.f);
  expect_kernels_agree(spec, true);
}

TEST(Kernels, ExpTwiceMatchesStdExp) {
  if (!nn::avx2::cpu_has_avx2_fma()) GTEST_SKIP() << "this CPU has no AVX2 + FMA";
  std::vector<float> q(77), out(77);
  for (int i = 0; i < 77; ++i) q[i] = -21.5f + 43.f * i / 76.f;
  ASSERT_TRUE(nn::avx2::exp_twice(q.data(), 77, out.data()));
  for (int i = 0; i < 77; ++i) EXPECT_NEAR(out[i] / std::exp(2.0 * q[i]), 1.0, 4e-7) << q[i];
  q[40] = 21.6f;
  EXPECT_FALSE(nn::avx2::exp_twice(q.data(), 77, out.data()));
}

TEST(Kernels, ExpFormScoresEqualTanhScores) {
  if (!nn::avx2::cpu_has_avx2_fma()) GTEST_SKIP() << "this CPU has no AVX2 + FMA";
  const int k = 77;
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-12.f, 12.f);
  std::vector<float> projected(static_cast<std::size_t>(k) * kNumRegions), expo(projected.size()), q(k), w(k);
  for (std::size_t i = 0; i < projected.size(); ++i) {
    projected[i] = u(rng);
    expo[i] = std::exp(2.f * projected[i]);
  }
  for (int i = 0; i < k; ++i) q[i] = u(rng), w[i] = u(rng) / 12.f;
  std::vector<float> exact(kNumRegions), fast(kNumRegions), exp_q(k);
  nn::avx2::attention_scores(projected.data(), k, q.data(), w.data(), 0.25f, exact.data());
  ASSERT_TRUE(nn::avx2::attention_scores_exp(expo.data(), k, q.data(), w.data(), 0.25f, exp_q.data(), fast.data()));
  for (int j = 0; j < kNumRegions; ++j) {
    double reference = 0.25;
    for (int i = 0; i < k; ++i) reference += w[i] * std::tanh(double(projected[j * k + i]) + q[i]);
    EXPECT_NEAR(exact[j], reference, 2e-5) << j;  // sums of 77 terms of |w| <= 1
    EXPECT_NEAR(fast[j], reference, 2e-5) << j;
  }
  q[3] = 30.f;  // beyond kExpFormLimit: refused
  EXPECT_FALSE(nn::avx2::attention_scores_exp(expo.data(), k, q.data(), w.data(), 0.25f, exp_q.data(), fast.data()));
}

// The window sums of the SIMD context path, bit for bit the scalar loop's (same terms, same order, the centre
// offset left to the score row), for window sizes up to 7, with NaN in the padding regions that must not be read
// into a sum.
TEST(Kernels, WindowSumsEqualTheScalarLoop) {
  if (!nn::avx2::cpu_has_avx2_fma()) GTEST_SKIP() << "this CPU has no AVX2 + FMA";
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  for (int kernel : {1, 3, 5, 7}) {
    SCOPED_TRACE(kernel);
    const int window = kernel * kernel, pad = kernel / 2, centre = window / 2;
    std::vector<float> dots(static_cast<std::size_t>(window) * nn::kRegionStride, std::nanf(""));
    for (int o = 0; o < window; ++o)
      for (int j = 0; j < kNumRegions; ++j) dots[static_cast<std::size_t>(o) * nn::kRegionStride + j] = u(rng);
    std::vector<float> fast(kNumRegions), slow(kNumRegions);
    for (int j = 0; j < kNumRegions; ++j) fast[j] = slow[j] = u(rng);
    nn::avx2::window_sums(dots.data(), kernel, fast.data());
    for (int row = 0; row < kGridSize; ++row)
      for (int col = 0; col < kGridSize; ++col) {
        float sum = 0.f;
        for (int dy = 0; dy < kernel; ++dy)
          for (int dx = 0; dx < kernel; ++dx) {
            const int r = row + dy - pad, c = col + dx - pad, o = dy * kernel + dx;
            if (o != centre && r >= 0 && r < kGridSize && c >= 0 && c < kGridSize)
              sum += dots[static_cast<std::size_t>(o < centre ? o + 1 : o) * nn::kRegionStride + r * kGridSize + c];
          }
        slow[row * kGridSize + col] += sum;
      }
    for (int j = 0; j < kNumRegions; ++j) EXPECT_EQ(fast[j], slow[j]) << j;
  }
}

TEST(Kernels, SimdSoftmaxMatchesTheScalarOne) {
  if (!nn::avx2::cpu_has_avx2_fma()) GTEST_SKIP() << "this CPU has no AVX2 + FMA";
  std::mt19937 rng(18);
  std::uniform_real_distribution<float> u(-40.f, 40.f);
  for (int n : {kNumRegions, 4, 13}) {
    std::vector<float> a(n), b;
    for (float& v : a) v = u(rng);
    a[n / 2] = 95.f;  // terms far below the top: e^-135 in float is 0 in either
    b = a;
    nn::softmax(a.data(), n);
    nn::avx2::softmax(b.data(), n);
    for (int i = 0; i < n; ++i) EXPECT_NEAR(b[i], a[i], 1e-7 + 4e-7 * a[i]) << n << " " << i;
  }
}

// The half W_Q product against the same halves widened one by one, in double, on odd sizes (a 64-row block, an
// 8-row block and a scalar tail).
TEST(Kernels, HalfGemvMatchesItsReference) {
  if (!nn::avx2::cpu_has_avx2_fma()) GTEST_SKIP() << "this CPU has no AVX2 + FMA";
  const int rows = 77, cols = 45, lda = 80;
  std::mt19937 rng(19);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<std::uint16_t> A(static_cast<std::size_t>(lda) * cols);
  for (std::uint16_t& h : A) h = testing::float_to_half(u(rng));
  std::vector<float> x(cols), y(rows);
  for (float& v : x) v = u(rng);
  for (float& v : y) v = u(rng);
  std::vector<float> start = y;
  nn::avx2::gemv_fp16(A.data(), rows, cols, lda, x.data(), y.data(), true);
  for (int r = 0; r < rows; ++r) {
    double reference = start[r];
    for (int c = 0; c < cols; ++c) reference += double(nn::fp16_to_float(A[static_cast<std::size_t>(c) * lda + r])) * x[c];
    EXPECT_NEAR(y[r], reference, 2e-6) << r;
  }
}

}  // namespace
}  // namespace h2rat
