// What every h2rat command line (h2rat_infer, h2rat_sim, h2rat_eval, h2rat_extract, ...) does the same way for
// the person typing: --help shows each option's default and an example; an unknown option is named as such with
// the nearest known one ("unknown option --imgae (did you mean --image?)"); a path names what is wrong with it
// (missing, a directory). Part of the apps' static library h2rat_app_common (apps/common/), not libh2rat.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace h2rat_cli {

// Call right after constructing the app, before adding options: every option added afterwards shows its
// default in --help. `examples` (command lines, one a line) go to the footer under "Examples:", before `footer`.
void setup_help(CLI::App& app, const std::string& examples, const std::string& footer = "");

// app.parse(argc, argv) with h2rat's messages and exit codes: returns -1 when parsing succeeded (go on), 0
// after --help or --version, 2 for a usage error (printed as "<program>: <message> (see --help)", an unknown
// option with the nearest known one of the app or the subcommand given).
int parse(CLI::App& app, int argc, char** argv, const char* program);

// The known option (of `app` and the subcommands selected on its command line) nearest to `word` in edit
// distance, "" when none is close (at most a third of the word's letters differ).
std::string nearest_option(const CLI::App& app, const std::string& word);

// "" when `path` names a readable regular file (or anything else a reader may try: a device, a pipe); else what is
// wrong: "does not exist", "is a directory, not a file".
std::string path_problem(const std::string& path);

}  // namespace h2rat_cli
