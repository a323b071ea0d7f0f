#pragma once
// The manager's --trace: the scheduler's JSON lines (its simulator's TraceSink, the format
// tools/plot_simulation.py reads) written through AtomicFile, so a run that fails, or a disk that
// fills, leaves no partial trace under the name.
#include <filesystem>

#include <nlohmann/json.hpp>

#include "host/io/atomic_file.h"
#include "scheduler/simulator/simulator.h"

namespace bc {

class TraceFile final : public sched::sim::TraceSink {
 public:
  explicit TraceFile(const std::filesystem::path& path);
  void record(const nlohmann::json& line) override;
  void commit();  // the trace is in place when this returns; throws bc::Error naming the file

 private:
  AtomicFile file_;
};

}  // namespace bc
