#pragma once
// The scheduler library's one exception type for user-facing failures (a bad scenario key,
// an unwritable trace, an unknown policy on the command line). Its message names the file,
// key or value at fault. The library depends on nothing of the project, so this is its own
// type: host code that reports user errors (the CLI) catches it beside bc::Error.
#include <stdexcept>
#include <string>

namespace bc::sched {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace bc::sched
