#pragma once
// A simulation scenario: the grid and view, the agents and their owners' schedules, costs,
// transfers, the manager's limits. Loaded from JSON (see docs/scheduling.md for the keys);
// every random choice comes from the scenario's seed, so a scenario and a seed fix the run.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "scheduler/simulator/availability.h"
#include "scheduler/visibility_dag.h"

namespace bc::sched::sim {

constexpr double kNever = std::numeric_limits<double>::infinity();

struct AgentSpec {
  std::string name;
  double seconds_per_cost = 1;  // seconds to render a brick of cost 1
  double join_at = 0;
  double lost_at = kNever;
  Availability availability;  // the owner's use, as unavailable intervals
};

struct Scenario {
  std::string name;
  std::string description;
  GridShape grid;
  Viewpoint view;
  std::vector<AgentSpec> agents;
  std::vector<double> brick_cost;         // per brick, cost units
  std::vector<std::uint64_t> tile_bytes;  // per brick
  std::uint64_t brick_bytes = 0;          // data sent with each job
  double latency_s = 0;
  double bandwidth_bytes_per_s = kNever;
  double submissions_per_s = 0;  // 0: unlimited
  double composite_s = 0;
  std::uint64_t held_budget_bytes = std::numeric_limits<std::uint64_t>::max();
  bool manager_knows_owner = true;
  // A what-if, no manager can have it: before each decision the scheduler is told, as each
  // agent's declared speed, how long one unit of cost sent to it now would take through its
  // owner's schedule (the owners' near future, one fact of what a clairvoyant schedule knows).
  bool oracle_job_times = false;
  double loss_detection_s = 0;
  std::vector<std::int64_t> pause_on_jobs;  // 1-based submission numbers whose agent pauses
  double pause_on_jobs_s = 0;
  std::vector<BrickId> skip;  // bricks known empty at the start
  std::uint64_t seed = 1;
  double horizon_s = 0;               // periodic and random schedules are laid out up to here
  std::vector<std::string> policies;  // the scenario's default policies
  // Frames of a sequence (not read from a scenario file): holds[a][b] when agent a holds brick
  // b's data from an earlier frame (empty: nobody holds anything); an agent that does not pays
  // read_s more for the job (reading the brick), which the scheduler is told as fetch_s.
  // home[b]: the agent whose tile of b was used last frame (kNoGroup: none), the scheduler's
  // affinity (SchedulerConfig::home) when `affinity`.
  std::vector<std::vector<bool>> holds;
  std::vector<std::int32_t> home;
  double read_s = 0;
  bool affinity = false;

  double send_transfer_s() const { return latency_s + static_cast<double>(brick_bytes) / bandwidth_bytes_per_s; }
  double return_transfer_s(BrickId b) const {
    return latency_s + static_cast<double>(tile_bytes[b]) / bandwidth_bytes_per_s;
  }
};

// `source` names the file in error messages. seed_override (when set) replaces "seed".
// Throws bc::sched::Error naming the file, the key and the value at fault.
Scenario parse_scenario(const nlohmann::json& doc, const std::string& source,
                        const std::uint64_t* seed_override = nullptr);
Scenario load_scenario(const std::string& path, const std::uint64_t* seed_override = nullptr);

}  // namespace bc::sched::sim
