#include "host/volume/brick_ranges.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <mutex>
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

// The cache file of the ranges of bricks of `brick_size` (at pyramid `level`, contract §13).
std::optional<std::filesystem::path> cache_file(const VolumeSpec& spec, std::int64_t brick_size, bool for_writing,
                                                int level = 0) {
  if (spec.kind == VolumeSpec::Kind::Procedural) return std::nullopt;
  const std::string suffix = ".brickcast-ranges-b" + std::to_string(brick_size) +
                             (level > 0 ? "-level" + std::to_string(level) : std::string()) + ".json";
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

// The volume's grid points, saturating (dims may multiply past 2^64): the most a histogram counts.
std::uint64_t point_count(const Index3& dims) {
  std::uint64_t n = 1;
  for (std::int64_t d : dims) {
    if (n > std::numeric_limits<std::uint64_t>::max() / std::uint64_t(d))
      return std::numeric_limits<std::uint64_t>::max();
    n *= std::uint64_t(d);
  }
  return n;
}

struct CachedSurvey {
  std::vector<BrickValueRange> ranges;
  std::optional<ValueHistogram> histogram;  // absent in caches written before it was kept
};

std::optional<ValueHistogram> read_histogram(const nlohmann::json& h, const std::vector<BrickValueRange>& ranges,
                                             const Index3& dims) {
  if (!h.is_object() || !h.contains("lo") || !h.contains("hi") || !h.contains("counts")) return std::nullopt;
  const auto &lo = h["lo"], &hi = h["hi"], &counts = h["counts"];
  if (!lo.is_number() || !hi.is_number() || !counts.is_array() || counts.size() != std::size_t(kHistogramBins))
    return std::nullopt;
  ValueHistogram out;
  out.lo = lo.get<double>();
  out.hi = hi.get<double>();
  for (std::size_t i = 0; i < counts.size(); ++i) {
    if (!counts[i].is_number_unsigned()) return std::nullopt;
    out.counts[i] = counts[i].get<std::uint64_t>();
  }
  // Its range is the ranges' own (§1.1): a histogram of another volume or brick split is a miss.
  const ValueRange w = window_of_ranges(ranges);
  if (!histogram_problem(out, point_count(dims)).empty() || out.lo != w.lo || out.hi != w.hi) return std::nullopt;
  return out;
}

// The cached ranges (and histogram) when the file is one we wrote for this very volume (and, for
// a level's, `key`); anything else (another stamp or key, a wrong count, a malformed entry) is
// a miss, never an error.
std::optional<CachedSurvey> read_cache(const std::filesystem::path& file, const VolumeSpec& spec, std::size_t n,
                                       const Index3& dims, const nlohmann::json& key = nullptr) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return std::nullopt;
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto doc = parse_json_or_discarded(text);
  if (!doc.is_object() || !doc.contains("stamp") || doc["stamp"] != volume_stamp(spec) || !doc.contains("ranges"))
    return std::nullopt;
  if (!key.is_null() && (!doc.contains("key") || doc["key"] != key)) return std::nullopt;
  const auto& ranges = doc["ranges"];
  if (!ranges.is_array() || ranges.size() != n) return std::nullopt;
  CachedSurvey cached;
  std::vector<BrickValueRange>& out = cached.ranges;
  out.resize(n);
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
  if (doc.contains("histogram")) cached.histogram = read_histogram(doc["histogram"], out, dims);
  return cached;
}

// The grid points a brick owns (contract §4): its points less the plane it shares with the next
// brick on each axis, so that every grid point is counted once.
GridBox owned_points(const BrickGrid& grid, const Index3& brick) {
  GridBox box = grid.points(brick);
  for (int a = 0; a < 3; ++a)
    if (!grid.is_last(brick, a)) box.hi[a] -= 1;
  return box;
}

template <typename T, typename F>
void for_owned(const BrickData& b, const GridBox& own, F&& f) {
  const std::int64_t ex = b.points.extent(0), ey = b.points.extent(1);
  for (std::int64_t z = own.lo[2]; z < own.hi[2]; ++z)
    for (std::int64_t y = own.lo[1]; y < own.hi[1]; ++y) {
      const std::byte* row = b.voxels.data() + std::size_t(((z - b.points.lo[2]) * ey + (y - b.points.lo[1])) * ex +
                                                           (own.lo[0] - b.points.lo[0])) *
                                                   sizeof(T);
      for (std::int64_t x = 0; x < own.extent(0); ++x) {
        T v;
        std::memcpy(&v, row + std::size_t(x) * sizeof(T), sizeof(T));
        f(v);
      }
    }
}

