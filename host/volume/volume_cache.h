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
