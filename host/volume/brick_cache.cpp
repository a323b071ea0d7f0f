#include "host/volume/brick_cache.h"

namespace bc {

std::shared_ptr<const BrickData> BrickCache::find(const std::string& volume_key, const Index3& brick,
                                                  const GridBox& points) {
  const auto it = entries_.find({volume_key, brick, points.lo, points.hi});
  if (it == entries_.end()) return nullptr;
  order_.splice(order_.begin(), order_, it->second.second);
  return it->second.first;
}

void BrickCache::insert(const std::string& volume_key, std::shared_ptr<const BrickData> data) {
  const std::uint64_t size = data->voxels.size();
  Key key{volume_key, data->brick, data->points.lo, data->points.hi};
  if (size > budget_ || entries_.count(key)) return;
  while (bytes_ + size > budget_ && !order_.empty()) {
    const auto victim = entries_.find(order_.back());
    bytes_ -= victim->second.first->voxels.size();
    entries_.erase(victim);
    order_.pop_back();
  }
  order_.push_front(std::move(key));
  entries_.emplace(order_.front(), std::make_pair(std::move(data), order_.begin()));
  bytes_ += size;
}

namespace {
// A level's brick may hold the same box as another level's: the level is part of the key.
std::string level_key(const std::string& volume_key, int level) {
  return level == 0 ? volume_key : volume_key + "@level" + std::to_string(level);
}
}  // namespace

std::shared_ptr<const BrickData> cached_brick(BrickCache& cache, const BrickGrid& grid, const Index3& brick, int ghost,
                                              const std::string& volume_key, int level) {
  return cache.find(level_key(volume_key, level), brick, grid.points(brick, ghost, level));
}

std::shared_ptr<const BrickData> fetch_brick(const VolumeSource& volume, const BrickGrid& grid, const Index3& brick,
                                             int ghost, BrickCache* cache, const std::string& volume_key, int level) {
  if (cache)
    if (auto hit = cached_brick(*cache, grid, brick, ghost, volume_key, level)) return hit;
  auto data = std::make_shared<const BrickData>(load_brick(volume, grid, brick, ghost, level));
  if (cache) cache->insert(level_key(volume_key, level), data);
  return data;
}

}  // namespace bc
