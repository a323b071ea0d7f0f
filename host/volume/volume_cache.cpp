#include "host/volume/volume_cache.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>

namespace bc {

namespace fs = std::filesystem;

std::optional<fs::path> user_cache_dir() {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  const char* home = std::getenv("HOME");
  if (xdg && *xdg) return fs::path(xdg) / "brickcast";
  if (home && *home) return fs::path(home) / ".cache" / "brickcast";
  return std::nullopt;
}

fs::path cache_path_for(const fs::path& dir, const fs::path& file, const std::string& suffix) {
  std::string flat = fs::absolute(file).lexically_normal().string();
  std::replace(flat.begin(), flat.end(), '/', '_');
  return dir / (flat + suffix);
}

nlohmann::json volume_stamp(const VolumeSpec& spec) {
  struct stat st {};
  nlohmann::json j;
  if (::stat(spec.path.c_str(), &st) == 0)
    j = {{"size", std::uint64_t(st.st_size)},
         {"mtime_ns", std::int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec},
         {"inode", std::uint64_t(st.st_ino)},
         {"device", std::uint64_t(st.st_dev)}};
  if (spec.kind == VolumeSpec::Kind::Raw) {
    j["dims"] = spec.dims;
    j["type"] = std::string(to_string(spec.type));
    j["endian"] = spec.endian == std::endian::big ? "big" : "little";
    j["header_bytes"] = spec.header_bytes;
  }
  return j;
}

mode_t cache_mode_for(const fs::path& file) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) return 0600;
  return st.st_mode & 0644;
}

CacheLock::CacheLock(const fs::path& path) {
  const fs::path lock = path.string() + ".lock";
  fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd_ < 0) return;
  while (::flock(fd_, LOCK_EX) != 0)
    if (errno != EINTR) {
      ::close(fd_);
      fd_ = -1;
      return;
    }
}

CacheLock::~CacheLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock; the lock file stays, empty, for the next
}

}  // namespace bc
