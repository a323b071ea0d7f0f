#pragma once
// One exception type for every user-facing failure: bad scene keys, bad volume files, missing
// devices. Its message names the file, key or value at fault; the CLI prints it and exits 1.
#include <stdexcept>
#include <string>

namespace bc {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace bc
