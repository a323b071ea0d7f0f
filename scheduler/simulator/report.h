#pragma once
// `brickcast simulate`: run a scenario under several policies, print the table, write the
// JSON, the trace and the plots. The CLI layer only parses options into SimulateOptions.
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "scheduler/simulator/lower_bound.h"
#include "scheduler/simulator/scenario.h"
#include "scheduler/simulator/simulator.h"

namespace bc::sched::sim {

struct SimulateOptions {
  std::string scenario_path;
  std::vector<std::string> policies;  // empty: the scenario's own list
  std::string trace_path;             // every policy's run, one after the other
  std::string json_path;
  std::string plot_prefix;  // writes PREFIX-progress.png and PREFIX-timeline.png
  std::optional<std::uint64_t> seed;
  int random_pools = 0;   // > 0: the random-pool benchmark instead of a scenario file
  std::string write_dir;  // random pools: write each pool's scenario file here
  // Random pools: scenario keys set in every pool before it runs (a what-if measurement, e.g.
  // manager_knows_owner = true), as key and JSON value.
  std::vector<std::pair<std::string, std::string>> set_keys;
};

struct Report {
  Scenario scenario;
  LowerBounds bounds;
  std::vector<PolicyResult> results;
  std::vector<bool> holds_tiles;  // whether the critical-path bound does not apply
};

// Runs the policies; `trace` (optional) gets every run's lines.
Report run_policies(const Scenario& scenario, const std::vector<std::string>& policies, TraceSink* trace);
std::string format_table(const Report& report);
nlohmann::json report_json(const Report& report);
// The whole command; throws bc::sched::Error on bad input.
void run_simulate(const SimulateOptions& options, std::ostream& out);

// The random-pool benchmark (issue #17): `count` pools from random_pool(seed, i), every
// policy on each; per policy the makespan over the all-policy bound (median, p90, max), how
// often it is best, how often it is more than 5 % behind the best of the paper's policies,
// drops and wasted agent-seconds. `json_path` (optional) gets every pool's report.
void run_random_pools(const SimulateOptions& options, std::ostream& out);

}  // namespace bc::sched::sim
