#include "host/io/data_files.h"

#include <cstdlib>
#include <system_error>
#include <vector>

#include "host/error.h"

namespace bc {

namespace fs = std::filesystem;

fs::path this_executable() {
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw Error("cannot find this program's own path (/proc/self/exe): " + ec.message());
  return exe;
}

fs::path data_file(const std::string& relative, const fs::path& exe) {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("BRICKCAST_DATA_DIR"); env && *env) dirs.emplace_back(env);
  std::error_code ec;
  fs::path resolved = fs::weakly_canonical(exe, ec);
  if (ec) resolved = exe;
  const fs::path bin = resolved.parent_path();
  dirs.push_back(bin.parent_path() / "share" / "brickcast");
  dirs.push_back(bin / "share" / "brickcast");
  std::string looked;
  for (const fs::path& d : dirs) {
    const fs::path candidate = d / relative;
    if (fs::is_regular_file(candidate, ec)) return candidate;
    looked += (looked.empty() ? "" : ", ") + candidate.string();
  }
  throw Error("brickcast's data file " + relative + " is missing (looked in " + looked +
              "; set BRICKCAST_DATA_DIR to the folder that holds it, or reinstall with cmake --install)");
}

}  // namespace bc
