#include "agent/frame_assets_decoded.h"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "host/volume/memory_volume_source.h"

namespace bc {

namespace {

namespace fs = std::filesystem;

// The folder brick_ranges.h keeps its fallback caches in.
std::optional<fs::path> cache_dir() {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  const char* home = std::getenv("HOME");
  if (xdg && *xdg) return fs::path(xdg) / "brickcast";
  if (home && *home) return fs::path(home) / ".cache" / "brickcast";
  return std::nullopt;
}

// The source file's identity and the grid the raw copy holds.
nlohmann::json stamp(const VolumeSpec& spec, const VolumeInfo& info) {
  std::error_code ec;
  const auto size = fs::file_size(spec.path, ec);
  const auto mtime = fs::last_write_time(spec.path, ec).time_since_epoch().count();
  return {{"size", size}, {"mtime", mtime}, {"dims", info.dims}, {"type", std::string(to_string(info.type))}};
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
void write_raw(const VolumeSource& source, const fs::path& raw) {
  const VolumeInfo& info = source.info();
  const std::int64_t slice = info.dims[0] * info.dims[1] * std::int64_t(voxel_size(info.type));
  const std::int64_t slab = std::max<std::int64_t>(1, (std::int64_t{32} << 20) / std::max<std::int64_t>(1, slice));
  const fs::path tmp = raw.string() + ".partial." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary);
    std::vector<std::byte> buffer;
    for (std::int64_t z = 0; z < info.dims[2] && out; z += slab) {
      const GridBox box{{0, 0, z}, {info.dims[0], info.dims[1], std::min(z + slab, info.dims[2])}};
      buffer.resize(std::size_t(box.count()) * voxel_size(info.type));
      source.read(box, buffer);
      out.write(reinterpret_cast<const char*>(buffer.data()), std::streamsize(buffer.size()));
    }
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw std::runtime_error("cannot write " + tmp.string());
    }
  }
  fs::rename(tmp, raw);
}

}  // namespace

std::shared_ptr<const VolumeSource> open_brick_source(const VolumeSpec& spec) {
  if (spec.kind != VolumeSpec::Kind::File) return open_volume(spec);  // raw and procedural hold no voxels
  const auto dir = cache_dir();
  if (!dir) return open_volume(spec);
  std::string flat = fs::absolute(spec.path).string();
  std::replace(flat.begin(), flat.end(), '/', '_');
  const fs::path raw = *dir / (flat + ".decoded.raw");
  const fs::path meta = raw.string() + ".json";
  {
    const VolumeInfo info = read_volume_info(spec);  // the header alone
    std::ifstream in(meta);
    const auto doc = nlohmann::json::parse(in, nullptr, false);
    std::error_code ec;
    if (!doc.is_discarded() && doc == stamp(spec, info) &&
        fs::file_size(raw, ec) == std::uintmax_t(info.point_count()) * voxel_size(info.type) && !ec)
      return open_raw_copy(raw, info);
  }
  std::shared_ptr<const VolumeSource> source = open_volume(spec);
  if (!dynamic_cast<const MemoryVolumeSource*>(source.get())) return source;  // read from the file directly
  const VolumeInfo info = source->info();
  try {
    std::error_code ec;
    fs::create_directories(*dir, ec);
    write_raw(*source, raw);
    const fs::path tmp = meta.string() + ".partial." + std::to_string(::getpid());
    std::ofstream(tmp) << stamp(spec, info).dump() << "\n";
    fs::rename(tmp, meta);
  } catch (const std::exception& e) {
    // A cache: without it the agent renders all the same, holding the decoded volume.
    spdlog::warn("agent: cannot keep a decoded copy of {} in {} ({}): the volume stays in memory", spec.path.string(),
                 dir->string(), e.what());
    return source;
  }
  source.reset();
  return open_raw_copy(raw, info);
}

}  // namespace bc
