#pragma once
// Scheduling policies (contract §7): a name picks a preset of features; `name:key=value,...`
// overrides a preset's parameters (e.g. `speculative:k=1`). The scheduler reads only this
// struct, so a policy is data, not code.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace bc::sched {

enum class Priority : std::uint8_t {
  kVisibility,    // level, then brick id: the paper's sending order (initial visibility)
  kCriticalPath,  // longest remaining chain of back neighbours, weighted by brick cost
};

struct PolicyConfig {
  std::string name;
  // contract §7 `sequential`: send only bricks whose lower levels are all composited.
  bool level_barrier = false;
  // contract §7 `dynamic-eh`: when no count-0 brick is pending, a count-1 brick may be sent.
  bool exception_handling = false;
  // Beyond the paper: send a pending brick of obscure count <= k whose front neighbours
  // have all been sent, when no count-0 brick is pending; bounded by the held-tile budget.
  bool speculation = false;
  int speculation_max_count = 3;
  Priority priority = Priority::kVisibility;
  // Leave a slow idle agent idle when a faster agent, projected free soon, would finish the
  // brick earlier (earliest-finish-time placement).
  bool speed_aware = false;
  // A second copy of a job that has run longer than backup_factor x the smaller of the
  // median brick time and its expected time on its own agent, on the agent expected to
  // finish it first (an idle one, or a faster one projected free soon); first result wins.
  // Once that copy too is as late, a third (the rescue slot; at most three live copies).
  bool backups = false;
  double backup_factor = 1.5;
  // The same once no brick is pending (the end game): the idle agents have nothing else to do.
  double endgame_backup_factor = 1.0;
  // A copy of the job of an agent known to be paused or silent, on the agent expected to
  // finish it first: at once, unless an idle agent is needed for a ready brick or the stuck
  // copy is expected back sooner (a typical pause, else one job, plus its work left).
  bool rescues = false;
  // Each agent's seconds per cost measured from its results (the time from send to result,
  // less the expected transfer, owners' interruptions included; the declared figure counts
  // as one brick's worth of evidence) instead of the declared figure alone: for
  // fastest-first, placement, projections and the straggler threshold.
  bool measured_speed = false;
};

// Throws std::invalid_argument naming the unknown policy or key.
PolicyConfig parse_policy(const std::string& spec);
// The preset names, paper's first.
const std::vector<std::string>& policy_names();

}  // namespace bc::sched
