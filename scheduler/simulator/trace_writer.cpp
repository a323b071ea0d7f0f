#include "scheduler/simulator/trace_writer.h"

#include <nlohmann/json.hpp>

#include "host/error.h"

namespace bc::sched::sim {

JsonLinesWriter::JsonLinesWriter(const std::string& path) : path_(path), out_(path) {
  if (!out_) throw bc::Error("trace " + path + ": cannot open the file for writing");
}

void JsonLinesWriter::record(const nlohmann::json& line) { out_ << line.dump() << '\n'; }

void JsonLinesWriter::close() {
  out_.close();
  if (!out_) throw bc::Error("trace " + path_ + ": writing failed");
}

}  // namespace bc::sched::sim
