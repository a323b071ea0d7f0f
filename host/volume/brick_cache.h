#pragma once
// Bricks an agent has read, kept across frames up to a byte budget (least recently used out).
#include <cstdint>
#include <list>
#include <map>
#include <memory>
#include <string>
#include <utility>

#include "host/volume/brick_data.h"

namespace bc {

class BrickCache {
 public:
  explicit BrickCache(std::uint64_t budget_bytes) : budget_(budget_bytes) {}

  // The brick of `volume_key`, or nullptr.
  std::shared_ptr<const BrickData> find(const std::string& volume_key, std::int64_t brick);
  void insert(const std::string& volume_key, std::int64_t brick, std::shared_ptr<const BrickData> data);
  std::uint64_t bytes() const { return bytes_; }

 private:
  using Key = std::pair<std::string, std::int64_t>;
  std::uint64_t budget_;
  std::uint64_t bytes_ = 0;
  std::list<Key> order_;  // most recent first
  std::map<Key, std::pair<std::shared_ptr<const BrickData>, std::list<Key>::iterator>> entries_;
};

}  // namespace bc
