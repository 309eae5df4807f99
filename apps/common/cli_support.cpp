#include "cli_support.h"

#include <sys/stat.h>

#include <algorithm>
#include <cstdio>

namespace h2rat_cli {

namespace {

// Optimal string alignment distance: insertions, deletions, substitutions and swaps of neighbours (imgae ->
// image is one typo) each count 1.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i)
    for (std::size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

void collect_names(const CLI::App& app, std::vector<std::string>& names) {
  for (const CLI::Option* o : app.get_options()) {
    if (o->get_group().empty()) continue;  // hidden: an old name kept for scripts, not to be suggested
    for (const std::string& l : o->get_lnames()) names.push_back("--" + l);
    for (const std::string& s : o->get_snames()) names.push_back("-" + s);
  }
}

std::string strip_value(const std::string& arg) {
  const std::size_t eq = arg.find('=');
  return eq == std::string::npos ? arg : arg.substr(0, eq);
}

}  // namespace

void setup_help(CLI::App& app, const std::string& examples, const std::string& footer) {
  app.option_defaults()->always_capture_default();
  std::string text = "Examples:\n";
  std::size_t start = 0;
  while (start < examples.size()) {
    std::size_t end = examples.find('\n', start);
    if (end == std::string::npos) end = examples.size();
    if (end > start) text += "  " + examples.substr(start, end - start) + "\n";
    start = end + 1;
  }
  app.footer(footer.empty() ? text : text + "\n" + footer);
}

std::string nearest_option(const CLI::App& app, const std::string& word) {
  std::vector<std::string> names;
  collect_names(app, names);
  for (const CLI::App* sub : app.get_subcommands()) collect_names(*sub, names);
  const std::string w = strip_value(word);
  std::string best;
  std::size_t best_d = std::max<std::size_t>(1, (w.size() - std::min<std::size_t>(w.size(), 2)) / 3) + 1;
  for (const std::string& n : names) {
    if (n == "--help" || n == "-h") continue;
    const std::size_t d = edit_distance(w, n);
    if (d < best_d) best_d = d, best = n;
  }
  return best;
}

int parse(CLI::App& app, int argc, char** argv, const char* program) {
  try {
    app.parse(argc, argv);
    return -1;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // An unknown option explains most other errors (a required option "missing" because it was mistyped), so
    // it is named first, with its nearest known one; the other stray words are values nothing took.
    std::vector<std::string> rest = app.remaining();
    for (const CLI::App* sub : app.get_subcommands()) {
      const std::vector<std::string> r = sub->remaining();
      rest.insert(rest.end(), r.begin(), r.end());
    }
    std::string message, stray;
    for (const std::string& arg : rest) {
      if (arg.size() > 1 && arg[0] == '-' && !(arg[1] >= '0' && arg[1] <= '9')) {
        const std::string near = nearest_option(app, arg);
        if (!message.empty()) message += "; ";
        message += "unknown option " + strip_value(arg) + (near.empty() ? "" : " (did you mean " + near + "?)");
      } else {
        stray += (stray.empty() ? "" : " ") + arg;
      }
    }
    if (message.empty()) message = e.what();
    else if (!stray.empty()) message += "; unexpected argument(s): " + stray;
    std::fprintf(stderr, "%s: %s (see --help)\n", program, message.c_str());
    return 2;
  }
}

std::string path_problem(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return "does not exist";
  if (S_ISDIR(st.st_mode)) return "is a directory, not a file";
  return "";
}

}  // namespace h2rat_cli
