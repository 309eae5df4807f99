// The trunk manifest: a valid one parses into the right numbers; each defect is a bad_trunk naming it;
// read_trunk_manifest checks the file's SHA-256 against the manifest.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "io/sha256.h"
#include "vision/trunk_manifest.h"
#include "vision_test_support.h"

namespace h2rat {
namespace {

using nlohmann::json;
using vision_testing::TempDir;
using vision_testing::write_file;

json valid_manifest(const std::string& sha = std::string(64, 'c')) {
  return json{
      {"format", "h2rat-trunk-manifest/1"},
      {"name", "test-trunk"},
      {"licence", "MIT"},
      {"source", {{"description", "unit test"}}},
      {"onnx",
       {{"sha256", sha}, {"input", "image"}, {"output", "pool5"}, {"input_shape", {1, 3, 448, 448}},
        {"output_shape", {1, 512, 14, 14}}}},
      {"preprocessing",
       {{"channel_order", "RGB"}, {"scale", 0.5}, {"mean", {1.0, 2.0, 3.0}}, {"std", {0.25, 0.5, 2.0}},
        {"input_size", 448}, {"resize", "bilinear"}, {"layout", "NCHW"}}},
  };
}

Status parse(const json& j, TrunkManifest& m) { return parse_trunk_manifest(j.dump(), "m.json", m); }

TEST(TrunkManifest, ParsesEveryField) {
  TrunkManifest m;
  ASSERT_TRUE(parse(valid_manifest(), m)) << parse(valid_manifest(), m).message();
  EXPECT_EQ(m.name, "test-trunk");
  EXPECT_EQ(m.source, "unit test");
  EXPECT_EQ(m.sha256, std::string(64, 'c'));
  EXPECT_EQ(m.input_name, "image");
  EXPECT_EQ(m.output_name, "pool5");
  EXPECT_EQ(m.output_shape, (std::vector<int>{1, 512, 14, 14}));
  EXPECT_TRUE(m.preprocessing.rgb);
  EXPECT_FLOAT_EQ(m.preprocessing.scale, 0.5f);
  EXPECT_FLOAT_EQ(m.preprocessing.mean[2], 3.f);
  EXPECT_FLOAT_EQ(m.preprocessing.std[0], 0.25f);
  EXPECT_EQ(m.preprocessing.input_size, 448);
}

struct Defect {
  const char* what;
  std::function<void(json&)> damage;
  const char* message_part;
};

TEST(TrunkManifest, EachDefectIsBadTrunkNamingIt) {
  const std::vector<Defect> defects = {
      {"wrong format", [](json& j) { j["format"] = "something/2"; }, "format"},
      {"no onnx", [](json& j) { j.erase("onnx"); }, "onnx"},
      {"short sha", [](json& j) { j["onnx"]["sha256"] = "abc"; }, "sha256"},
      {"upper-case sha", [](json& j) { j["onnx"]["sha256"] = std::string(64, 'C'); }, "sha256"},
      {"sha not a string", [](json& j) { j["onnx"]["sha256"] = 5; }, ""},
      {"no output name", [](json& j) { j["onnx"].erase("output"); }, "output"},
      {"output not pool5", [](json& j) { j["onnx"]["output_shape"] = {1, 512, 28, 28}; }, "output_shape"},
      {"output 3-d", [](json& j) { j["onnx"]["output_shape"] = {512, 14, 14}; }, "output_shape"},
      {"input vs size", [](json& j) { j["onnx"]["input_shape"] = {1, 3, 224, 224}; }, "input_shape"},
      {"channel order", [](json& j) { j["preprocessing"]["channel_order"] = "GBR"; }, "channel_order"},
      {"zero std", [](json& j) { j["preprocessing"]["std"] = {1.0, 0.0, 1.0}; }, "std"},
      {"two means", [](json& j) { j["preprocessing"]["mean"] = {1.0, 2.0}; }, "mean"},
      {"text mean", [](json& j) { j["preprocessing"]["mean"] = {"a", "b", "c"}; }, "mean"},
      {"negative scale", [](json& j) { j["preprocessing"]["scale"] = -1.0; }, "scale"},
      {"no input size", [](json& j) { j["preprocessing"].erase("input_size"); }, "input_size"},
      {"tiny input size", [](json& j) { j["preprocessing"]["input_size"] = 2; }, "input_size"},
      {"nearest resize", [](json& j) { j["preprocessing"]["resize"] = "nearest"; }, "resize"},
      {"NHWC", [](json& j) { j["preprocessing"]["layout"] = "NHWC"; }, "layout"},
      {"no preprocessing", [](json& j) { j.erase("preprocessing"); }, "preprocessing"},
  };
  for (const Defect& d : defects) {
    json j = valid_manifest();
    d.damage(j);
    TrunkManifest m;
    const Status s = parse(j, m);
    EXPECT_EQ(s.code(), StatusCode::bad_trunk) << d.what;
    EXPECT_NE(std::string(s.message()).find(d.message_part), std::string::npos) << d.what << ": " << s.message();
  }
}

TEST(TrunkManifest, RejectsNonJson) {
  TrunkManifest m;
  for (const char* text : {"", "{", "[1, 2]", "null", "\xff\xfe"}) {
    EXPECT_EQ(parse_trunk_manifest(text, "m.json", m).code(), StatusCode::bad_trunk) << text;
  }
}

TEST(TrunkManifest, ReadChecksTheFileAgainstTheManifest) {
  TempDir dir;
  const std::string trunk = dir.file("t.onnx");
  write_file(trunk, "pretend this is an ONNX file");
  std::string sha;
  ASSERT_TRUE(sha256_file(trunk, sha));

  TrunkManifest m;
  Status s = read_trunk_manifest(trunk, m);  // no manifest yet
  EXPECT_EQ(s.code(), StatusCode::bad_trunk);
  EXPECT_NE(std::string(s.message()).find("manifest"), std::string::npos) << s.message();
  EXPECT_NE(std::string(s.message()).find("get-vgg16-trunk.sh"), std::string::npos) << s.message();

  write_file(trunk + ".manifest.json", valid_manifest(sha).dump());
  s = read_trunk_manifest(trunk, m);
  ASSERT_TRUE(s) << s.message();
  EXPECT_EQ(m.trunk_path, trunk);
  EXPECT_EQ(m.sha256, sha);
  EXPECT_EQ(m.manifest_path, trunk + ".manifest.json");

  write_file(trunk, "pretend this is an ONNX file, edited");  // changed since export
  s = read_trunk_manifest(trunk, m);
  EXPECT_EQ(s.code(), StatusCode::bad_trunk);
  EXPECT_NE(std::string(s.message()).find("changed since export"), std::string::npos) << s.message();

  s = read_trunk_manifest(dir.file("missing.onnx"), m);
  EXPECT_EQ(s.code(), StatusCode::bad_trunk);
  EXPECT_NE(std::string(s.message()).find("does not exist"), std::string::npos) << s.message();
}

TEST(TrunkManifest, FindTrunkUsesTheRequestThenTheEnvironment) {
  std::string path;
  ASSERT_TRUE(find_trunk("/some/where.onnx", path));
  EXPECT_EQ(path, "/some/where.onnx");

  TempDir dir;
  const std::string trunk = dir.file("env.onnx");
  write_file(trunk, "x");
  ASSERT_EQ(setenv("H2RAT_TRUNK", trunk.c_str(), 1), 0);
  EXPECT_TRUE(find_trunk("", path));
  EXPECT_EQ(path, trunk);
  ASSERT_EQ(setenv("H2RAT_TRUNK", dir.file("absent.onnx").c_str(), 1), 0);
  const Status s = find_trunk("", path);
  EXPECT_EQ(s.code(), StatusCode::bad_trunk);
  EXPECT_NE(std::string(s.message()).find("H2RAT_TRUNK"), std::string::npos) << s.message();
  unsetenv("H2RAT_TRUNK");
}

}  // namespace
}  // namespace h2rat
