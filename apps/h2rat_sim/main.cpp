// h2rat_sim: the simulator's command line (fk, scene, nominal, render, generate, avoid, cases, ...).
#include <cstdio>
#include <map>

#include "cli_support.h"
#include "command.h"

namespace {

// One example per subcommand, shown at the end of its --help.
const std::map<std::string, std::string>& examples() {
  static const std::map<std::string, std::string> e = {
      {"cases", "h2rat_sim cases"},
      {"render", "h2rat_sim render --case K-P1 --seed 1 --out out/frame.png --truth out/truth.json --labels out/labels.json"},
      {"scene", "h2rat_sim scene --scenario kitchen --seed 2 --out kitchen.png --labels kitchen-labels.json --size 1280x720"},
      {"generate", "h2rat_sim generate --out data/sim --per-case 20 --seed 1000 --workers 2"},
      {"nominal", "h2rat_sim nominal --scenario factory --seed 4 --video factory.mp4"},
      {"fk", "h2rat_sim fk --q \"3.1415,3.1415,3.1415,3.1415,3.1415,3.1415\""},
      {"avoid", "h2rat_sim avoid --episodes 16 --seed 1000 --model models/h2rat-jaco.safetensors --json"},
      {"avoid-clip", "h2rat_sim avoid-clip --case K-R1 --seed 3 --out k-r1.mp4"},
      {"contact-sheet", "h2rat_sim contact-sheet --out docs/images/contact-sheet.png"},
      {"correction-table", "h2rat_sim correction-table --per-case 40 --seed 1000 --out models/correction-table.json"},
  };
  return e;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"h2rat_sim: the JACO2 arm, the kitchen and factory scenes, and their abnormal executions"};
  h2rat_cli::setup_help(app, "h2rat_sim cases                 # the sixteen abnormal cases, one line each\n"
                             "h2rat_sim render --case K-P1 --seed 1 --out out/frame.png --truth out/truth.json "
                             "--labels out/labels.json\n"
                             "h2rat_sim render --help         # each subcommand's options and an example");
  app.require_subcommand(1);
  int exit_code = 0;
  for (auto& add : h2rat::sim_cli::registry()) add(app, exit_code);
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    const auto it = examples().find(sub->get_name());
    sub->footer(it == examples().end() ? "" : "Example:\n  " + it->second + "\n");
  }
  if (const int rc = h2rat_cli::parse(app, argc, argv, "h2rat_sim"); rc >= 0) return rc;
  return exit_code;
}
