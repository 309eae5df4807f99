// Every h2rat command line's --help shows the options' defaults and at least one example, and answers a
// mistyped option with the nearest known one: what a new user reads first.
#include <gtest/gtest.h>

#include "cli_test_support.h"

namespace {

using namespace h2rat_cli_testing;

struct Tool {
  const char* binary;
  const char* args;      // before --help
  const char* default_;  // a default the help must show
  const char* example;   // the start of its example
};

TEST(ToolsHelp, EveryToolShowsDefaultsAndAnExample) {
  const Tool tools[] = {
      {H2RAT_INFER_BINARY, "", "--backend TEXT:{auto,opencv,onednn}=auto", "Examples:\n  h2rat_infer --image"},
      {H2RAT_EVAL_BINARY, "", "--split TEXT:{test,train,all}=test", "Examples:\n  h2rat_sim generate --out data/sim"},
      {H2RAT_EXTRACT_BINARY, "", "--precision TEXT:{auto,fp32,bf16,int8}=auto", "Examples:\n  h2rat_sim generate"},
#ifdef H2RAT_CALIBRATE_BINARY
      {H2RAT_CALIBRATE_BINARY, "", "--per-case INT:INT in [1 - 100000]=2", "Examples:\n  h2rat_calibrate --dataset"},
#endif
#ifdef H2RAT_SIM_BINARY
      {H2RAT_SIM_BINARY, "", "render", "Examples:\n  h2rat_sim cases"},
      {H2RAT_SIM_BINARY, "generate", "--workers INT=2", "Example:\n  h2rat_sim generate --out data/sim"},
      {H2RAT_SIM_BINARY, "scene", "--size TEXT=448x448", "Example:\n  h2rat_sim scene --scenario kitchen"},
      {H2RAT_CONTROLLER_BINARY, "", "--scenario TEXT:{kitchen,factory}=kitchen", "Examples:\n  printf"},
#endif
  };
  TempDir dir;
  for (const Tool& t : tools) {
    const RunResult r = run_command(t.binary, std::string(t.args) + " --help", dir);
    EXPECT_EQ(r.code, 0) << t.binary << " " << t.args;
    EXPECT_TRUE(contains(r.out, t.default_)) << t.binary << " " << t.args << ": no '" << t.default_ << "' in\n" << r.out;
    EXPECT_TRUE(contains(r.out, t.example)) << t.binary << " " << t.args << ": no example in\n" << r.out;
  }
}

TEST(ToolsHelp, OneNameForTheBorderOptionAndMistypesNamed) {
  TempDir dir;
  RunResult r = run_command(H2RAT_EVAL_BINARY, "--help", dir);
  EXPECT_TRUE(contains(r.out, "--border INT")) << "the same option as h2rat_infer's --border\n" << r.out;
  EXPECT_FALSE(contains(r.out, "--border-ring")) << "the old name is a hidden alias";
  r = run_command(H2RAT_EVAL_BINARY, "--bordr 1 data/sim", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "h2rat_eval: unknown option --bordr (did you mean --border?)")) << r.err;
  r = run_command(H2RAT_EXTRACT_BINARY, "data/sim --precison fp32", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "(did you mean --precision?)")) << r.err;
}

}  // namespace