// Integer voxels are counted by exact value in the first pass (their bins follow once the range
// is known); float32 voxels are binned in a second pass over the bricks.
template <typename T>
constexpr std::size_t exact_slots() {
  if constexpr (std::is_floating_point_v<T>) return 0;
  return std::size_t(1) << (8 * sizeof(T));
}
template <typename T>
std::size_t exact_slot(T v) {
  return std::size_t(std::int64_t(v) - std::int64_t(std::numeric_limits<T>::min()));
}

// Runs `work(id, local)` for every brick on one thread per core (sources read boxes
// concurrently: files with pread, procedural ones by formula), each thread with its own
// `Local`, which `merge` then folds in under a lock.
template <typename Local, typename Work, typename Merge>
void over_bricks(const BrickGrid& grid, Local init, Work work, Merge merge) {
  const int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::atomic<std::int64_t> next{0};
  std::mutex m;
  auto run = [&] {
    Local local = init;
    for (std::int64_t id; (id = next++) < grid.brick_count();) work(id, local);
    const std::lock_guard lock(m);
    merge(local);
  };
  std::vector<std::jthread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(run);
  run();
}

template <typename T>
BrickSurvey survey_as(const VolumeSource& volume, const BrickGrid& grid) {
  BrickSurvey out;
  out.ranges.resize(static_cast<std::size_t>(grid.brick_count()));
  std::vector<std::uint64_t> exact(exact_slots<T>(), 0);
  over_bricks(
      grid, std::vector<std::uint64_t>(exact_slots<T>(), 0),
      [&](std::int64_t id, std::vector<std::uint64_t>& local) {
        const Index3 brick = grid.index(id);
        const BrickData b = load_brick(volume, grid, brick);
        out.ranges[std::size_t(id)] = range_of<T>(b.voxels);
        if constexpr (!std::is_floating_point_v<T>)
          for_owned<T>(b, owned_points(grid, brick), [&](T v) { ++local[exact_slot(v)]; });
      },
      [&](const std::vector<std::uint64_t>& local) {
        for (std::size_t i = 0; i < local.size(); ++i) exact[i] += local[i];
      });
  ValueHistogram& h = out.histogram;
  const ValueRange w = window_of_ranges(out.ranges);
  h.lo = w.lo;
  h.hi = w.hi;
  if constexpr (!std::is_floating_point_v<T>) {
    for (std::size_t i = 0; i < exact.size(); ++i)
      if (exact[i])
        h.counts[std::size_t(h.bin_of(double(std::int64_t(i) + std::int64_t(std::numeric_limits<T>::min()))))] +=
            exact[i];
  } else {
    using Bins = std::array<std::uint64_t, kHistogramBins>;
    over_bricks(
        grid, Bins{},
        [&](std::int64_t id, Bins& local) {
          const Index3 brick = grid.index(id);
          if (!(out.ranges[std::size_t(id)].lo <= out.ranges[std::size_t(id)].hi)) return;  // no finite value
          const BrickData b = load_brick(volume, grid, brick);
          for_owned<T>(b, owned_points(grid, brick), [&](T v) {
            if (std::isfinite(v)) ++local[std::size_t(h.bin_of(double(v)))];
          });
        },
        [&](const Bins& local) {
          for (std::size_t i = 0; i < local.size(); ++i) h.counts[i] += local[i];
        });
  }
  return out;
}

}  // namespace

BrickSurvey compute_brick_survey(const VolumeSource& volume, const BrickGrid& grid) {
  switch (volume.info().type) {
    case VoxelType::UInt8:
      return survey_as<std::uint8_t>(volume, grid);
    case VoxelType::UInt16:
      return survey_as<std::uint16_t>(volume, grid);
    case VoxelType::Int16:
      return survey_as<std::int16_t>(volume, grid);
    case VoxelType::Float32:
      return survey_as<float>(volume, grid);
  }
  throw Error("unknown voxel type");
}

std::vector<BrickValueRange> compute_brick_ranges(const VolumeSource& volume, const BrickGrid& grid) {
  return compute_brick_survey(volume, grid).ranges;
}

std::vector<BrickValueRange> compute_level_ranges(const VolumeSource& level_source, const BrickGrid& grid, int level) {
  std::vector<BrickValueRange> out(static_cast<std::size_t>(grid.brick_count()));
  const VoxelType type = level_source.info().type;
  over_bricks(
      grid, 0,
      [&](std::int64_t id, int&) {
        const BrickData b = load_brick(level_source, grid, grid.index(id), 0, level);
        BrickValueRange& r = out[std::size_t(id)];
        switch (type) {
          case VoxelType::UInt8:
            r = range_of<std::uint8_t>(b.voxels);
            break;
          case VoxelType::UInt16:
            r = range_of<std::uint16_t>(b.voxels);
            break;
          case VoxelType::Int16:
            r = range_of<std::int16_t>(b.voxels);
            break;
          case VoxelType::Float32:
            r = range_of<float>(b.voxels);
            break;
        }
      },
      [](int) {});
  return out;
}

