#include "host/volume/brick_cache.h"

namespace bc {

std::shared_ptr<const BrickData> BrickCache::find(const std::string& volume_key, std::int64_t brick) {
  const auto it = entries_.find({volume_key, brick});
  if (it == entries_.end()) return nullptr;
  order_.splice(order_.begin(), order_, it->second.second);
  return it->second.first;
}

void BrickCache::insert(const std::string& volume_key, std::int64_t brick, std::shared_ptr<const BrickData> data) {
  const std::uint64_t size = data->voxels.size();
  if (size > budget_ || entries_.count({volume_key, brick})) return;
  while (bytes_ + size > budget_ && !order_.empty()) {
    const auto victim = entries_.find(order_.back());
    bytes_ -= victim->second.first->voxels.size();
    entries_.erase(victim);
    order_.pop_back();
  }
  order_.push_front({volume_key, brick});
  entries_.emplace(order_.front(), std::make_pair(std::move(data), order_.begin()));
  bytes_ += size;
}

}  // namespace bc
