#include "host/volume/brick_ranges.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <thread>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "host/error.h"
#include "host/io/atomic_file.h"
#include "host/io/json_input.h"
#include "host/volume/brick_data.h"
#include "host/volume/volume_cache.h"
#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"

namespace bc {

namespace {

template <typename T>
BrickValueRange range_of(const std::vector<std::byte>& bytes) {
  BrickValueRange r{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(), false, false};
  const std::size_t n = bytes.size() / sizeof(T);
  for (std::size_t i = 0; i < n; ++i) {
    T v;
    std::memcpy(&v, bytes.data() + i * sizeof(T), sizeof(T));
    const double d = static_cast<double>(v);
    if constexpr (std::is_floating_point_v<T>) {
      if (std::isnan(d)) continue;
      if (std::isinf(d)) {
        (d > 0 ? r.pos_inf : r.neg_inf) = true;
        continue;
      }
    }
    r.lo = std::min(r.lo, d);
    r.hi = std::max(r.hi, d);
  }
  return r;
}

std::optional<std::filesystem::path> cache_file(const VolumeSpec& spec, std::int64_t brick_size, bool for_writing) {
  if (spec.kind == VolumeSpec::Kind::Procedural) return std::nullopt;
  const std::string suffix = ".brickcast-ranges-b" + std::to_string(brick_size) + ".json";
  const auto beside = spec.path.parent_path() / (spec.path.filename().string() + suffix);
  std::error_code ec;
  if (!for_writing && std::filesystem::exists(beside, ec)) return beside;
  if (for_writing && ::access(spec.path.parent_path().c_str(), W_OK) == 0) return beside;
  const auto dir = user_cache_dir();
  if (!dir) return std::nullopt;
  return cache_path_for(*dir, spec.path, suffix);
}

// A brick with no finite value has lo > hi (+Inf, -Inf), which JSON cannot hold: written as nulls.
nlohmann::json bound(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// The cached ranges when the file is one we wrote for this very volume; anything else (another
// stamp, a wrong count, a malformed entry) is a miss, never an error.
std::optional<std::vector<BrickValueRange>> read_cache(const std::filesystem::path& file, const VolumeSpec& spec,
                                                       std::size_t n) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return std::nullopt;
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto doc = parse_json_or_discarded(text);
  if (!doc.is_object() || !doc.contains("stamp") || doc["stamp"] != volume_stamp(spec) || !doc.contains("ranges"))
    return std::nullopt;
  const auto& ranges = doc["ranges"];
  if (!ranges.is_array() || ranges.size() != n) return std::nullopt;
  std::vector<BrickValueRange> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& r = ranges[i];
    if (!r.is_array() || r.size() != 4 || !r[2].is_boolean() || !r[3].is_boolean()) return std::nullopt;
    if (r[0].is_null() && r[1].is_null()) {
      out[i] = {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(), r[2].get<bool>(),
                r[3].get<bool>()};
      continue;
    }
    if (!r[0].is_number() || !r[1].is_number()) return std::nullopt;
    out[i] = {r[0].get<double>(), r[1].get<double>(), r[2].get<bool>(), r[3].get<bool>()};
    if (!(std::isfinite(out[i].lo) && std::isfinite(out[i].hi) && out[i].lo <= out[i].hi)) return std::nullopt;
  }
  return out;
}

}  // namespace

std::vector<BrickValueRange> compute_brick_ranges(const VolumeSource& volume, const BrickGrid& grid) {
  std::vector<BrickValueRange> out(static_cast<std::size_t>(grid.brick_count()));
  // Sources read boxes concurrently (files with pread, procedural ones by formula): one
  // reader per core, bricks dealt out in turn.
  const int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::atomic<std::int64_t> next{0};
  auto work = [&] {
    for (std::int64_t id; (id = next++) < grid.brick_count();) {
      const BrickData b = load_brick(volume, grid, grid.index(id));
      switch (b.type) {
        case VoxelType::UInt8:
          out[id] = range_of<std::uint8_t>(b.voxels);
          break;
        case VoxelType::UInt16:
          out[id] = range_of<std::uint16_t>(b.voxels);
          break;
        case VoxelType::Int16:
          out[id] = range_of<std::int16_t>(b.voxels);
          break;
        case VoxelType::Float32:
          out[id] = range_of<float>(b.voxels);
          break;
      }
    }
  };
  std::vector<std::jthread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  return out;
}

std::vector<BrickValueRange> brick_ranges(const VolumeSpec& spec, const VolumeSource& volume, const BrickGrid& grid) {
  const std::size_t n = static_cast<std::size_t>(grid.brick_count());
  if (const auto file = cache_file(spec, grid.brick_size(), false))
    if (auto cached = read_cache(*file, spec, n)) {
      touch_cache_file(*file);
      return std::move(*cached);
    }
  const auto file = cache_file(spec, grid.brick_size(), true);
  std::optional<CacheLock> lock;
  if (file) {
    std::error_code ec;
    std::filesystem::create_directories(file->parent_path(), ec);
    lock.emplace(*file);  // N agents on one host survey once: the others wait, then read it
    if (auto cached = read_cache(*file, spec, n)) return std::move(*cached);
  }
  auto out = compute_brick_ranges(volume, grid);
  if (file) {
    nlohmann::json ranges = nlohmann::json::array();
    for (const auto& r : out) ranges.push_back({bound(r.lo), bound(r.hi), r.pos_inf, r.neg_inf});
    try {
      write_file_atomically(*file, nlohmann::json{{"stamp", volume_stamp(spec)}, {"ranges", ranges}}.dump() + "\n",
                            cache_mode_for(spec.path));
      trim_cache(*file);
    } catch (const Error&) {
      // A cache: failing to keep it costs time only.
    }
  }
  return out;
}

std::optional<std::filesystem::path> cached_brick_ranges_file(const VolumeSpec& spec, const BrickGrid& grid) {
  const std::size_t n = static_cast<std::size_t>(grid.brick_count());
  for (bool for_writing : {false, true})
    if (const auto file = cache_file(spec, grid.brick_size(), for_writing))
      if (read_cache(*file, spec, n)) return file;
  return std::nullopt;
}

ValueRange window_of_ranges(const std::vector<BrickValueRange>& ranges) {
  ValueRange w{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (const BrickValueRange& r : ranges)
    if (r.lo <= r.hi) {
      w.lo = std::min(w.lo, r.lo);
      w.hi = std::max(w.hi, r.hi);
    }
  return w.lo <= w.hi ? w : ValueRange{0.0, 0.0};
}

ValueRange default_window(const VolumeSpec& spec, const VolumeSource& volume,
                          const std::vector<BrickValueRange>* ranges) {
  // A procedural source's default window is its type's stored range, not its data's.
  if (ranges && spec.kind != VolumeSpec::Kind::Procedural) return window_of_ranges(*ranges);
  return volume.default_window();
}

}  // namespace bc
