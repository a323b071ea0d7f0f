#pragma once
// What brickcast keeps about a volume file between runs (brick ranges, a decoded raw copy): where
// it lives, what identifies the file it was made from, and a lock so that N processes on one
// host make it once. One place for these rules, used by brick_ranges.cpp and the decoded copy.
#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "host/volume/volume_spec.h"

namespace bc {

// $XDG_CACHE_HOME/brickcast, else ~/.cache/brickcast; empty when neither is set.
std::optional<std::filesystem::path> user_cache_dir();

// The most the cache folder may hold, in bytes: $BRICKCAST_CACHE_MAX (GiB; `brickcast
// --cache-max` sets it, so the agents a command starts inherit it), else 16 GiB. A value that is
// not a number >= 0 is an error naming it.
std::uint64_t cache_limit_bytes();

// Marks a file in the cache folder as just used (its modification time), the order in which
// trim_cache removes files. Files elsewhere (a cache beside the volume) are left as they are.
void touch_cache_file(const std::filesystem::path& file);

// After `written` was added to the cache folder: removes its least recently used files until it
// holds no more than cache_limit_bytes(). Kept whatever the limit: `written` and the files beside
// it of the same entry (NAME and NAME.json), files used in the last minute (another process may
// be about to open one), lock files and temporaries being written. Failures are ignored: a cache
// costs time, never a run.
void trim_cache(const std::filesystem::path& written);

// A cache file name for `file` in user_cache_dir(): its absolute path flattened ('/' -> '_'),
// so two volumes of one name stay apart, then `suffix`.
std::filesystem::path cache_path_for(const std::filesystem::path& dir, const std::filesystem::path& file,
                                     const std::string& suffix);

// Everything that changes the voxels read from the spec's file: its size, modification time
// (ns), inode and device, and for raw volumes the dims, type, byte order and header bytes.
nlohmann::json volume_stamp(const VolumeSpec& spec);

// The source file's permission bits, no wider than rw-r--r--: what its caches are created with,
// so a cache never shows a private volume's values to more users than the file does.
mode_t cache_mode_for(const std::filesystem::path& file);

// An exclusive advisory lock (flock) on PATH.lock, held for the object's lifetime: the first
// process builds the cache, the others wait and then find it. Empty (no lock) where the file
// cannot be created; a cache is an optimisation, never a reason to fail.
class CacheLock {
 public:
  explicit CacheLock(const std::filesystem::path& path);
  ~CacheLock();
  CacheLock(const CacheLock&) = delete;
  CacheLock& operator=(const CacheLock&) = delete;
  bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

}  // namespace bc
