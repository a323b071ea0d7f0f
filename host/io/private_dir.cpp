#include "host/io/private_dir.h"

#include <stdlib.h>

#include <system_error>

#include "host/error.h"

namespace bc {

PrivateDir::PrivateDir(const std::string& prefix) {
  const std::filesystem::path parent = std::filesystem::temp_directory_path();
  std::string pattern = (parent / (prefix + "-XXXXXX")).string();
  if (!::mkdtemp(pattern.data())) throw Error("cannot create a private folder under " + parent.string());
  path_ = pattern;
}

PrivateDir::~PrivateDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

}  // namespace bc