namespace {

nlohmann::json ranges_json(const std::vector<BrickValueRange>& ranges) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& r : ranges) out.push_back({bound(r.lo), bound(r.hi), r.pos_inf, r.neg_inf});
  return out;
}

// One cache entry's protocol: `read(file)` from the file when it holds what is wanted, else
// computed (N agents on one host compute once: the others wait on the lock, then read it) and
// written as `doc(result)` (its stamp added).
template <typename T, typename Read, typename Compute, typename Doc>
T cached(const VolumeSpec& spec, std::int64_t brick_size, int level, Read&& read, Compute&& compute, Doc&& doc) {
  if (const auto file = cache_file(spec, brick_size, false, level)) {
    if (std::optional<T> hit = read(*file)) {
      touch_cache_file(*file);
      return std::move(*hit);
    }
  }
  const auto file = cache_file(spec, brick_size, true, level);
  std::optional<CacheLock> lock;
  if (file) {
    std::error_code ec;
    std::filesystem::create_directories(file->parent_path(), ec);
    lock.emplace(*file);
    if (std::optional<T> hit = read(*file)) return std::move(*hit);
  }
  T out = compute();
  if (file) {
    nlohmann::json d = doc(out);
    d["stamp"] = volume_stamp(spec);
    try {
      write_file_atomically(*file, d.dump() + "\n", cache_mode_for(spec.path));
      trim_cache(*file);
    } catch (const Error&) {
      // A cache: failing to keep it costs time only.
    }
  }
  return out;
}

BrickSurvey cached_survey(const VolumeSpec& spec, const VolumeSource& volume, const BrickGrid& grid,
                          bool want_histogram) {
  const std::size_t n = static_cast<std::size_t>(grid.brick_count());
  return cached<BrickSurvey>(
      spec, grid.brick_size(), 0,
      [&](const std::filesystem::path& file) -> std::optional<BrickSurvey> {
        std::optional<CachedSurvey> c = read_cache(file, spec, n, grid.dims());
        if (!c || (want_histogram && !c->histogram)) return std::nullopt;
        return BrickSurvey{std::move(c->ranges), c->histogram.value_or(ValueHistogram{})};
      },
      [&] { return compute_brick_survey(volume, grid); },
      [](const BrickSurvey& out) {
        return nlohmann::json{
            {"ranges", ranges_json(out.ranges)},
            {"histogram", {{"lo", out.histogram.lo}, {"hi", out.histogram.hi}, {"counts", out.histogram.counts}}}};
      });
}

}  // namespace

std::vector<BrickValueRange> brick_ranges(const VolumeSpec& spec, const VolumeSource& volume, const BrickGrid& grid) {
  return cached_survey(spec, volume, grid, false).ranges;
}

BrickSurvey brick_survey(const VolumeSpec& spec, const VolumeSource& volume, const BrickGrid& grid) {
  return cached_survey(spec, volume, grid, true);
}

std::vector<BrickValueRange> level_brick_ranges(const VolumeSpec& spec, const BrickGrid& grid, int level,
                                                VoxelType type, ValueRange window,
                                                const std::function<const VolumeSource&()>& level_source) {
  if (level <= 0) throw Error("level_brick_ranges: level " + std::to_string(level) + " is not a pyramid level");
  // What the level's values depend on besides the volume (contract §13): its filter and, for
  // float32, the window its infinities took before filtering.
  nlohmann::json key = {{"level", level}, {"filter", "contract-13-tent"}};
  if (type == VoxelType::Float32) key["window"] = {window.lo, window.hi};
  const std::size_t n = static_cast<std::size_t>(grid.brick_count());
  return cached<std::vector<BrickValueRange>>(
      spec, grid.brick_size(), level,
      [&](const std::filesystem::path& file) -> std::optional<std::vector<BrickValueRange>> {
        std::optional<CachedSurvey> c = read_cache(file, spec, n, level_dims(grid.dims(), level), key);
        if (!c) return std::nullopt;
        return std::move(c->ranges);
      },
      [&] { return compute_level_ranges(level_source(), grid, level); },
      [&](const std::vector<BrickValueRange>& out) {
        return nlohmann::json{{"key", key}, {"ranges", ranges_json(out)}};
      });
}

std::optional<std::filesystem::path> cached_brick_ranges_file(const VolumeSpec& spec, const BrickGrid& grid) {
  const std::size_t n = static_cast<std::size_t>(grid.brick_count());
  for (bool for_writing : {false, true})
    if (const auto file = cache_file(spec, grid.brick_size(), for_writing))
      if (read_cache(*file, spec, n, grid.dims())) return file;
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
