#include "test_files.h"

#include <zlib.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace bc::test {

namespace {

template <typename T>
void put(Bytes& out, std::size_t at, T v) {
  std::memcpy(out.data() + at, &v, sizeof(T));
}

}  // namespace

Bytes make_voxels(const Index3& dims, VoxelType type) {
  const std::size_t n = static_cast<std::size_t>(dims[0] * dims[1] * dims[2]);
  Bytes out(n * voxel_size(type));
  for (std::size_t i = 0; i < n; ++i) {
    const auto v = static_cast<std::int64_t>(i * 7919 % 65521);
    switch (type) {
      case VoxelType::UInt8:
        put(out, i, static_cast<std::uint8_t>(v % 251));
        break;
      case VoxelType::UInt16:
        put(out, 2 * i, static_cast<std::uint16_t>(v));
        break;
      case VoxelType::Int16:
        put(out, 2 * i, static_cast<std::int16_t>(v - 32000));
        break;
      case VoxelType::Float32:
        put(out, 4 * i, static_cast<float>(v) * 0.125f - 100.0f);
        break;
    }
  }
  return out;
}

Bytes to_big_endian(Bytes voxels, VoxelType type) {
  const std::size_t s = voxel_size(type);
  for (std::size_t i = 0; i + s <= voxels.size(); i += s) std::reverse(voxels.begin() + i, voxels.begin() + i + s);
  return voxels;
}

namespace {

Bytes deflate_with(const Bytes& data, int window_bits) {
  z_stream zs{};
  if (deflateInit2(&zs, Z_DEFAULT_COMPRESSION, Z_DEFLATED, window_bits, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw std::runtime_error("deflateInit2 failed");
  Bytes out(deflateBound(&zs, data.size()) + 64);
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<std::byte*>(data.data()));
  zs.avail_in = static_cast<uInt>(data.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  const int rc = deflate(&zs, Z_FINISH);
  deflateEnd(&zs);
  if (rc != Z_STREAM_END) throw std::runtime_error("deflate failed");
  out.resize(zs.total_out);
  return out;
}

}  // namespace

Bytes gzip(const Bytes& data) { return deflate_with(data, 15 + 16); }
Bytes zlib_deflate(const Bytes& data) { return deflate_with(data, 15); }

Bytes as_bytes(const std::string& s) {
  Bytes b(s.size());
  std::memcpy(b.data(), s.data(), s.size());
  return b;
}

Bytes concat(const Bytes& a, const Bytes& b) {
  Bytes out = a;
  out.insert(out.end(), b.begin(), b.end());
  return out;
}

void write_file(const std::filesystem::path& path, const Bytes& data) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

Bytes nifti_header(const std::array<std::int64_t, 4>& dims, int ndim, int datatype, int bitpix,
                   const glm::dvec3& spacing, bool big_endian) {
  Bytes h(352);
  auto fix = [&](std::size_t at, std::size_t size) {
    if (big_endian) std::reverse(h.begin() + at, h.begin() + at + size);
  };
  auto i32 = [&](std::size_t at, std::int32_t v) {
    put(h, at, v);
    fix(at, 4);
  };
  auto i16 = [&](std::size_t at, std::int16_t v) {
    put(h, at, v);
    fix(at, 2);
  };
  auto f32 = [&](std::size_t at, float v) {
    put(h, at, v);
    fix(at, 4);
  };
  i32(0, 348);
  i16(40, static_cast<std::int16_t>(ndim));
  for (int a = 0; a < 7; ++a)
    i16(42 + 2 * a, static_cast<std::int16_t>(a < 4 ? std::max<std::int64_t>(dims[a], 1) : 1));
  i16(70, static_cast<std::int16_t>(datatype));
  i16(72, static_cast<std::int16_t>(bitpix));
  f32(76, 1.0f);
  for (int a = 0; a < 3; ++a) f32(80 + 4 * a, static_cast<float>(spacing[a]));
  f32(92, 1.0f);
  f32(108, 352.0f);
  f32(112, 1.0f);
  f32(116, 0.0f);
  h[123] = std::byte{2};  // xyzt_units: mm
  std::memcpy(h.data() + 344, "n+1\0", 4);
  return h;
}

int nifti_datatype(VoxelType type) {
  switch (type) {
    case VoxelType::UInt8:
      return 2;
    case VoxelType::Int16:
      return 4;
    case VoxelType::Float32:
      return 16;
    case VoxelType::UInt16:
      return 512;
  }
  return 0;
}

std::string nrrd_type(VoxelType type) {
  switch (type) {
    case VoxelType::UInt8:
      return "uint8";
    case VoxelType::UInt16:
      return "uint16";
    case VoxelType::Int16:
      return "int16";
    case VoxelType::Float32:
      return "float";
  }
  return "";
}

std::string meta_type(VoxelType type) {
  switch (type) {
    case VoxelType::UInt8:
      return "MET_UCHAR";
    case VoxelType::UInt16:
      return "MET_USHORT";
    case VoxelType::Int16:
      return "MET_SHORT";
    case VoxelType::Float32:
      return "MET_FLOAT";
  }
  return "";
}

VolumeSpec file_spec(const std::filesystem::path& path) {
  VolumeSpec spec;
  spec.kind = VolumeSpec::Kind::File;
  spec.path = path;
  return spec;
}

Bytes read_box(const VolumeSource& source, const GridBox& box) {
  Bytes out(static_cast<std::size_t>(box.count()) * voxel_size(source.info().type));
  source.read(box, out);
  return out;
}

Bytes read_all(const VolumeSource& source) { return read_box(source, source.info().whole()); }

Bytes cut(const Bytes& whole, const Index3& dims, const GridBox& box, std::size_t vs) {
  Bytes out;
  out.reserve(static_cast<std::size_t>(box.count()) * vs);
  for (std::int64_t k = box.lo[2]; k < box.hi[2]; ++k)
    for (std::int64_t j = box.lo[1]; j < box.hi[1]; ++j) {
      const auto at = static_cast<std::size_t>((k * dims[1] + j) * dims[0] + box.lo[0]) * vs;
      out.insert(out.end(), whole.begin() + at, whole.begin() + at + static_cast<std::size_t>(box.extent(0)) * vs);
    }
  return out;
}

}  // namespace bc::test
