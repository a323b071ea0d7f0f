#include "host/volume/decoded_copy.h"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <optional>
#include <vector>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "host/io/atomic_file.h"
#include "host/io/json_input.h"
#include "host/volume/memory_volume_source.h"
#include "host/volume/volume_cache.h"

namespace bc {

namespace {

namespace fs = std::filesystem;

// The source file's identity (volume_cache.h) and the grid the raw copy holds.
nlohmann::json stamp(const VolumeSpec& spec, const VolumeInfo& info) {
  nlohmann::json j = volume_stamp(spec);
  j["dims"] = info.dims;
  j["type"] = std::string(to_string(info.type));
  return j;
}

std::shared_ptr<const VolumeSource> open_raw_copy(const fs::path& raw, const VolumeInfo& info) {
  VolumeSpec r;
  r.kind = VolumeSpec::Kind::Raw;
  r.path = raw;
  r.dims = info.dims;
  r.type = info.type;
  r.endian = std::endian::native;  // written from memory as is
  r.spacing = info.spacing;
  r.origin = info.origin;
  return open_volume(r);
}

// Writes the decoded grid to `raw` in z-slabs of about 32 MB (never a second whole copy).
void write_raw(const VolumeSource& source, const fs::path& raw, mode_t mode) {
  const VolumeInfo& info = source.info();
  const std::int64_t slice = info.dims[0] * info.dims[1] * std::int64_t(voxel_size(info.type));
  const std::int64_t slab = std::max<std::int64_t>(1, (std::int64_t{32} << 20) / std::max<std::int64_t>(1, slice));
  AtomicFile out(raw, mode);
  std::vector<std::byte> buffer;
  for (std::int64_t z = 0; z < info.dims[2]; z += slab) {
    const GridBox box{{0, 0, z}, {info.dims[0], info.dims[1], std::min(z + slab, info.dims[2])}};
    buffer.resize(std::size_t(box.count()) * voxel_size(info.type));
    source.read(box, buffer);
    out.write(buffer.data(), buffer.size());
  }
  out.commit();
}

bool raw_copy_matches(const fs::path& raw, const fs::path& meta, const VolumeSpec& spec, const VolumeInfo& info) {
  std::ifstream in(meta, std::ios::binary);
  if (!in) return false;
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::error_code ec;
  return parse_json_or_discarded(text) == stamp(spec, info) &&
         fs::file_size(raw, ec) == std::uintmax_t(info.point_count()) * voxel_size(info.type) && !ec;
}

// A copy found in the cache: marked as used, so the least recently used go first (--cache-max).
std::shared_ptr<const VolumeSource> open_used_copy(const fs::path& raw, const fs::path& meta, const VolumeInfo& info) {
  touch_cache_file(raw);
  touch_cache_file(meta);
  return open_raw_copy(raw, info);
}

}  // namespace

std::shared_ptr<const VolumeSource> open_brick_source(const VolumeSpec& spec) {
  if (spec.kind != VolumeSpec::Kind::File) return open_volume(spec);  // raw and procedural hold no voxels
  const auto dir = user_cache_dir();
  if (!dir) return open_volume(spec);
  const fs::path raw = cache_path_for(*dir, spec.path, ".decoded.raw");
  const fs::path meta = raw.string() + ".json";
  const VolumeInfo header = read_volume_info(spec);  // the header alone
  if (raw_copy_matches(raw, meta, spec, header)) return open_used_copy(raw, meta, header);
  std::error_code ec;
  fs::create_directories(*dir, ec);
  // N agents on one host decode once: the first holds the lock, the others then find the copy.
  const CacheLock lock(raw);
  if (raw_copy_matches(raw, meta, spec, header)) return open_used_copy(raw, meta, header);
  std::shared_ptr<const VolumeSource> source = open_volume(spec);
  if (!dynamic_cast<const MemoryVolumeSource*>(source.get())) return source;  // read from the file directly
  const VolumeInfo info = source->info();
  try {
    const mode_t mode = cache_mode_for(spec.path);
    write_raw(*source, raw, mode);
    write_file_atomically(meta, stamp(spec, info).dump() + "\n", mode);
    trim_cache(raw);
  } catch (const std::exception& e) {
    // A cache: without it the agent renders all the same, holding the decoded volume.
    spdlog::warn("agent: cannot keep a decoded copy of {} in {} ({}): the volume stays in memory", spec.path.string(),
                 dir->string(), e.what());
    return source;
  }
  source.reset();
  return open_raw_copy(raw, info);
}

std::optional<fs::path> existing_decoded_copy(const VolumeSpec& spec) {
  if (spec.kind != VolumeSpec::Kind::File) return std::nullopt;
  const auto dir = user_cache_dir();
  if (!dir) return std::nullopt;
  const fs::path raw = cache_path_for(*dir, spec.path, ".decoded.raw");
  if (raw_copy_matches(raw, raw.string() + ".json", spec, read_volume_info(spec))) return raw;
  return std::nullopt;
}

}  // namespace bc
