// Parity with PyTorch: the fixtures in tests/core/fixtures were written by tools/reference/make_reference.py
// (nn.Embedding, nn.LSTM, nn.Linear; values in float64 from the stored float32 weights and float16 features).
// Every value of R, both attention maps and the probabilities must match to a relative error of 1e-5, where
//   relative error = |engine - reference| / max(|reference|, kAbsoluteFloor),
// the floor only keeping exact zeros (the border ring) and values below 1e-7 from dividing by ~0.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "api/model_impl.h"
#include "io/safetensors.h"

namespace h2rat {
namespace {

constexpr double kTolerance = 1e-5;
constexpr double kAbsoluteFloor = 1e-7;

// H2RAT_PARITY_FIXTURES names another fixture directory: ctest runs this suite a second time on
// fixtures/context (a model with the optional context and position terms, make_reference.py --variant context).
const std::string kFixtures = [] {
  const char* dir = std::getenv("H2RAT_PARITY_FIXTURES");
  return dir && *dir ? std::string(dir) + "/" : std::string(H2RAT_TEST_DIR) + "/fixtures/";
}();

double relative_error(double engine, double reference) {
  return std::fabs(engine - reference) / std::max(std::fabs(reference), kAbsoluteFloor);
}

class Parity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::ifstream in(kFixtures + "reference_outputs.json");
    ASSERT_TRUE(in) << "missing " << kFixtures << "reference_outputs.json";
    reference_ = new nlohmann::json(nlohmann::json::parse(in));
    model_ = new std::shared_ptr<const Model>();
    // fp32 W_hh: parity with the float64 PyTorch reference is the float32 path's promise (the compact forms are
    // checked against fp32 in core_kernels and model_regression).
    LoadOptions options;
    options.recurrent = Recurrent::fp32;
    const Status s = Model::load(kFixtures + reference_->at("model").get<std::string>(), *model_, options);
    ASSERT_TRUE(s) << s.message();
    frames_ = new io::TensorFile();
    const Status f = io::read_safetensors(kFixtures + reference_->at("features").get<std::string>(), *frames_);
    ASSERT_TRUE(f) << f.message();
  }
  static void TearDownTestSuite() {
    delete reference_;
    delete model_;
    delete frames_;
  }
  // Largest relative error of a vector, and where.
  static double worst(const float* engine, const nlohmann::json& reference, int n, int* where = nullptr) {
    EXPECT_EQ(static_cast<int>(reference.size()), n);
    double w = 0;
    for (int i = 0; i < n && i < static_cast<int>(reference.size()); ++i) {
      const double e = relative_error(engine[i], reference[i].get<double>());
      if (e > w || std::isnan(e)) {
        w = std::isnan(e) ? INFINITY : e;
        if (where) *where = i;
      }
    }
    return w;
  }
  static nlohmann::json* reference_;
  static std::shared_ptr<const Model>* model_;
  static io::TensorFile* frames_;
};
nlohmann::json* Parity::reference_ = nullptr;
std::shared_ptr<const Model>* Parity::model_ = nullptr;
io::TensorFile* Parity::frames_ = nullptr;

TEST_F(Parity, ModelMatchesTheReferenceDims) {
  const ModelDims& d = (*model_)->dims();
  const nlohmann::json& r = reference_->at("dims");
  EXPECT_EQ(d.vocab_size, r.at("vocab_size").get<int>());
  EXPECT_EQ(d.embed_dim, r.at("embed_dim").get<int>());
  EXPECT_EQ(d.hidden_dim, r.at("hidden_dim").get<int>());
  EXPECT_EQ(d.attention_dim, r.at("attention_dim").get<int>());
  EXPECT_EQ(d.context_kernel, r.value("context_kernel", 0));
  EXPECT_EQ(d.position, r.value("position", 0));
  EXPECT_EQ((*model_)->default_border(), reference_->at("default_border").get<int>());
  EXPECT_EQ((*model_)->metadata("h2rat_reference.tool"), "tools/reference/make_reference.py");
}

