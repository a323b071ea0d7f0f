#include "host/volume/volume_cache.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string_view>
#include <vector>

#include <spdlog/spdlog.h>

#include "host/error.h"
#include "host/io/atomic_file.h"

namespace bc {

namespace fs = std::filesystem;

std::optional<fs::path> user_cache_dir() {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  const char* home = std::getenv("HOME");
  if (xdg && *xdg) return fs::path(xdg) / "brickcast";
  if (home && *home) return fs::path(home) / ".cache" / "brickcast";
  return std::nullopt;
}

std::uint64_t cache_limit_bytes() {
  constexpr double kGiB = 1024.0 * 1024 * 1024;
  const char* env = std::getenv("BRICKCAST_CACHE_MAX");
  if (!env || !*env) return std::uint64_t(16 * kGiB);
  const std::string_view text(env);
  double gib = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), gib);
  if (error != std::errc() || end != text.data() + text.size() || !std::isfinite(gib) || gib < 0 || gib > 1e9)
    throw Error("BRICKCAST_CACHE_MAX=" + std::string(text) + ": not a size in GiB (a number >= 0)");
  return std::uint64_t(gib * kGiB);
}

namespace {

bool in_cache_dir(const fs::path& file) {
  const auto dir = user_cache_dir();
  return dir && fs::absolute(file).parent_path().lexically_normal() == fs::absolute(*dir).lexically_normal();
}

bool ends_with(const std::string& s, std::string_view tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

}  // namespace

void touch_cache_file(const fs::path& file) {
  if (in_cache_dir(file)) ::utimensat(AT_FDCWD, file.c_str(), nullptr, 0);  // both times: now
}

void trim_cache(const fs::path& written) {
  if (!in_cache_dir(written)) return;
  const std::uint64_t limit = cache_limit_bytes();
  struct Entry {
    fs::path path;
    std::uint64_t size;
    std::int64_t used_ns;
  };
  std::vector<Entry> entries;
  std::uint64_t total = 0;
  std::error_code ec;
  const std::string keep = written.filename().string();
  const std::string keep_base = ends_with(keep, ".json") ? keep.substr(0, keep.size() - 5) : keep;
  timespec now{};
  ::clock_gettime(CLOCK_REALTIME, &now);
  const std::int64_t recent_ns = (std::int64_t(now.tv_sec) - 60) * 1000000000;
  for (const auto& e : fs::directory_iterator(written.parent_path(), ec)) {
    struct stat st {};
    if (::lstat(e.path().c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue;
    const std::string name = e.path().filename().string();
    total += std::uint64_t(st.st_size);
    const std::int64_t used = std::int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
    if (name == keep_base || name == keep_base + ".json" || ends_with(name, ".lock") || is_atomic_temporary(e.path()) ||
        used >= recent_ns)
      continue;
    entries.push_back({e.path(), std::uint64_t(st.st_size), used});
  }
  if (total <= limit) return;
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) { return a.used_ns < b.used_ns; });
  for (const Entry& e : entries) {
    if (total <= limit) break;
    if (!fs::remove(e.path, ec)) continue;
    total -= e.size;
    spdlog::info("cache: removed {} ({:.1f} MiB, the least recently used) to stay under {:.1f} GiB", e.path.string(),
                 double(e.size) / (1 << 20), double(limit) / (1 << 30));
  }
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
  // A folder's own time changes only when entries come or go: Zarr's metadata files and the
  // chosen level, dataset or series say which grid is meant.
  const auto file_stamp = [](const fs::path& p) {
    struct stat f {};
    if (::stat(p.c_str(), &f) != 0) return nlohmann::json();
    return nlohmann::json{{"size", std::uint64_t(f.st_size)},
                          {"mtime_ns", std::int64_t(f.st_mtim.tv_sec) * 1000000000 + f.st_mtim.tv_nsec}};
  };
  if (spec.kind == VolumeSpec::Kind::Hdf5) j["dataset"] = spec.dataset;
  if (spec.kind == VolumeSpec::Kind::Zarr) {
    j["level"] = spec.level;
    j["zarray"] = file_stamp(spec.path / ".zarray");
    j["zattrs"] = file_stamp(spec.path / ".zattrs");
  }
  if (spec.kind == VolumeSpec::Kind::Dicom) j["series"] = spec.series;
  if (spec.axes_xyz) j["axes"] = "xyz";  // the same file, another grid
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
