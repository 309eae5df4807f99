// The AVX2 kernels against the portable ones (src/nn/kernels_avx2.cpp vs the Eigen path in network.cpp) on the
// cases the parity fixture does not reach: sizes that are not multiples of the SIMD widths (every tail loop),
// and attention inputs too large for the exponential form of tanh (|W_I V| or |q| > kExpFormLimit), where the
// AVX2 path must fall back to a full tanh. Skipped on CPUs without AVX2 + FMA.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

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

// R from the model's own float32 tensors, in float64 (what the parity fixture's reference does in PyTorch).
std::vector<double> reference_R(const testing::ModelSpec& spec, const std::vector<std::int32_t>& ids) {
  const int E = spec.dims.embed_dim, d = spec.dims.hidden_dim;
  auto t = [&](const char* name) { return const_cast<testing::ModelSpec&>(spec).find(name)->values; };
  const std::vector<float> emb = t("embedding.weight"), wih = t("lstm.weight_ih_l0"), whh = t("lstm.weight_hh_l0"),
                           bih = t("lstm.bias_ih_l0"), bhh = t("lstm.bias_hh_l0");
  std::vector<double> h(d, 0.0), c(d, 0.0), z(4 * d);
  auto sigmoid = [](double x) { return 1.0 / (1.0 + std::exp(-x)); };
  for (std::int32_t id : ids) {
    for (int r = 0; r < 4 * d; ++r) {
      double sum = double(bih[r]) + double(bhh[r]);
      for (int e = 0; e < E; ++e) sum += double(wih[r * E + e]) * double(emb[id * E + e]);
      for (int j = 0; j < d; ++j) sum += double(whh[r * d + j]) * h[j];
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

std::shared_ptr<const Model> load(const testing::ModelSpec& spec) {
  const std::vector<std::uint8_t> bytes = spec.bytes();
  std::shared_ptr<const Model> model;
  const Status s = Model::load_from_memory(bytes.data(), bytes.size(), model);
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
  nn::answer(w, s, o.probabilities.data());
  return o;
}

// Runs both kernels on the same weights and frame: R against the float64 reference, the rest against each other.
void expect_kernels_agree(const testing::ModelSpec& spec, bool expect_exp_form) {
  if (!nn::avx2::cpu_has_avx2_fma()) GTEST_SKIP() << "this CPU has no AVX2 + FMA";
  const std::shared_ptr<const Model> model = load(spec);
  ASSERT_TRUE(model);
  nn::Weights fast = model->impl().weights, portable = model->impl().weights;
  fast.kernel = nn::Kernel::avx2;
  portable.kernel = nn::Kernel::generic;
  nn::FrameFeatures frame;
  frame.resize(model->dims());
  const std::vector<float> features = testing::random_features(5);
  nn::encode_frame(fast, features.data(), frame);
  EXPECT_EQ(frame.exp_exact[0], expect_exp_form);
  std::vector<std::int32_t> ids;
  for (int t = 0; t < 13; ++t) ids.push_back(2 + (t * 5) % (model->dims().vocab_size - 2));
  const Outputs a = run(fast, frame, ids), b = run(portable, frame, ids);
  const int d = model->dims().hidden_dim;
  const std::vector<double> R = reference_R(spec, ids);
  std::vector<float> R_float(R.begin(), R.end());
  EXPECT_LE(worst_relative(a.R.data(), R_float.data(), d), kTolerance) << "avx2";
  EXPECT_LE(worst_relative(b.R.data(), R_float.data(), d), kTolerance) << "generic";
  EXPECT_LE(worst_relative(a.p1.data(), b.p1.data(), kNumRegions), kCrossTolerance);
  EXPECT_LE(worst_relative(a.p2.data(), b.p2.data(), kNumRegions), kCrossTolerance);
  EXPECT_LE(worst_relative(a.probabilities.data(), b.probabilities.data(), kNumTypes), kCrossTolerance);
}

ModelDims odd_dims() {
  ModelDims d;
  d.vocab_size = 30;
  d.embed_dim = 7;
  d.hidden_dim = 21;     // 4d = 84 gate rows: one full 64-row panel and a padded one; 21 = 2 x 8 + 5 units
  d.attention_dim = 45;  // 32 + 8 + 5: the 4-wide, the 1-wide and the scalar loops
  return d;
}

TEST(Kernels, Avx2MatchesGenericOnOddSizes) { expect_kernels_agree(testing::random_model(odd_dims(), 3), true); }

TEST(Kernels, Avx2MatchesGenericOnTheTrainerSize) {
  ModelDims d;
  d.vocab_size = 40;
  d.embed_dim = 64;
  d.hidden_dim = 256;
  d.attention_dim = 128;
  expect_kernels_agree(testing::random_model(d, 4), true);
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

}  // namespace
}  // namespace h2rat
