// h2rat_sim cases: the sixteen abnormal-execution cases and the intent cases, one line each (what the robot does wrong, where the
// person looks, the correction that fixes it), so that case ids mean something to whoever types them.
#include <cstdio>

#include "command.h"
#include "sim/avoid/corrections.h"
#include "sim/cases/cases.h"

namespace {

int run_cases(bool json) {
  using namespace h2rat::sim;
  nlohmann::json list = nlohmann::json::array();
  if (!json) std::printf("%-5s %-8s %-23s %-64s %-26s %s\n", "case", "scene", "type", "the robot...", "the person looks at",
                         "correction");
  for (const cases::CaseInfo& c : cases::all_cases()) {
    const std::string correction = avoid::correction_names()[static_cast<size_t>(avoid::oracle_correction(c.id))];
    const char* scene = scene::scenario_name(c.scenario);
    const char* type = h2rat::type_name(c.type);
    if (json)
      list.push_back({{"case", c.id}, {"scenario", scene}, {"type", type}, {"robot_does", c.robot_does},
                      {"human_looks_at", c.human_looks_at}, {"correction", correction}});
    else
      std::printf("%-5s %-8s %-23s %-64s %-26s %s\n", c.id.c_str(), scene, type, c.robot_does.c_str(),
                  c.human_looks_at.c_str(), correction.c_str());
  }
  // The intent cases: which candidate to go for instead is what the reminder says; the avoidance loop does not
  // carry them out yet, so no correction is listed.
  for (const cases::CaseInfo& c : cases::intent_cases()) {
    const char* scene = scene::scenario_name(c.scenario);
    const char* type = h2rat::type_name(c.type);
    if (json)
      list.push_back({{"case", c.id}, {"scenario", scene}, {"type", type}, {"robot_does", c.robot_does},
                      {"human_looks_at", c.human_looks_at}, {"correction", nullptr}, {"intent", true}});
    else
      std::printf("%-5s %-8s %-23s %-64s %-26s %s\n", c.id.c_str(), scene, type, c.robot_does.c_str(),
                  c.human_looks_at.c_str(), "(the candidate the reminder names)");
  }
  if (json) std::printf("%s\n", list.dump(1).c_str());
  return 0;
}

void add_cases(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("cases", "List the sixteen abnormal cases (K = kitchen, F = factory; A action, P pose, "
                                          "R region, S spatial relation) and the intent cases (I), one line each");
  auto json = std::make_shared<bool>(false);
  cmd->add_flag("--json", *json, "as a JSON list");
  cmd->callback([json, &exit_code] { exit_code = run_cases(*json); });
}

const h2rat::sim_cli::Registrar registrar(add_cases);

}  // namespace
