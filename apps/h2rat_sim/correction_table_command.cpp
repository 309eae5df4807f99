// h2rat_sim correction-table --per-case N --seed S --out TABLE.json [--alpha A]
// Estimates P(correction | type, attended entity) for the model file's correction table (docs/avoidance.md)
// from the TRAINING half of a dataset generated with the same --seed S --per-case N: scene seeds S + k, k even
// (generate_command.cpp: odd k is the test half). Per sample: the case's type, the entity class with the most
// human-truth attention at the reminder moment (no frame encoding: cheap), and the case's oracle correction.
// Smoothing: each (type, entity) row gets alpha x C pseudo-counts spread as the type's own (Laplace-smoothed)
// correction frequencies, so a row never seen in training backs off to what the type usually needs; alpha 0.1
// (1.1 pseudo-counts a row) lets even one training sample decide its row (with alpha 1, eleven pseudo-counts
// drowned the rows seen once or twice: K-S1's "table" went to the red bin).
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command.h"
#include "sim/avoid/episode.h"

namespace {

using namespace h2rat::sim;

struct TableArgs {
  long long per_case = 0, seed = 0;
  double alpha = 0.1;
  std::string out;
};

int run_table(const TableArgs& a) {
  if (a.per_case < 2 || a.per_case > 100000) {
    std::cerr << "h2rat_sim correction-table: --per-case must be in 2..100000 (the even offsets are used)\n";
    return 2;
  }
  if (a.seed < 0 || a.seed + a.per_case > 0xffffffffLL) {
    std::cerr << "h2rat_sim correction-table: --seed + --per-case must stay within 0..4294967295\n";
    return 2;
  }
  if (!(a.alpha > 0) || a.alpha > 1e6) {
    std::cerr << "h2rat_sim correction-table: --alpha must be positive\n";
    return 2;
  }
  std::ofstream probe(a.out, std::ios::app);
  if (!probe) {
    std::cerr << "h2rat_sim correction-table: cannot write '" << a.out << "'\n";
    return 1;
  }
  probe.close();
  const auto& entities = avoid::entity_classes();
  const auto& corrections = avoid::correction_names();
  const size_t E = entities.size(), C = corrections.size();
  std::vector<std::vector<std::vector<long>>> n(4, std::vector<std::vector<long>>(E, std::vector<long>(C, 0)));
  render::OffscreenRenderer renderer;
  const long total = 16 * ((a.per_case + 1) / 2);
  long done = 0, skipped = 0;
  nlohmann::json per_case = nlohmann::json::object();
  const auto start = std::chrono::steady_clock::now();
  for (const cases::CaseInfo& info : cases::all_cases()) {
    nlohmann::json seen = nlohmann::json::object();
    const int oracle = avoid::oracle_correction(info.id);
    for (long long k = 0; k < a.per_case; k += 2) {
      try {
        avoid::Episode ep(info, static_cast<std::uint32_t>(a.seed + k));
        const int e = ep.moment(&renderer).truth_entity;
        if (e >= 0) {
          ++n[static_cast<size_t>(info.type)][static_cast<size_t>(e)][static_cast<size_t>(oracle)];
          seen[entities[static_cast<size_t>(e)]] = seen.value(entities[static_cast<size_t>(e)], 0) + 1;
        } else {
          ++skipped;
        }
      } catch (const std::exception&) {
        ++skipped;  // no reminder moment on this seed (the dataset skips it too)
      }
      ++done;
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::fprintf(stderr, "\r%s: %ld/%ld training samples, %.2f s each ", info.id.c_str(), done, total, s / done);
    }
    per_case[info.id] = seen;
  }
  std::fprintf(stderr, "\n");
  nlohmann::json p = nlohmann::json::array(), counts = nlohmann::json::array();
  for (size_t t = 0; t < 4; ++t) {
    // The type's correction frequencies, Laplace-smoothed: the prior every row of the type is pulled towards.
    std::vector<double> prior(C, a.alpha);
    double prior_sum = a.alpha * static_cast<double>(C);
    for (size_t e = 0; e < E; ++e)
      for (size_t c = 0; c < C; ++c) prior[c] += static_cast<double>(n[t][e][c]), prior_sum += static_cast<double>(n[t][e][c]);
    nlohmann::json rows = nlohmann::json::array(), crow = nlohmann::json::array();
    for (size_t e = 0; e < E; ++e) {
      long row_n = 0;
      for (size_t c = 0; c < C; ++c) row_n += n[t][e][c];
      const double mass = a.alpha * static_cast<double>(C);
      nlohmann::json row = nlohmann::json::array();
      for (size_t c = 0; c < C; ++c)
        row.push_back((static_cast<double>(n[t][e][c]) + mass * prior[c] / prior_sum) / (static_cast<double>(row_n) + mass));
      rows.push_back(row);
      crow.push_back(n[t][e]);
    }
    p.push_back(rows);
    counts.push_back(crow);
  }
  const nlohmann::json table = {
      {"entities", entities},
      {"corrections", corrections},
      {"probabilities", p},
      {"counts", counts},
      {"truth_entities_per_case", per_case},
      {"source", {{"command", "h2rat_sim correction-table --per-case " + std::to_string(a.per_case) + " --seed " +
                                  std::to_string(a.seed) + " --alpha " + std::to_string(a.alpha)},
                  {"seeds", "seed + k for even k < per-case (a dataset's train half)"},
                  {"samples", done - skipped},
                  {"skipped", skipped}}},
  };
  std::ofstream out(a.out);
  out << table.dump(1) << "\n";
  if (!out) {
    std::cerr << "h2rat_sim correction-table: cannot write '" << a.out << "'\n";
    return 1;
  }
  std::cout << nlohmann::json{{"out", a.out}, {"samples", done - skipped}, {"skipped", skipped},
                              {"truth_entities_per_case", per_case}}
                   .dump()
            << "\n";
  return 0;
}

void add_table(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("correction-table",
                                 "Estimate P(correction | type, attended entity) from a dataset's training seeds");
  auto args = std::make_shared<TableArgs>();
  cmd->add_option("--per-case", args->per_case, "the dataset's --per-case N (even offsets k < N are used)")->required();
  cmd->add_option("--seed", args->seed, "the dataset's --seed S (scene seeds S + k)")->required();
  cmd->add_option("--out", args->out, "table JSON (entities, corrections, probabilities, counts, source)")->required();
  cmd->add_option("--alpha", args->alpha, "pseudo-count per cell (default 0.1)");
  cmd->callback([args, &exit_code] { exit_code = run_table(*args); });
}

const h2rat::sim_cli::Registrar registrar(add_table);

}  // namespace