TEST_F(Parity, EveryCaseMatchesPyTorch) {
  const io::Tensor* frames = frames_->find("frames");
  ASSERT_NE(frames, nullptr);
  ASSERT_EQ(frames->shape, (std::vector<std::int64_t>{3, kNumRegions, kFeatureChannels}));
  const std::shared_ptr<const Model>& model = *model_;
  Workspace ws(model);
  double worst_r = 0, worst_a1 = 0, worst_a2 = 0, worst_p = 0;
  int checked = 0;
  for (const nlohmann::json& c : reference_->at("cases")) {
    const std::string reminder = c.at("reminder").get<std::string>();
    SCOPED_TRACE(reminder);
    const int frame_index = c.at("frame").get<int>();
    EncodedFrame frame(model);
    Status s = ws.encode(frames->values.data() + static_cast<std::size_t>(frame_index) * kFeatureCount,
                         kFeatureCount, frame);
    ASSERT_TRUE(s) << s.message();
    if (!c.at("region_entity").is_null())
      for (int r = 0; r < kNumRegions; ++r) frame.region_entity[r] = c.at("region_entity")[r].get<std::int16_t>();
    AssessOptions options;
    options.border = c.at("border_option").get<int>();
    Assessment a;
    s = ws.assess(frame, reminder, a, options);
    ASSERT_TRUE(s) << s.message();

    // Tokens and ids, exactly.
    const nlohmann::json& tokens = c.at("tokens");
    ASSERT_EQ(a.token_count, static_cast<int>(tokens.size()));
    for (int t = 0; t < a.token_count; ++t) {
      EXPECT_EQ(std::string(a.tokens[t].text), tokens[t].get<std::string>());
      EXPECT_EQ(a.tokens[t].id, c.at("ids")[t].get<int>());
      EXPECT_EQ(a.tokens[t].unknown, a.tokens[t].id == 1);
    }
    EXPECT_EQ(a.unknown_count, c.at("unknown_count").get<int>());
    EXPECT_EQ(a.truncated, c.at("truncated").get<bool>());
    EXPECT_EQ(a.border, c.at("border").get<int>());

    // R: the same LSTM code assess() runs, on the assessment's ids.
    nn::Scratch scratch;
    scratch.resize(model->dims());
    std::vector<std::int32_t> ids;
    for (int t = 0; t < a.token_count; ++t) ids.push_back(a.tokens[t].id);
    nn::run_lstm(impl_of(*model).weights, ids.data(), a.token_count, scratch);
    const double r = worst(scratch.u.data(), c.at("R"), model->dims().hidden_dim);
    int where1 = -1, where2 = -1;
    const double a1 = worst(a.attention_layer1.data(), c.at("attention1"), kNumRegions, &where1);
    const double a2 = worst(a.attention.data(), c.at("attention2"), kNumRegions, &where2);
    const double p = worst(a.probabilities.data(), c.at("probabilities"), kNumTypes);
    EXPECT_LE(r, kTolerance);
    EXPECT_LE(a1, kTolerance) << "region " << where1;
    EXPECT_LE(a2, kTolerance) << "region " << where2;
    EXPECT_LE(p, kTolerance);
    worst_r = std::max(worst_r, r);
    worst_a1 = std::max(worst_a1, a1);
    worst_a2 = std::max(worst_a2, a2);
    worst_p = std::max(worst_p, p);

    // The discrete answers.
    EXPECT_STREQ(type_name(a.type), c.at("type").get<std::string>().c_str());
    EXPECT_EQ(a.attended_entity, c.at("attended_entity").get<int>());
    EXPECT_EQ(a.correction, c.at("correction").get<int>());
    EXPECT_LE(relative_error(a.correction_probability, c.at("correction_probability").get<double>()), kTolerance);
    ++checked;
  }
  EXPECT_GE(checked, 10);
  std::printf("worst relative error over %d cases: R %.2e, attention1 %.2e, attention2 %.2e, probabilities %.2e\n",
              checked, worst_r, worst_a1, worst_a2, worst_p);
}

}  // namespace
}  // namespace h2rat
