// Model loading: a valid file loads; each malformed model file gives its own specific error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "model_builder.h"

namespace h2rat {
namespace {

using testing::ModelSpec;
using testing::random_model;
using testing::small_dims;

Status load(const ModelSpec& spec, std::shared_ptr<const Model>* out = nullptr) {
  const std::vector<std::uint8_t> bytes = spec.bytes();
  std::shared_ptr<const Model> local;
  return Model::load_from_memory(bytes.data(), bytes.size(), out ? *out : local);
}

void expect_error(const Status& s, StatusCode code, const std::string& needle) {
  EXPECT_EQ(s.code(), code) << s.message();
  EXPECT_NE(std::string(s.message()).find(needle), std::string::npos) << "message: " << s.message();
}

void expect_bad_model(const ModelSpec& spec, const std::string& needle) {
  std::shared_ptr<const Model> model;
  expect_error(load(spec, &model), StatusCode::bad_model, needle);
  EXPECT_EQ(model, nullptr);
}

TEST(Model, LoadsAValidFile) {
  ModelSpec spec = random_model(small_dims());
  spec.metadata["h2rat.border"] = "2";
  spec.metadata["h2rat.max_tokens"] = "16";
  spec.metadata["model_card"] = "https://example.org/card";
  std::shared_ptr<const Model> model;
  const Status s = load(spec, &model);
  ASSERT_TRUE(s) << s.message();
  EXPECT_EQ(model->dims().vocab_size, 12);
  EXPECT_EQ(model->dims().embed_dim, 8);
  EXPECT_EQ(model->dims().hidden_dim, 16);
  EXPECT_EQ(model->dims().attention_dim, 12);
  EXPECT_EQ(model->max_tokens(), 16) << "the file's h2rat.max_tokens";
  EXPECT_EQ(model->default_border(), 2);
  EXPECT_EQ(model->trunk_sha256(), std::string(64, 'a'));
  EXPECT_EQ(model->vocabulary().size(), 12u);
  EXPECT_EQ(model->token_id("qa"), 2);
  EXPECT_EQ(model->token_id("qb"), 3);
  EXPECT_EQ(model->token_id("nothere"), 1);
  EXPECT_EQ(model->metadata("model_card"), "https://example.org/card");
  EXPECT_EQ(model->metadata("absent"), "");
  EXPECT_TRUE(model->corrections().empty());
  EXPECT_TRUE(model->entities().empty());
}

TEST(Model, LoadsHalfPrecisionAndBFloat16Weights) {
  ModelSpec spec = random_model(small_dims());
  for (auto& t : spec.tensors) t.dtype = "F16";
  spec.find("answer.weight")->dtype = "BF16";
  EXPECT_TRUE(load(spec));
}

TEST(Model, LoadsFromAFileAndReportsMissingFiles) {
  const std::string path = (std::filesystem::temp_directory_path() / "h2rat_model_test.safetensors").string();
  const std::vector<std::uint8_t> bytes = random_model(small_dims()).bytes();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  std::fwrite(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
  std::shared_ptr<const Model> model;
  EXPECT_TRUE(Model::load(path, model));
  EXPECT_NE(model, nullptr);
  std::filesystem::remove(path);
  expect_error(Model::load(path, model), StatusCode::not_found, "does not exist");
}

TEST(Model, TruncatedFile) {
  std::vector<std::uint8_t> bytes = random_model(small_dims()).bytes();
  bytes.resize(bytes.size() - 10);
  std::shared_ptr<const Model> model;
  expect_error(Model::load_from_memory(bytes.data(), bytes.size(), model), StatusCode::bad_model_file,
               "truncated");
}

TEST(Model, MissingTensor) {
  ModelSpec spec = random_model(small_dims());
  spec.erase("attention.1.score.bias");
  expect_bad_model(spec, "tensor 'attention.1.score.bias' is missing");
}

TEST(Model, UnexpectedTensor) {
  ModelSpec spec = random_model(small_dims());
  spec.tensors.push_back({"attention.2.score.bias", {1}, {0.f}});
  expect_bad_model(spec, "unexpected tensor 'attention.2.score.bias'");
}

TEST(Model, WrongShapes) {
  ModelSpec spec = random_model(small_dims());
  spec.find("lstm.weight_hh_l0")->shape = {16, 64};  // transposed
  expect_bad_model(spec, "tensor 'lstm.weight_hh_l0' has shape [16,64], expected [64,16]");
  spec = random_model(small_dims());
  spec.find("image_proj.weight")->shape = {16 * 512};
  expect_bad_model(spec, "tensor 'image_proj.weight' has shape [8192], expected [16,512]");
}

TEST(Model, NonFiniteWeights) {
  ModelSpec spec = random_model(small_dims());
  spec.find("answer.bias")->values[2] = std::numeric_limits<float>::quiet_NaN();
  expect_bad_model(spec, "tensor 'answer.bias' has a non-finite value (nan) at index 2");
  spec = random_model(small_dims());
  spec.find("embedding.weight")->values[5] = std::numeric_limits<float>::infinity();
  expect_bad_model(spec, "tensor 'embedding.weight' has a non-finite value (inf) at index 5");
  spec = random_model(small_dims());
  spec.find("lstm.bias_hh_l0")->values[0] = 1e6f;  // finite in F32, infinite once stored as F16
  spec.find("lstm.bias_hh_l0")->dtype = "F16";
  expect_bad_model(spec, "tensor 'lstm.bias_hh_l0' has a non-finite value (inf) at index 0");
}

// Finite but huge weights (a fuzzer's find: answer.weight 1.7e38) would overflow float in the products and
// answer NaN; the loader refuses them, and encode refuses features of the same kind.
TEST(Model, WeightsAndFeaturesBeyondFloatsSafeRangeAreRefused) {
  ModelSpec spec = random_model(small_dims());
  spec.find("answer.weight")->values[3] = 1.7e38f;
  expect_bad_model(spec, "tensor 'answer.weight' has the value 1.7e+38 at index 3, beyond the 1e+06");
  spec = random_model(small_dims());
  spec.find("image_proj.weight")->values[7] = -2e6f;
  expect_bad_model(spec, "tensor 'image_proj.weight' has the value -2e+06 at index 7");
  spec = random_model(small_dims());
  spec.find("image_proj.weight")->values[7] = 1e6f;  // the bound itself is allowed
  std::shared_ptr<const Model> model;
  ASSERT_TRUE(load(spec, &model)) << load(spec).message();

  Workspace ws(model);
  EncodedFrame frame(model);
  std::vector<float> features(kFeatureCount, 0.5f);
  features[513] = 3e30f;
  const Status s = ws.encode(features.data(), features.size(), frame);
  EXPECT_EQ(s.code(), StatusCode::invalid_argument);
  EXPECT_NE(std::string(s.message()).find("feature 513 (region 1, channel 1) is 3e+30, beyond the 1e+06"),
            std::string::npos) << s.message();
  features[513] = 1e6f;
  EXPECT_TRUE(ws.encode(features.data(), features.size(), frame)) << "the bound itself is allowed";
}

TEST(Model, Vocabulary) {
  ModelSpec spec = random_model(small_dims());
  std::vector<std::string> words = spec.vocabulary;
  words[5] = "qa";
  spec.set_vocabulary(words);
  expect_bad_model(spec, "vocabulary");
  EXPECT_NE(std::string(load(spec).message()).find("qa"), std::string::npos) << load(spec).message();

  spec = random_model(small_dims());
  words = spec.vocabulary;
  words.pop_back();
  spec.set_vocabulary(words);
  expect_bad_model(spec, "vocabulary has 11 words but h2rat.dims vocab_size is 12");

  spec = random_model(small_dims());
  words = spec.vocabulary;
  std::swap(words[0], words[1]);
  spec.set_vocabulary(words);
  expect_bad_model(spec, "vocabulary");

  spec = random_model(small_dims());
  words = spec.vocabulary;
  words[4] = "Cup";  // the tokenizer lower-cases: this word could never be looked up
  spec.set_vocabulary(words);
  expect_bad_model(spec, "vocabulary");

  spec = random_model(small_dims());
  spec.metadata["h2rat.vocabulary"] = "[\"<pad>\", \"<unk>\", 3]";
  expect_bad_model(spec, "vocabulary entry 2 is not a string");
  spec.metadata["h2rat.vocabulary"] = "[\"<pad>\", ";
  expect_bad_model(spec, "metadata 'h2rat.vocabulary' is not valid JSON");
}

TEST(Model, Classes) {
  ModelSpec spec = random_model(small_dims());
  spec.metadata["h2rat.classes"] = R"(["wrong_pose","wrong_action","wrong_region","wrong_spatial_relation"])";
  expect_bad_model(spec, "h2rat.classes must be exactly");
  spec.metadata["h2rat.classes"] = R"(["wrong_action","wrong_pose","wrong_region"])";
  expect_bad_model(spec, "h2rat.classes must be exactly");
}

TEST(Model, RequiredMetadata) {
  for (const char* key : {"h2rat.format_version", "h2rat.dims", "h2rat.classes", "h2rat.vocabulary",
                          "h2rat.trunk_sha256"}) {
    ModelSpec spec = random_model(small_dims());
    spec.metadata.erase(key);
    expect_bad_model(spec, std::string("metadata key '") + key + "' is missing");
  }
  ModelSpec spec = random_model(small_dims());
  spec.metadata.clear();
  expect_bad_model(spec, "is missing");
}

TEST(Model, OptionalAttentionTerms) {
  ModelDims dims = small_dims();
  dims.context_kernel = 3;
  dims.position = 1;
  {
    ModelSpec spec = random_model(dims);
    const std::vector<std::uint8_t> bytes = spec.bytes();
    std::shared_ptr<const Model> model;
    const Status s = Model::load_from_memory(bytes.data(), bytes.size(), model);
    ASSERT_TRUE(s) << s.message();
    EXPECT_EQ(model->dims().context_kernel, 3);
    EXPECT_EQ(model->dims().position, 1);
  }
  {
    ModelSpec spec = random_model(dims);
    spec.erase("attention.1.context.weight");
    expect_bad_model(spec, "tensor 'attention.1.context.weight' is missing");
  }
  {
    ModelSpec spec = random_model(dims);
    spec.find("attention.0.position")->shape = {static_cast<std::int64_t>(dims.attention_dim), kNumRegions};
    expect_bad_model(spec, "tensor 'attention.0.position' has shape");
  }
  {
    // A paper-network file (no optional dims) that carries an optional tensor is refused.
    ModelSpec spec = random_model(dims);
    ModelSpec plain = random_model(small_dims());
    plain.tensors.push_back(*spec.find("attention.0.position"));
    expect_bad_model(plain, "unexpected tensor 'attention.0.position'");
  }
  for (const char* bad : {R"("context_kernel":4)", R"("context_kernel":7)", R"("position":2)", R"("position":"1")"}) {
    ModelSpec spec = random_model(small_dims());
    std::string d = spec.metadata["h2rat.dims"];
    d.insert(d.size() - 1, std::string(",") + bad);
    spec.metadata["h2rat.dims"] = d;
    expect_bad_model(spec, "h2rat.dims");
  }
}

TEST(Model, BadMetadataValues) {
  ModelSpec spec = random_model(small_dims());
  spec.metadata["h2rat.format_version"] = "2";
  expect_bad_model(spec, "format version '2' is not supported");

  spec = random_model(small_dims());
  spec.metadata["h2rat.boarder"] = "1";
  expect_bad_model(spec, "unknown metadata key 'h2rat.boarder'");

  spec = random_model(small_dims());
  spec.metadata["h2rat.trunk_sha256"] = std::string(64, 'A');
  expect_bad_model(spec, "h2rat.trunk_sha256 must be 64 lower-case hex digits");

  spec = random_model(small_dims());
  spec.metadata["h2rat.border"] = "7";
  expect_bad_model(spec, "metadata 'h2rat.border' = 7 is outside [0, 6]");
  spec.metadata["h2rat.border"] = "-1";
  expect_bad_model(spec, "is not a decimal integer");

  spec = random_model(small_dims());
  spec.metadata["h2rat.max_tokens"] = "33";
  expect_bad_model(spec, "metadata 'h2rat.max_tokens' = 33 is outside [1, 32]");
}

TEST(Model, BadDims) {
  ModelSpec spec = random_model(small_dims());
  spec.metadata["h2rat.dims"] = R"({"vocab_size":12,"embed_dim":8,"hidden_dim":16,"attention_dim":12})";
  expect_bad_model(spec, "lacks the integer field 'num_layers'");
  spec.metadata["h2rat.dims"] =
      R"({"vocab_size":12,"embed_dim":8,"hidden_dim":16,"attention_dim":12,"num_layers":3})";
  expect_bad_model(spec, "num_layers = 3 is outside [2, 2]");
  spec.metadata["h2rat.dims"] =
      R"({"vocab_size":12,"embed_dim":8,"hidden_dim":16,"attention_dim":12,"num_layers":2,"heads":4})";
  expect_bad_model(spec, "unknown field 'heads'");
  spec.metadata["h2rat.dims"] =
      R"({"vocab_size":12,"embed_dim":8,"hidden_dim":99999,"attention_dim":12,"num_layers":2})";
  expect_bad_model(spec, "hidden_dim = 99999 is outside [1, 4096]");
  spec.metadata["h2rat.dims"] = "[12, 8]";
  expect_bad_model(spec, "not a JSON object");
  // dims that disagree with the tensors: the tensors are wrong for the declared dims.
  spec = random_model(small_dims());
  spec.metadata["h2rat.dims"] =
      R"({"vocab_size":12,"embed_dim":8,"hidden_dim":16,"attention_dim":10,"num_layers":2})";
  expect_bad_model(spec, "expected [10,16] from h2rat.dims");
}

std::string correction_table(double p00 = 0.25) {
  nlohmann::json t;
  t["entities"] = {"cup", "bowl"};
  t["corrections"] = {"open", "lower", "rotate"};
  nlohmann::json rows = nlohmann::json::array();
  for (int type = 0; type < kNumTypes; ++type)
    rows.push_back({{p00, 0.75 - (p00 - 0.25), 0.0}, {0.2, 0.3, 0.5}});
  t["probabilities"] = rows;
  return t.dump();
}

TEST(Model, CorrectionTable) {
  ModelSpec spec = random_model(small_dims());
  spec.metadata["h2rat.correction_table"] = correction_table();
  std::shared_ptr<const Model> model;
  ASSERT_TRUE(load(spec, &model)) << load(spec).message();
  EXPECT_EQ(model->entities(), (std::vector<std::string>{"cup", "bowl"}));
  EXPECT_EQ(model->corrections(), (std::vector<std::string>{"open", "lower", "rotate"}));
  // recommend: argmax over corrections of the (type, entity) row; -1 outside the table.
  float p = -1.f;
  EXPECT_EQ(model->recommend(AbnormalType::wrong_pose, 0, &p), 1);  // cup: {0.25, 0.75, 0}
  EXPECT_FLOAT_EQ(p, 0.75f);
  EXPECT_EQ(model->recommend(AbnormalType::wrong_region, 1, &p), 2);  // bowl: {0.2, 0.3, 0.5}
  EXPECT_FLOAT_EQ(p, 0.5f);
  EXPECT_EQ(model->recommend(AbnormalType::wrong_region, 2, &p), -1);
  EXPECT_EQ(p, 0.f);
  EXPECT_EQ(model->recommend(AbnormalType::wrong_region, -1), -1);
  EXPECT_EQ(model->recommend(static_cast<AbnormalType>(7), 0), -1);

  nlohmann::json bad = nlohmann::json::parse(correction_table());
  bad["probabilities"][2][1] = {0.2, 0.3, 0.6};
  spec.metadata["h2rat.correction_table"] = bad.dump();
  expect_bad_model(spec, "correction_table probabilities[2][1] sums to 1.100000, not 1");
  bad = nlohmann::json::parse(correction_table());
  bad["probabilities"][1][0] = {0.5, 0.5};
  spec.metadata["h2rat.correction_table"] = bad.dump();
  expect_bad_model(spec, "correction_table probabilities[1][0] must have 3 values");
  bad = nlohmann::json::parse(correction_table());
  bad["probabilities"].erase(3);
  spec.metadata["h2rat.correction_table"] = bad.dump();
  expect_bad_model(spec, "must have 4 rows");
  bad = nlohmann::json::parse(correction_table());
  bad["entities"] = {"cup", "cup"};
  spec.metadata["h2rat.correction_table"] = bad.dump();
  expect_bad_model(spec, "lists 'cup' twice");
  bad = nlohmann::json::parse(correction_table());
  bad["probabilities"][0][0] = {1.5, -0.5, 0.0};
  spec.metadata["h2rat.correction_table"] = bad.dump();
  expect_bad_model(spec, "not in [0, 1]");
}

// The table file (correction-table's output, with its counts and source) reads as the model's table does.
TEST(CorrectionTable, ReadsTheFileLayoutWithItsOtherKeys) {
  nlohmann::json file = nlohmann::json::parse(correction_table());
  file["counts"] = {1, 2, 3};
  file["source"] = {{"command", "h2rat_sim correction-table"}};
  CorrectionTable table;
  ASSERT_TRUE(CorrectionTable::parse(file.dump(), table)) << CorrectionTable::parse(file.dump(), table).message();
  EXPECT_EQ(table.entities(), (std::vector<std::string>{"cup", "bowl"}));
  float p = -1.f;
  EXPECT_EQ(table.recommend(AbnormalType::wrong_pose, 0, &p), 1);
  EXPECT_FLOAT_EQ(p, 0.75f);
  EXPECT_FLOAT_EQ(table.probability(AbnormalType::wrong_region, 1, 2), 0.5f);
  EXPECT_EQ(table.probability(AbnormalType::wrong_region, 1, 3), 0.f);
  EXPECT_EQ(table.recommend(AbnormalType::wrong_region, 2), -1);

  // A failed parse leaves the table as it was and says why.
  file["probabilities"][2][1] = {0.2, 0.3, 0.6};
  const Status s = CorrectionTable::parse(file.dump(), table);
  EXPECT_FALSE(s);
  EXPECT_NE(std::string(s.message()).find("probabilities[2][1] sums to 1.100000"), std::string::npos) << s.message();
  EXPECT_EQ(table.corrections().size(), 3u);
  EXPECT_FALSE(CorrectionTable::parse("{not json", table));
  EXPECT_FALSE(CorrectionTable::parse("[]", table));
  CorrectionTable empty;
  EXPECT_TRUE(empty.empty());
  EXPECT_EQ(empty.recommend(AbnormalType::wrong_pose, 0), -1);
}

// Random prefixes and single-byte changes of a valid model file fail cleanly or load a valid model.
TEST(Model, DamagedFilesNeverCrash) {
  const std::vector<std::uint8_t> good = random_model(small_dims()).bytes();
  std::mt19937 rng(99);
  for (int trial = 0; trial < 1500; ++trial) {
    std::vector<std::uint8_t> bytes = good;
    if (trial % 3 == 0) {
      bytes.resize(rng() % good.size());
    } else {
      // Damage the header (the interesting part) more often than the weights.
      const std::size_t header_end = 8 + (good[0] | good[1] << 8 | good[2] << 16);
      const std::size_t at = (trial % 3 == 1) ? rng() % header_end : rng() % bytes.size();
      bytes[at] = static_cast<std::uint8_t>(rng());
    }
    std::shared_ptr<const Model> model;
    const Status s = Model::load_from_memory(bytes.data(), bytes.size(), model);
    if (s) {
      ASSERT_NE(model, nullptr);
      EXPECT_EQ(model->vocabulary().size(), static_cast<std::size_t>(model->dims().vocab_size));
    } else {
      EXPECT_NE(s.code(), StatusCode::internal) << s.message();
      EXPECT_EQ(model, nullptr);
    }
  }
}

}  // namespace
}  // namespace h2rat
