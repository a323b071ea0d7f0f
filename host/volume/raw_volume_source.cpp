#include "host/volume/raw_volume_source.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <vector>

#include "host/error.h"
#include "host/volume/volume_checks.h"
#include "host/volume/volume_spec.h"

namespace bc {
namespace {

std::string file_label(const std::filesystem::path& p) { return "file " + p.string(); }

// The largest span of rows read in one call (bytes; 8 MiB holds a 66-row span of a 32768-wide
// uint16 volume).
constexpr std::int64_t kRawSpanBytes = std::int64_t(8) << 20;

}  // namespace

void byte_swap(std::span<std::byte> voxels, std::size_t size) {
  if (size < 2) return;
  for (std::size_t i = 0; i + size <= voxels.size(); i += size)
    std::reverse(voxels.begin() + i, voxels.begin() + i + size);
}

RawVolumeSource::RawVolumeSource(const VolumeInfo& info, const RawLayout& layout,
                                 const std::filesystem::path& source_file)
    : info_(info), layout_(layout), source_file_(source_file), label_(file_label(source_file)) {
  validate_info(info_, label_);
  const std::string data = file_label(layout_.data_file);
  file_.fd = ::open(layout_.data_file.c_str(), O_RDONLY | O_CLOEXEC);
  if (file_.fd < 0) {
    const bool detached = source_file_ != layout_.data_file;
    throw Error(data + ": cannot open" + (detached ? " (the data file named by " + label_ + ")" : std::string()) +
                ": " + std::strerror(errno));
  }
  struct stat st {};
  if (::fstat(file_.fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    throw Error(data + ": not a regular file");
  }
  const std::int64_t voxel_bytes = grid_bytes(info_.dims, info_.type, label_);
  const std::int64_t expected = checked_add(layout_.offset, voxel_bytes, label_);
  if (st.st_size < expected) {
    throw Error(data + ": truncated data: expected " + std::to_string(expected) + " bytes, found " +
                std::to_string(st.st_size) + " (" + std::to_string(layout_.offset) + " header + " +
                dims_string(info_.dims) + " " + std::string(to_string(info_.type)) + ")");
  }
}

RawVolumeSource::FileHandle::~FileHandle() {
  if (fd >= 0) ::close(fd);
}

void RawVolumeSource::read_exact(std::byte* dst, std::int64_t bytes, std::int64_t offset) const {
  while (bytes > 0) {
    const ssize_t n = ::pread(file_.fd, dst, static_cast<std::size_t>(bytes), offset);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw Error(file_label(layout_.data_file) + ": read failed: " + std::strerror(errno));
    // The size was checked at open; a short read now means the file shrank underneath us.
    if (n == 0) throw Error(file_label(layout_.data_file) + ": truncated data: file shrank while open");
    dst += n;
    bytes -= n;
    offset += n;
  }
}

void RawVolumeSource::read(const GridBox& box, std::span<std::byte> dst) const {
  const auto vs = static_cast<std::int64_t>(voxel_size(info_.type));
  const Index3& d = info_.dims;
  if (box.empty() || dst.size() != static_cast<std::size_t>(box.count() * vs))
    throw Error(label_ + ": read buffer does not match the box");
  for (int a = 0; a < 3; ++a)
    if (box.lo[a] < 0 || box.hi[a] > d[a]) throw Error(label_ + ": read box outside the volume");
  // Coalesce: full rows make each z-slab of the box contiguous, full slabs the whole box.
  const bool full_x = box.extent(0) == d[0];
  const bool full_xy = full_x && box.extent(1) == d[1];
  const std::int64_t run = full_xy ? box.count() : full_x ? d[0] * box.extent(1) : box.extent(0);
  // Otherwise a slab's rows are read in one pread of the span from its first row to its last
  // when that span is small: one call instead of one per row (a 64-cell brick's 66 x 66 rows
  // cost ~1 us each in system calls, most of its read), and rows shorter than a page touch
  // every page of the span anyway.
  const std::int64_t span = (box.extent(1) - 1) * d[0] + box.extent(0);
  const bool by_span = !full_x && box.extent(1) > 1 && span * vs <= kRawSpanBytes;
  std::vector<std::byte> slab(by_span ? std::size_t(span * vs) : 0);
  std::byte* out = dst.data();
  for (std::int64_t k = box.lo[2]; k < box.hi[2]; ++k) {
    if (by_span) {
      read_exact(slab.data(), span * vs, layout_.offset + ((k * d[1] + box.lo[1]) * d[0] + box.lo[0]) * vs);
      for (std::int64_t j = 0; j < box.extent(1); ++j, out += run * vs)
        std::memcpy(out, slab.data() + j * d[0] * vs, std::size_t(run * vs));
      continue;
    }
    for (std::int64_t j = box.lo[1]; j < box.hi[1]; ++j) {
      const std::int64_t index = (k * d[1] + j) * d[0] + box.lo[0];
      read_exact(out, run * vs, layout_.offset + index * vs);
      out += run * vs;
      if (full_x) break;
    }
    if (full_xy) break;
  }
  if (layout_.endian != std::endian::native) byte_swap(dst, static_cast<std::size_t>(vs));
}

std::string RawVolumeSource::describe() const {
  return source_file_.filename().string() + " " + dims_string(info_.dims) + " " + std::string(to_string(info_.type));
}

std::unique_ptr<VolumeSource> open_raw_volume(const VolumeSpec& spec) {
  const std::string label = file_label(spec.path);
  if (spec.header_bytes < 0) throw Error(label + ": header_bytes must be >= 0");
  VolumeInfo info;
  info.dims = spec.dims;
  info.type = spec.type;
  apply_overrides(info, spec);
  validate_info(info, label);
  auto source =
      std::make_unique<RawVolumeSource>(info, RawLayout{spec.path, spec.header_bytes, spec.endian}, spec.path);
  // The scene's dims are a claim about the file: a larger file means they are wrong too.
  std::error_code ec;
  const auto size = static_cast<std::int64_t>(std::filesystem::file_size(spec.path, ec));
  const std::int64_t expected = spec.header_bytes + grid_bytes(info.dims, info.type, label);
  if (!ec && size != expected)
    throw Error(label + ": size mismatch: dims " + dims_string(info.dims) + " " + std::string(to_string(info.type)) +
                " with " + std::to_string(spec.header_bytes) + " header bytes need " + std::to_string(expected) +
                " bytes, the file has " + std::to_string(size));
  return source;
}

}  // namespace bc
