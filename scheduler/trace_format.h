#pragma once
// The trace format (docs/scheduling.md, "Trace"): one JSON object per line, written by the
// simulator and by the real manager alike, read by tools/plot_simulation.py and the trace
// checker of the tests. Each function builds one event; callers may add fields of their own.
#include <string>

#include <nlohmann/json.hpp>

#include "scheduler/events.h"

namespace bc::sched::trace {

using nlohmann::json;

inline json send(double t, BrickId brick, int agent, int copy, CopyKind kind) {
  return {{"t", t}, {"event", "send"}, {"brick", brick}, {"agent", agent}, {"copy", copy}, {"kind", to_string(kind)}};
}
inline json result(double t, BrickId brick, int agent) {
  return {{"t", t}, {"event", "result"}, {"brick", brick}, {"agent", agent}};
}
inline json composite(double t, BrickId brick) { return {{"t", t}, {"event", "composite"}, {"brick", brick}}; }
inline json skip(double t, BrickId brick, const std::string& reason) {
  return {{"t", t}, {"event", "skip"}, {"brick", brick}, {"reason", reason}};
}
inline json cancel(double t, BrickId brick, int agent) {
  return {{"t", t}, {"event", "cancel"}, {"brick", brick}, {"agent", agent}};
}
inline json drop(double t, BrickId brick, const std::string& reason) {
  return {{"t", t}, {"event", "drop"}, {"brick", brick}, {"reason", reason}};
}
// state: ready | busy | paused | lost
inline json agent(double t, int agent, const std::string& state) {
  return {{"t", t}, {"event", "agent"}, {"agent", agent}, {"state", state}};
}
inline json end(double makespan) { return {{"t", makespan}, {"event", "end"}, {"makespan", makespan}}; }

}  // namespace bc::sched::trace
