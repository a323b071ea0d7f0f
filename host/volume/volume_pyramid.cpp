#include "host/volume/volume_pyramid.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <mutex>
#include <sstream>
#include <thread>
#include <type_traits>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "host/error.h"
#include "host/io/atomic_file.h"
#include "host/volume/brick_grid.h"
#include "host/volume/memory_volume_source.h"
#include "host/volume/raw_volume_source.h"
#include "host/volume/volume_cache.h"
#include "host/volume/volume_checks.h"

namespace bc {
namespace fs = std::filesystem;

namespace {

// contract §13's tent along one axis: out[i] = sum over taps 2i - 1, 2i, 2i + 1 (clamped to
// [0, n - 1]) of (1/4, 1/2, 1/4) times in, for numerator and weight alike. `in` holds the
// finer points [in_lo, in_lo + in_n) of this axis at stride `in_stride`, `lines` lines of it.
struct Axis {
  std::int64_t out_lo, out_n;  // level-l points
  std::int64_t in_lo, in_n;    // finer points held
  std::int64_t n;              // finer points on the axis
};

// One pass: `src` (num, weight pairs) of shape `src_shape` filtered along `axis` into `dst`.
void tent_pass(const std::vector<double>& src, const std::array<std::int64_t, 3>& src_shape, int axis, const Axis& ax,
               std::vector<double>& dst, std::array<std::int64_t, 3>& dst_shape) {
  dst_shape = src_shape;
  dst_shape[axis] = ax.out_n;
  dst.assign(std::size_t(dst_shape[0] * dst_shape[1] * dst_shape[2]) * 2, 0.0);
  const std::int64_t stride_src[3] = {1, src_shape[0], src_shape[0] * src_shape[1]};
  const std::int64_t stride_dst[3] = {1, dst_shape[0], dst_shape[0] * dst_shape[1]};
  static constexpr double kWeight[3] = {0.25, 0.5, 0.25};
  for (std::int64_t z = 0; z < dst_shape[2]; ++z)
    for (std::int64_t y = 0; y < dst_shape[1]; ++y)
      for (std::int64_t x = 0; x < dst_shape[0]; ++x) {
        const std::int64_t p[3] = {x, y, z};
        std::int64_t base = 0;
        for (int a = 0; a < 3; ++a)
          if (a != axis) base += p[a] * stride_src[a];
        const std::int64_t i = ax.out_lo + p[axis];
        double num = 0, weight = 0;
        for (int t = 0; t < 3; ++t) {
          const std::int64_t j = std::clamp<std::int64_t>(2 * i - 1 + t, 0, ax.n - 1) - ax.in_lo;
          const double* s = src.data() + 2 * std::size_t(base + j * stride_src[axis]);
          num += kWeight[t] * s[0];
          weight += kWeight[t] * s[1];
        }
        double* d = dst.data() + 2 * std::size_t(x * stride_dst[0] + y * stride_dst[1] + z * stride_dst[2]);
        d[0] = num;
        d[1] = weight;
      }
}

template <typename T>
void downsample_as(const VolumeSource& finer, const GridBox& out, ValueRange window, std::span<std::byte> dst) {
  const Index3& n = finer.info().dims;
  GridBox in;
  Axis axes[3];
  for (int a = 0; a < 3; ++a) {
    in.lo[a] = std::max<std::int64_t>(0, 2 * out.lo[a] - 1);
    in.hi[a] = std::min<std::int64_t>(n[a], 2 * (out.hi[a] - 1) + 2);
    axes[a] = {out.lo[a], out.extent(a), in.lo[a], in.extent(a), n[a]};
  }
  std::vector<T> voxels(std::size_t(in.count()));
  finer.read(in, std::as_writable_bytes(std::span(voxels)));
  // (value, weight) per finer point: a NaN tap is dropped (weight 0), +-Inf replaced (contract §1).
  std::vector<double> a(voxels.size() * 2);
  for (std::size_t i = 0; i < voxels.size(); ++i) {
    double v = double(voxels[i]);
    if constexpr (std::is_floating_point_v<T>) {
      if (v == std::numeric_limits<double>::infinity()) v = window.hi;
      if (v == -std::numeric_limits<double>::infinity()) v = window.lo;
    }
    const bool nan = std::isnan(v);
    a[2 * i] = nan ? 0.0 : v;
    a[2 * i + 1] = nan ? 0.0 : 1.0;
  }
  // The 27 weights are products of per-axis ones, so the sums separate into three passes; each
  // weight is a multiple of 1/64, so the weight sums are exact.
  std::array<std::int64_t, 3> shape{in.extent(0), in.extent(1), in.extent(2)}, next{};
  std::vector<double> b;
  tent_pass(a, shape, 0, axes[0], b, next);
  tent_pass(b, next, 1, axes[1], a, shape);
  tent_pass(a, shape, 2, axes[2], b, next);
  T* o = reinterpret_cast<T*>(dst.data());
  for (std::size_t i = 0; i < std::size_t(out.count()); ++i) {
    const double num = b[2 * i], weight = b[2 * i + 1];
    if constexpr (std::is_floating_point_v<T>) {
      // contract §13: NaN when the dropped weight 1 - weight is >= 1/2.
      o[i] = weight <= 0.5 ? std::numeric_limits<T>::quiet_NaN() : T(num / weight);
    } else {
      // No NaN: weight is 1. round() rounds halves away from zero; the mean of T values fits T.
      const double r = std::round(num / weight);
      o[i] = T(std::clamp(r, double(std::numeric_limits<T>::lowest()), double(std::numeric_limits<T>::max())));
    }
  }
}

// Writes level dims `out_dims` of `finer`'s next level, in slabs of whole z-planes (each at most
// about 32 MiB), each slab's 64 x 64 columns filtered on the hardware threads; `sink(z0, bytes)`
// takes each slab in order.
void build_level(const VolumeSource& finer, const Index3& out_dims, ValueRange window,
                 const std::function<void(std::int64_t, std::span<const std::byte>)>& sink) {
  const std::size_t vs = voxel_size(finer.info().type);
  const std::int64_t plane = out_dims[0] * out_dims[1];
  const std::int64_t dz =
      std::clamp<std::int64_t>((std::int64_t(32) << 20) / std::max<std::int64_t>(1, plane * vs), 1, 16);
  constexpr std::int64_t kTile = 64;
  const std::int64_t tiles_x = (out_dims[0] + kTile - 1) / kTile, tiles_y = (out_dims[1] + kTile - 1) / kTile;
  const int threads = int(std::clamp(std::thread::hardware_concurrency(), 1u, 16u));
  std::vector<std::byte> slab;
  for (std::int64_t z0 = 0; z0 < out_dims[2]; z0 += dz) {
    const std::int64_t z1 = std::min(out_dims[2], z0 + dz);
    slab.assign(std::size_t(plane * (z1 - z0)) * vs, std::byte{0});
    std::atomic<std::int64_t> next{0};
    std::exception_ptr failure;
    std::mutex failure_mutex;
    auto work = [&] {
      std::vector<std::byte> tile;
      for (std::int64_t t = next++; t < tiles_x * tiles_y; t = next++) {
        try {
          const GridBox box{
              {(t % tiles_x) * kTile, (t / tiles_x) * kTile, z0},
              {std::min(out_dims[0], (t % tiles_x + 1) * kTile), std::min(out_dims[1], (t / tiles_x + 1) * kTile), z1}};
          tile.resize(std::size_t(box.count()) * vs);
          downsample_box(finer, box, window, tile);
          const std::size_t row = std::size_t(box.extent(0)) * vs;
          for (std::int64_t z = box.lo[2]; z < box.hi[2]; ++z)
            for (std::int64_t y = box.lo[1]; y < box.hi[1]; ++y)
              std::memcpy(slab.data() + std::size_t(((z - z0) * out_dims[1] + y) * out_dims[0] + box.lo[0]) * vs,
                          tile.data() + std::size_t(((z - z0) * box.extent(1) + (y - box.lo[1])) * box.extent(0)) * vs,
                          row);
        } catch (...) {
          const std::lock_guard lock(failure_mutex);
          if (!failure) failure = std::current_exception();
        }
      }
    };
    {
      std::vector<std::jthread> pool;
      for (int i = 1; i < threads; ++i) pool.emplace_back(work);
      work();
    }
    if (failure) std::rethrow_exception(failure);
    sink(z0, slab);
  }
}

// What a cached level was made from: the volume's stamp and scene terms, the level, and for
// float32 the window (contract §13: +-Inf are replaced before filtering).
nlohmann::json level_key(const VolumeSpec& spec, const VolumeInfo& base, int level, ValueRange window) {
  nlohmann::json key = {{"stamp", volume_stamp(spec)},
                        {"kind", int(spec.kind)},
                        {"path", spec.path.string()},
                        {"dims", base.dims},
                        {"type", std::string(to_string(base.type))},
                        {"level", level},
                        {"filter", "contract-13-tent"}};
  if (spec.kind == VolumeSpec::Kind::Procedural) key["procedural"] = spec.procedural;
  if (base.type == VoxelType::Float32) key["window"] = {window.lo, window.hi};
  return key;
}

// The cache entry's base name: procedural volumes have no file, so they are named by their terms.
fs::path cache_entry(const fs::path& dir, const VolumeSpec& spec, const VolumeInfo& base, const nlohmann::json& key,
                     int level) {
  const std::string digest = std::to_string(std::hash<std::string>{}(key.dump()));
  const std::string suffix = ".brickcast-level" + std::to_string(level) + "-" + digest + ".raw";
  if (spec.kind != VolumeSpec::Kind::Procedural) return cache_path_for(dir, spec.path, suffix);
  return dir / ("procedural-" + spec.procedural + "-" + dims_string(base.dims) + "-" +
                std::string(to_string(base.type)) + suffix);
}

std::optional<nlohmann::json> read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return std::nullopt;
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return nlohmann::json::parse(ss.str());
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

std::unique_ptr<VolumeSource> open_cached(const fs::path& file, const nlohmann::json& key, const VolumeInfo& info) {
  const auto stored = read_json(file.string() + ".json");
  if (!stored || *stored != key) return nullptr;
  std::error_code ec;
  const auto size = fs::file_size(file, ec);
  if (ec || std::int64_t(size) != grid_bytes(info.dims, info.type, file.string())) return nullptr;
  return std::make_unique<RawVolumeSource>(info, RawLayout{file, 0, std::endian::native}, file);
}

// The OME-Zarr group's own level `level` below spec's, when it lies on contract §13's grid:
// spacing 2^level times the base's, and per axis n_l or n_l - 1 points (a pyramid that halves
// the points, rounding down, lacks §13's last point: reads there repeat its last one).
class ClampedLevel final : public VolumeSource {
 public:
  ClampedLevel(std::unique_ptr<VolumeSource> inner, const VolumeInfo& info) : inner_(std::move(inner)), info_(info) {}
  const VolumeInfo& info() const override { return info_; }
  void read(const GridBox& box, std::span<std::byte> dst) const override {
    const Index3& have = inner_->info().dims;
    GridBox in = box;
    for (int a = 0; a < 3; ++a) in.hi[a] = std::min(box.hi[a], have[a]);
    if (in == box) return inner_->read(box, dst);
    const std::size_t vs = voxel_size(info_.type);
    std::vector<std::byte> buf(std::size_t(in.count()) * vs);
    inner_->read(in, buf);
    std::byte* o = dst.data();
    for (std::int64_t z = box.lo[2]; z < box.hi[2]; ++z)
      for (std::int64_t y = box.lo[1]; y < box.hi[1]; ++y)
        for (std::int64_t x = box.lo[0]; x < box.hi[0]; ++x, o += vs) {
          const std::int64_t p[3] = {std::min(x, in.hi[0] - 1) - in.lo[0], std::min(y, in.hi[1] - 1) - in.lo[1],
                                     std::min(z, in.hi[2] - 1) - in.lo[2]};
          std::memcpy(o, buf.data() + std::size_t((p[2] * in.extent(1) + p[1]) * in.extent(0) + p[0]) * vs, vs);
        }
  }
  ValueRange default_window() const override { return inner_->default_window(); }
  std::string describe() const override { return inner_->describe(); }

