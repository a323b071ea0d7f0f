#include "host/manager/trace_file.h"

namespace bc {

TraceFile::TraceFile(const std::filesystem::path& path) : file_(path) {
  file_.stream();  // buffered: a frame records a line per scheduling event
}

void TraceFile::record(const nlohmann::json& line) {
  file_.write(line.dump());
  file_.write("\n");
}

void TraceFile::commit() { file_.commit(); }

}  // namespace bc
