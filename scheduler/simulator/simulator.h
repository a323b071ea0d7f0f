#pragma once
// The discrete-event simulator: one driver of the Scheduler. It plays the agents, their
// owners, the network and the compositor, feeds the scheduler events and carries out its
// decisions. Deterministic: events at the same time are handled in the order they were made.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "scheduler/events.h"
#include "scheduler/policy.h"
#include "scheduler/simulator/scenario.h"

namespace bc::sched::sim {

// Receives the trace, one JSON object per event (the JSON-lines format of docs/scheduling.md).
class TraceSink {
 public:
  virtual ~TraceSink() = default;
  virtual void record(const nlohmann::json& line) = 0;
};

struct PolicyResult {
  std::string policy;
  double makespan = 0;
  // Seconds agents spent computing (any copy) / seconds they were available, over [0, makespan].
  double utilisation = 0;
  double useful_utilisation = 0;  // the same, counting only copies whose result was used
  double busy_fraction = 0;       // seconds agents held a job (paused or not) / (agents x makespan)
  std::uint64_t peak_held_bytes = 0;
  std::int32_t peak_held_tiles = 0;
  std::int32_t sends = 0;
  std::int32_t backups = 0;
  std::int32_t rescues = 0;
  std::int32_t cancels = 0;
  std::int32_t drops = 0;               // tiles discarded because holding them would break the budget
  double wasted_agent_s = 0;            // agent-seconds spent computing the tiles that were dropped
  std::vector<double> composite_times;  // when each brick was composited, in order
  bool past_horizon = false;            // ran past the laid-out owner schedules
  std::vector<AgentId> rendered_by;     // per brick, the agent whose result was used (kNoAgent: skipped)
  std::int32_t reads = 0;               // copies sent to an agent that did not hold the brick (Scenario::holds)
};

PolicyResult simulate(const Scenario& scenario, const PolicyConfig& policy, TraceSink* trace = nullptr);

}  // namespace bc::sched::sim
