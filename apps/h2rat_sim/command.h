// h2rat_sim subcommands register themselves: each <name>_command.cpp in this folder defines a function that
// adds its CLI11 subcommand and a static Registrar, so that owners of different subcommands never edit the
// same file.
#pragma once

#include <functional>
#include <vector>

#include <CLI/CLI.hpp>

namespace h2rat::sim_cli {

// Adds a subcommand to `app`; the subcommand's callback runs it and stores its exit code in `exit_code`.
using AddCommand = std::function<void(CLI::App& app, int& exit_code)>;

inline std::vector<AddCommand>& registry() {
  static std::vector<AddCommand> commands;
  return commands;
}

struct Registrar {
  explicit Registrar(AddCommand add) { registry().push_back(std::move(add)); }
};

}  // namespace h2rat::sim_cli
