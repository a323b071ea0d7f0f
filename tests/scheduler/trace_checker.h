#pragma once
// An independent checker of simulation traces (the JSON-lines format of docs/scheduling.md).
// It rebuilds the front neighbours from contract §6 on its own, replays the trace and reports
// every broken rule; it shares no code with the scheduler.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace bc::test {

// One run: its "start" line first, its "end" line last. Returns the violations found.
std::vector<std::string> check_trace(const std::vector<nlohmann::json>& lines);

// Splits a file's worth of lines into runs at each "start".
std::vector<std::vector<nlohmann::json>> split_runs(const std::vector<nlohmann::json>& lines);

}  // namespace bc::test
