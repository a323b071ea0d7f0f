// `brickcast simulate SCENARIO.json [--policy P ...] [--trace t.jsonl] [--json out.json]
// [--plot prefix] [--seed N]`: the discrete-event simulator of the scheduler (issue 3). Only
// option parsing lives here; the work is in scheduler/simulator/.
#include <iostream>
#include <memory>

#include "host/cli/commands.h"
#include "scheduler/policy.h"
#include "scheduler/simulator/report.h"

namespace bc::cli {

void register_simulate_command(CLI::App& app) {
  auto options = std::make_shared<sched::sim::SimulateOptions>();
  auto seed = std::make_shared<std::uint64_t>(0);
  std::string names;
  for (const auto& p : sched::policy_names()) names += (names.empty() ? "" : ", ") + p;

  CLI::App* cmd = app.add_subcommand("simulate", "Simulate the scheduling policies on a scenario (docs/scheduling.md)");
  cmd->add_option("scenario", options->scenario_path, "Scenario JSON file")->required();
  cmd->add_option("--policy", options->policies,
                  "Policy to run, repeatable; NAME or NAME:key=value,... (default: the scenario's list). Known: " + names);
  cmd->add_option("--trace", options->trace_path, "Write every run's trace as JSON lines");
  cmd->add_option("--json", options->json_path, "Write the results as JSON");
  cmd->add_option("--plot", options->plot_prefix, "Write PREFIX-progress.png and PREFIX-timeline.png");
  CLI::Option* seed_opt = cmd->add_option("--seed", *seed, "Seed for the scenario's random choices (default: its \"seed\")");
  cmd->callback([options, seed, seed_opt] {
    if (seed_opt->count() > 0) options->seed = *seed;
    sched::sim::run_simulate(*options, std::cout);
  });
}

}  // namespace bc::cli
