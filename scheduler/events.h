#pragma once
// What a driver (the simulator, the ZeroMQ manager) tells the scheduler, and what the
// scheduler tells it to do. Plain values: no I/O, no clocks; time travels beside them.
#include <cstdint>

#include "scheduler/visibility_dag.h"

namespace bc::sched {

using AgentId = std::int32_t;
constexpr AgentId kNoAgent = -1;

// Why a copy of a job was sent: the first copy (also when re-sent after a loss), a backup of
// a straggler, or a rescue of a job stuck on a paused or silent agent.
enum class CopyKind : std::uint8_t { kPrimary, kBackup, kRescue };

const char* to_string(CopyKind k);

struct Event {
  enum class Kind : std::uint8_t {
    kAgentJoined,     // agent, seconds_per_cost; the agent is idle from now on (unless paused)
    kAgentReady,      // agent has no job (a job it had is gone); a paused or silent agent stays so
    kAgentLost,       // agent is gone for good, its job with it
    kAgentPaused,     // the agent's owner uses it: its job waits, it takes no new one
    kAgentSilent,     // the agent stopped answering: treated as paused until it resumes
    kAgentResumed,    // paused or silent agent is back
    kAgentSpeed,      // a new measured seconds_per_cost for the agent
    kResultReturned,  // brick's tile came back from agent
    kComposited,      // brick's tile was composited (a Composite decision was carried out)
    kBrickSkipped,    // brick is empty or covered: it will never be rendered
  };
  Kind kind;
  AgentId agent = kNoAgent;
  BrickId brick = kNoBrick;
  double seconds_per_cost = 0;
  // kAgentJoined only: the agent joins paused (its owner has it now). One event, so that no
  // job can be placed on it between "joined" and "paused".
  bool joins_paused = false;
  // kAgentJoined only: agents of one group share what they hold (the slots of one process);
  // kNoGroup (-1): the agent is a group of its own.
  std::int32_t group = -1;

  static Event joined(AgentId a, double spc) { return {Kind::kAgentJoined, a, kNoBrick, spc}; }
  static Event joined(AgentId a, double spc, bool paused) { return {Kind::kAgentJoined, a, kNoBrick, spc, paused}; }
  static Event joined(AgentId a, double spc, bool paused, std::int32_t group) {
    return {Kind::kAgentJoined, a, kNoBrick, spc, paused, group};
  }
  static Event ready(AgentId a) { return {Kind::kAgentReady, a, kNoBrick, 0}; }
  static Event lost(AgentId a) { return {Kind::kAgentLost, a, kNoBrick, 0}; }
  static Event paused(AgentId a) { return {Kind::kAgentPaused, a, kNoBrick, 0}; }
  static Event silent(AgentId a) { return {Kind::kAgentSilent, a, kNoBrick, 0}; }
  static Event resumed(AgentId a) { return {Kind::kAgentResumed, a, kNoBrick, 0}; }
  static Event speed(AgentId a, double spc) { return {Kind::kAgentSpeed, a, kNoBrick, spc}; }
  static Event result(BrickId b, AgentId a) { return {Kind::kResultReturned, a, b, 0}; }
  static Event composited(BrickId b) { return {Kind::kComposited, kNoAgent, b, 0}; }
  static Event skipped(BrickId b) { return {Kind::kBrickSkipped, kNoAgent, b, 0}; }
};

struct Decision {
  enum class Kind : std::uint8_t {
    kSend,       // render brick on agent (copy says why)
    kCancel,     // stop agent's copy of brick: another copy won, or the brick was skipped
    kComposite,  // composite brick's tile now (it is combinable, contract §6)
    kDrop,       // discard brick's tile that just came back: holding it would break the
                 // held-tile budget; the brick is pending again and will be re-sent
  };
  Kind kind;
  BrickId brick = kNoBrick;
  AgentId agent = kNoAgent;
  CopyKind copy = CopyKind::kPrimary;

  friend bool operator==(const Decision&, const Decision&) = default;
};

}  // namespace bc::sched
