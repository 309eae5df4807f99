// The AVX2 kernels against the portable ones (src/nn/kernels_avx2.cpp vs the Eigen path in network.cpp) on the
// cases the parity fixture does not reach: sizes that are not multiples of the SIMD widths (every tail loop),
// and attention inputs too large for the exponential form of tanh (|W_I V| or |q| > kExpFormLimit), where the
// AVX2 path must fall back to a full tanh. Skipped on CPUs without AVX2 + FMA.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "api/model_impl.h"
#include "model_builder.h"
#include "nn/kernels.h"
#include "nn/network.h"

namespace h2rat {
namespace {

constexpr double kTolerance = 1e-5;  // the parity tests' relative tolerance
constexpr double kFloor = 1e-7;

double worst_relative(const float* a, const float* b, int n) {
  double w = 0;
  for (int i = 0; i < n; ++i)
    w = std::max(w, std::fabs(double(a[i]) - double(b[i])) / std::max(std::fabs(double(b[i])), kFloor));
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

// Runs both kernels on the same weights and frame and compares every output.
void expect_kernels_agree(const std::shared_ptr<const Model>& model, bool expect_exp_form) {
  if (!nn::avx2::cpu_has_avx2_fma()) GTEST_SKIP() << "this CPU has no AVX2 + FMA";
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
  EXPECT_LE(worst_relative(a.R.data(), b.R.data(), d), kTolerance);
  EXPECT_LE(worst_relative(a.p1.data(), b.p1.data(), kNumRegions), kTolerance);
  EXPECT_LE(worst_relative(a.p2.data(), b.p2.data(), kNumRegions), kTolerance);
  EXPECT_LE(worst_relative(a.probabilities.data(), b.probabilities.data(), kNumTypes), kTolerance);
}

ModelDims odd_dims() {
  ModelDims d;
  d.vocab_size = 30;
  d.embed_dim = 7;
  d.hidden_dim = 21;     // 4d = 84 gate rows: one full 64-row panel and a padded one; 21 = 2 x 8 + 5 units
  d.attention_dim = 45;  // 32 + 8 + 5: the 4-wide, the 1-wide and the scalar loops
  return d;
}

TEST(Kernels, Avx2MatchesGenericOnOddSizes) { expect_kernels_agree(load(testing::random_model(odd_dims(), 3)), true); }

TEST(Kernels, Avx2MatchesGenericOnTheTrainerSize) {
  ModelDims d;
  d.vocab_size = 40;
  d.embed_dim = 64;
  d.hidden_dim = 256;
  d.attention_dim = 128;
  expect_kernels_agree(load(testing::random_model(d, 4)), true);
}

TEST(Kernels, LargeImageProjectionFallsBackToTanh) {
  testing::ModelSpec spec = testing::random_model(odd_dims(), 5);
  scale(spec, "attention.0.image.weight", 60.f);  // |W_I V| far beyond kExpFormLimit
  expect_kernels_agree(load(spec), false);
}

TEST(Kernels, LargeQueryFallsBackToTanh) {
  testing::ModelSpec spec = testing::random_model(odd_dims(), 6);
  scale(spec, "attention.0.reminder.bias", 200.f);  // |q| beyond kExpFormLimit
  scale(spec, "attention.1.reminder.weight", 200.f);
  expect_kernels_agree(load(spec), true);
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