 private:
  std::unique_ptr<VolumeSource> inner_;
  VolumeInfo info_;
};

std::unique_ptr<VolumeSource> ome_level(const VolumeSpec& spec, const VolumeInfo& base, const VolumeInfo& want,
                                        int level) {
  if (spec.kind != VolumeSpec::Kind::Zarr || spec.axes_xyz) return nullptr;
  VolumeSpec s = spec;
  s.level = spec.level + level;
  s.spacing.reset();
  s.origin.reset();
  VolumeSpec s0 = s;
  s0.level = spec.level;
  std::unique_ptr<VolumeSource> v;
  VolumeInfo base_file;
  try {
    base_file = read_volume_info(s0);
    v = open_volume(s);
  } catch (const Error&) {
    return nullptr;  // no such level, or one the reader refuses: built instead
  }
  const VolumeInfo& got = v->info();
  if (got.type != base.type) return nullptr;
  for (int a = 0; a < 3; ++a) {
    if (got.dims[a] != want.dims[a] && got.dims[a] != want.dims[a] - 1) return nullptr;
    const double ratio = got.spacing[a] / base_file.spacing[a];
    if (std::abs(ratio - double(std::int64_t(1) << level)) > 1e-6 * ratio) return nullptr;
  }
  return std::make_unique<ClampedLevel>(std::move(v), want);
}

}  // namespace

void downsample_box(const VolumeSource& finer, const GridBox& out, ValueRange window, std::span<std::byte> dst) {
  if (dst.size() != std::size_t(out.count()) * voxel_size(finer.info().type))
    throw Error("downsample_box: buffer does not match the box");
  switch (finer.info().type) {
    case VoxelType::UInt8:
      return downsample_as<std::uint8_t>(finer, out, window, dst);
    case VoxelType::UInt16:
      return downsample_as<std::uint16_t>(finer, out, window, dst);
    case VoxelType::Int16:
      return downsample_as<std::int16_t>(finer, out, window, dst);
    case VoxelType::Float32:
      return downsample_as<float>(finer, out, window, dst);
  }
}

VolumePyramid::VolumePyramid(const VolumeSpec& spec, const VolumeSource& base, int max_level, ValueRange window)
    : base_(base) {
  const VolumeInfo& info0 = base.info();
  for (int l = 1; l <= max_level; ++l) {
    const VolumeSource& finer = level(l - 1);
    VolumeInfo info = info0;
    info.dims = level_dims(info0.dims, l);
    info.spacing = info0.spacing * double(std::int64_t(1) << l);
    if (auto ome = ome_level(spec, info0, info, l)) {
      levels_.push_back(std::move(ome));
      origins_.push_back("ome-zarr level " + std::to_string(spec.level + l));
      continue;
    }
    const nlohmann::json key = level_key(spec, info0, l, window);
    // Only a spec that names its voxels keys a cache entry (a source built in memory, as the
    // tests' and the study's, comes with a default procedural spec that does not).
    const bool named = spec.kind != VolumeSpec::Kind::Procedural ||
                       (!spec.procedural.empty() && spec.dims == info0.dims && spec.type == info0.type);
    const auto dir = named ? user_cache_dir() : std::nullopt;
    if (!dir) {
      // No cache folder (or nothing to key it by): the level in memory (an eighth of the one below).
      std::vector<std::byte> voxels(std::size_t(grid_bytes(info.dims, info.type, "pyramid level")));
      const std::size_t plane = std::size_t(info.dims[0] * info.dims[1]) * voxel_size(info.type);
      build_level(finer, info.dims, window, [&](std::int64_t z0, std::span<const std::byte> slab) {
        std::memcpy(voxels.data() + std::size_t(z0) * plane, slab.data(), slab.size());
      });
      levels_.push_back(std::make_unique<MemoryVolumeSource>(info, std::move(voxels), "pyramid level"));
      origins_.push_back("memory");
      continue;
    }
    const fs::path file = cache_entry(*dir, spec, info0, key, l);
    if (auto hit = open_cached(file, key, info)) {
      touch_cache_file(file);
      levels_.push_back(std::move(hit));
      origins_.push_back("cache " + file.string());
      continue;
    }
    std::error_code ec;
    fs::create_directories(dir->string(), ec);
    const CacheLock lock(file);
    if (auto hit = open_cached(file, key, info)) {  // another process built it meanwhile
      levels_.push_back(std::move(hit));
      origins_.push_back("cache " + file.string());
      continue;
    }
    const fs::path tmp = file.string() + ".tmp" + std::to_string(::getpid());
    const mode_t mode = spec.kind == VolumeSpec::Kind::Procedural ? 0644 : cache_mode_for(spec.path);
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, mode);
    if (fd < 0)
      throw Error("pyramid level " + std::to_string(l) + ": cannot create " + tmp.string() + ": " +
                  std::strerror(errno));
    const std::size_t plane = std::size_t(info.dims[0] * info.dims[1]) * voxel_size(info.type);
    try {
      build_level(finer, info.dims, window, [&](std::int64_t z0, std::span<const std::byte> slab) {
        std::size_t done = 0;
        while (done < slab.size()) {
          const ssize_t n = ::pwrite(fd, slab.data() + done, slab.size() - done, off_t(std::size_t(z0) * plane + done));
          if (n < 0 && errno == EINTR) continue;
          if (n <= 0)
            throw Error("pyramid level " + std::to_string(l) + ": cannot write " + tmp.string() + ": " +
                        std::strerror(errno));
          done += std::size_t(n);
        }
      });
    } catch (...) {
      ::close(fd);
      fs::remove(tmp, ec);
      throw;
    }
    ::close(fd);
    fs::rename(tmp, file, ec);
    if (ec) throw Error("pyramid level " + std::to_string(l) + ": cannot rename " + tmp.string() + ": " + ec.message());
    write_file_atomically(file.string() + ".json", key.dump() + "\n", mode);
    trim_cache(file);
    spdlog::info("pyramid: built level {} ({}) of {} into {}", l, dims_string(info.dims), base.describe(),
                 file.string());
    levels_.push_back(std::make_unique<RawVolumeSource>(info, RawLayout{file, 0, std::endian::native}, file));
    origins_.push_back("built " + file.string());
  }
}

VolumePyramid::~VolumePyramid() = default;

}  // namespace bc
