// h2rat_sim: the simulator's command line (fk, scene, nominal, render, generate, avoid, ...).
#include <cstdio>

#include "command.h"

int main(int argc, char** argv) {
  CLI::App app{"h2rat_sim: the JACO2 arm, the kitchen and factory scenes, and their abnormal executions"};
  app.require_subcommand(1);
  int exit_code = 0;
  for (auto& add : h2rat::sim_cli::registry()) add(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // 2 = usage error
  }
  return exit_code;
}
