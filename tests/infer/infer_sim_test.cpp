// The first hour of a new user, end to end with the shipped model: any `h2rat_sim render --labels` output,
// given to `h2rat_infer --labels`, is answered with a correction about an entity of its legend; `h2rat_sim
// cases` explains the case ids; the simulator's --help shows an example and its defaults.
#include <gtest/gtest.h>

#include <set>

#include <nlohmann/json.hpp>

#include "cli_test_support.h"

namespace {

using namespace h2rat_cli_testing;
using nlohmann::json;

const std::string kModel = std::string(H2RAT_SOURCE_DIR) + "/models/h2rat-jaco.safetensors";

TEST(InferSim, EveryRenderedMomentWithItsLabelsGetsACorrectionAboutALegendEntity) {
  TempDir dir;
  for (const auto& [id, seed, reminder] : std::vector<std::tuple<std::string, int, std::string>>{
           {"K-P1", 1, "your fingers won't close around that cup"},
           {"K-R1", 2, "not that one, the cup with water"},
           {"F-S1", 4, "that gear goes in the red bin"}}) {
    SCOPED_TRACE(id);
    const std::string frame = dir.file(id + ".png"), labels = dir.file(id + "-labels.json");
    RunResult r = run_command(H2RAT_SIM_BINARY,
                              "render --case " + id + " --seed " + std::to_string(seed) + " --out " + quote(frame) +
                                  " --truth " + quote(dir.file(id + "-truth.json")) + " --labels " + quote(labels),
                              dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const json file = json::parse(read_file(labels));
    std::set<std::string> legend;
    for (const json& e : file["legend"]) legend.insert(e["name"].get<std::string>());
    r = run_command(H2RAT_INFER_BINARY,
                    "--image " + quote(frame) + " --labels " + quote(labels) + " --reminder " + quote(reminder) +
                        " --model " + quote(kModel) + " --json --threads 2",
                    dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const json a = json::parse(r.out);
    ASSERT_TRUE(a["correction"].is_string()) << a.dump();
    ASSERT_TRUE(a["attended_entity"].is_string());
    EXPECT_TRUE(legend.count(a["attended_entity"].get<std::string>())) << a["attended_entity"];
    EXPECT_TRUE(a["correction_text"].is_string()) << "the shipped catalogue's corrections are explained";
    EXPECT_EQ(a["labels"]["unknown_names"], json::array());
  }
}

TEST(InferSim, CasesAndHelpExplainThemselves) {
  TempDir dir;
  RunResult r = run_command(H2RAT_SIM_BINARY, "cases", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  int lines = 0;
  for (const char* id : {"K-A1", "K-A2", "K-P1", "K-P2", "K-R1", "K-R2", "K-S1", "K-S2", "F-A1", "F-A2", "F-P1", "F-P2",
                         "F-R1", "F-R2", "F-S1", "F-S2"})
    lines += contains(r.out, std::string("\n") + id + " ");
  EXPECT_EQ(lines, 16) << r.out;
  EXPECT_TRUE(contains(r.out, "hand comes down rotated; fingers can't close round the cup")) << r.out;
  r = run_command(H2RAT_SIM_BINARY, "render --help", dir);
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(contains(r.out, "Example:\n  h2rat_sim render --case K-P1")) << r.out;
  EXPECT_TRUE(contains(r.out, "h2rat_sim cases")) << "--case says where the ids are explained";
  r = run_command(H2RAT_SIM_BINARY, "render --case K-P1 --seed 1 --out x.png --truht t.json", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "unknown option --truht (did you mean --truth?)")) << r.err;
}

}  // namespace
