#pragma once
// Bricks an agent has read, kept across frames up to a byte budget (least recently used out).
// A brick is keyed by its volume, its index and the exact box of grid points it holds, so a
// frame with another brick size or another ghost width (contract §5) never gets a stale one.
#include <cstdint>
#include <list>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <utility>

#include "host/volume/brick_data.h"

namespace bc {

class BrickCache {
 public:
  explicit BrickCache(std::uint64_t budget_bytes) : budget_(budget_bytes) {}

  // The brick `brick` of `volume_key` holding exactly `points`, or nullptr.
  std::shared_ptr<const BrickData> find(const std::string& volume_key, const Index3& brick, const GridBox& points);
  // Keeps `data` under (volume_key, data->brick, data->points).
  void insert(const std::string& volume_key, std::shared_ptr<const BrickData> data);
  std::uint64_t bytes() const { return bytes_; }

 private:
  using Key = std::tuple<std::string, Index3, Index3, Index3>;  // volume, brick, points.lo, points.hi
  std::uint64_t budget_;
  std::uint64_t bytes_ = 0;
  std::list<Key> order_;  // most recent first
  std::map<Key, std::pair<std::shared_ptr<const BrickData>, std::list<Key>::iterator>> entries_;
};

// The brick `brick` (its points plus `ghost` layers, at pyramid `level`) when `cache` holds it,
// else nullptr: what fetch_brick would return without reading.
std::shared_ptr<const BrickData> cached_brick(BrickCache& cache, const BrickGrid& grid, const Index3& brick, int ghost,
                                              const std::string& volume_key, int level = 0);

// The brick as this frame's renderer needs it: its grid points plus `ghost` layers each side
// (contract §5; FrameSetup::ghost), at pyramid `level` (§13; `volume` is then that level). From
// `cache` when it holds it (cache may be null), else read from `volume` and kept there.
std::shared_ptr<const BrickData> fetch_brick(const VolumeSource& volume, const BrickGrid& grid, const Index3& brick,
                                             int ghost, BrickCache* cache, const std::string& volume_key,
                                             int level = 0);

}  // namespace bc
