// `brickcast simulate SCENARIO.json [--policy P ...] [--trace t.jsonl] [--json out.json]
// [--plot prefix] [--seed N]` and `brickcast simulate --random N [--seed S] [--write DIR]`:
// the discrete-event simulator of the scheduler (issue 3) and the random-pool benchmark
// (issue 17). Only option parsing lives here; the work is in scheduler/simulator/.
#include <cstdlib>
#include <iostream>
#include <memory>

#include "host/cli/commands.h"
#include "host/error.h"
#include "host/io/data_files.h"
#include "scheduler/error.h"
#include "scheduler/policy.h"
#include "scheduler/simulator/report.h"

namespace bc::cli {

void register_simulate_command(CLI::App& app) {
  auto options = std::make_shared<sched::sim::SimulateOptions>();
  auto seed = std::make_shared<std::uint64_t>(0);
  std::string names;
  for (const auto& p : sched::policy_names()) names += (names.empty() ? "" : ", ") + p;

  CLI::App* cmd = app.add_subcommand("simulate", "Simulate the scheduling policies on a scenario (docs/scheduling.md)");
  CLI::Option* scenario = cmd->add_option("scenario", options->scenario_path, "Scenario JSON file");
  CLI::Option* random = cmd->add_option(
      "--random", options->random_pools,
      "Instead of a scenario: the benchmark over N random pools (median, p90, max of makespan / bound)");
  random->check(CLI::PositiveNumber);
  scenario->excludes(random);
  cmd->add_option("--write", options->write_dir, "With --random: write each pool's scenario file into this folder");
  cmd->add_option(
      "--policy", options->policies,
      "Policy to run, repeatable; NAME or NAME:key=value,... (default: the scenario's list). Known: " + names);
  cmd->add_option("--trace", options->trace_path, "Write every run's trace as JSON lines");
  cmd->add_option("--json", options->json_path, "Write the results as JSON");
  cmd->add_option("--plot", options->plot_prefix, "Write PREFIX-progress.png and PREFIX-timeline.png");
  CLI::Option* seed_opt = cmd->add_option(
      "--seed", *seed,
      "Seed for the scenario's random choices (default: its \"seed\"); with --random, the pools' seed (1)");
  cmd->callback([options, seed, seed_opt, scenario, random] {
    if (scenario->count() == 0 && random->count() == 0) throw bc::Error("simulate: give a scenario file or --random N");
    if (seed_opt->count() > 0) options->seed = *seed;
    // The simulator runs the plot script its environment names; point it at the one shipped
    // beside this binary unless the user chose another.
    const char* script = std::getenv("BRICKCAST_PLOT_SCRIPT");
    if (!options->plot_prefix.empty() && !(script && *script))
      ::setenv("BRICKCAST_PLOT_SCRIPT", data_file("plot_simulation.py").c_str(), 1);
    // The scheduler library has its own error type (it depends on nothing of the project):
    // its messages already name the file, key or value, so they are user errors here too.
    try {
      sched::sim::run_simulate(*options, std::cout);
    } catch (const sched::Error& e) {
      throw bc::Error(e.what());
    }
  });
}

}  // namespace bc::cli
