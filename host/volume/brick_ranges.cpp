#include "host/volume/brick_ranges.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "host/volume/brick_data.h"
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
  const std::string name = spec.path.filename().string() + ".brickcast-ranges-b" + std::to_string(brick_size) + ".json";
  const auto beside = spec.path.parent_path() / name;
  std::error_code ec;
  if (!for_writing && std::filesystem::exists(beside, ec)) return beside;
  if (for_writing && ::access(spec.path.parent_path().c_str(), W_OK) == 0) return beside;
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  const char* home = std::getenv("HOME");
  if ((!xdg || !*xdg) && (!home || !*home)) return std::nullopt;
  const std::filesystem::path dir = (xdg && *xdg) ? std::filesystem::path(xdg) / "brickcast"
                                                  : std::filesystem::path(home) / ".cache" / "brickcast";
  // The absolute path, flattened, keeps two volumes of one name apart.
  std::string flat = std::filesystem::absolute(spec.path).string();
  std::replace(flat.begin(), flat.end(), '/', '_');
  return dir / (flat + ".brickcast-ranges-b" + std::to_string(brick_size) + ".json");
}

nlohmann::json stamp(const VolumeSpec& spec) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(spec.path, ec);
  const auto mtime = std::filesystem::last_write_time(spec.path, ec).time_since_epoch().count();
  return {{"size", size}, {"mtime", mtime}};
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
        case VoxelType::UInt8: out[id] = range_of<std::uint8_t>(b.voxels); break;
        case VoxelType::UInt16: out[id] = range_of<std::uint16_t>(b.voxels); break;
        case VoxelType::Int16: out[id] = range_of<std::int16_t>(b.voxels); break;
        case VoxelType::Float32: out[id] = range_of<float>(b.voxels); break;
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
  if (const auto file = cache_file(spec, grid.brick_size(), false)) {
    std::ifstream in(*file);
    const auto doc = nlohmann::json::parse(in, nullptr, false);
    if (!doc.is_discarded() && doc.value("stamp", nlohmann::json()) == stamp(spec) && doc.contains("ranges") &&
        doc["ranges"].size() == n) {
      std::vector<BrickValueRange> out(n);
      for (std::size_t i = 0; i < n; ++i) {
        const auto& r = doc["ranges"][i];
        out[i] = {r[0].get<double>(), r[1].get<double>(), r[2].get<bool>(), r[3].get<bool>()};
      }
      return out;
    }
  }
  auto out = compute_brick_ranges(volume, grid);
  if (const auto file = cache_file(spec, grid.brick_size(), true)) {
    nlohmann::json ranges = nlohmann::json::array();
    for (const auto& r : out) ranges.push_back({r.lo, r.hi, r.pos_inf, r.neg_inf});
    std::error_code ec;
    std::filesystem::create_directories(file->parent_path(), ec);
    const auto tmp = file->string() + ".partial";
    std::ofstream(tmp) << nlohmann::json{{"stamp", stamp(spec)}, {"ranges", ranges}}.dump() << "\n";
    std::filesystem::rename(tmp, *file, ec);  // a cache: failing to keep it costs time only
    if (ec) std::filesystem::remove(tmp, ec);
  }
  return out;
}

}  // namespace bc
