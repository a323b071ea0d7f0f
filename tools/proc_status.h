#pragma once
// One field of a /proc file in KiB ("VmHWM:" of /proc/PID/status, "MemAvailable:" of
// /proc/meminfo), for the tools that report memory; -1 when the file or field is missing.
#include <fstream>
#include <string>

namespace bc::tools {

inline long proc_field_kib(const std::string& file, const std::string& field) {
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);)
    if (line.rfind(field, 0) == 0) return std::stol(line.substr(field.size()));
  return -1;
}

}  // namespace bc::tools
