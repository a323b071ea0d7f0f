#include "scheduler/simulator/trace_writer.h"

#include <nlohmann/json.hpp>

#include "scheduler/error.h"

namespace bc::sched::sim {

JsonLinesWriter::JsonLinesWriter(const std::string& path) : path_(path), out_(path) {
  if (!out_) throw sched::Error("trace " + path + ": cannot open the file for writing");
}

void JsonLinesWriter::record(const nlohmann::json& line) { out_ << line.dump() << '\n'; }

void JsonLinesWriter::close() {
  out_.close();
  if (!out_) throw sched::Error("trace " + path_ + ": writing failed");
}

}  // namespace bc::sched::sim
