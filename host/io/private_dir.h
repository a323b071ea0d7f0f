#pragma once
// A folder only this user can enter (mkdtemp: mode 0700) under the temporary directory,
// removed with everything in it when the object goes: the local agents' Unix socket, and the
// tests' scratch files.
#include <filesystem>
#include <string>

namespace bc {

class PrivateDir {
 public:
  // Named PREFIX-XXXXXX; throws bc::Error naming the parent folder when it cannot be made.
  explicit PrivateDir(const std::string& prefix = "brickcast");
  ~PrivateDir();
  PrivateDir(const PrivateDir&) = delete;
  PrivateDir& operator=(const PrivateDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace bc
