#pragma once
// Writes a trace as JSON lines to a file.
#include <fstream>
#include <string>

#include "scheduler/simulator/simulator.h"

namespace bc::sched::sim {

class JsonLinesWriter : public TraceSink {
 public:
  explicit JsonLinesWriter(const std::string& path);  // throws bc::sched::Error if it cannot write
  void record(const nlohmann::json& line) override;
  void close();  // flushes; throws bc::sched::Error if the write failed

 private:
  std::string path_;
  std::ofstream out_;
};

}  // namespace bc::sched::sim
