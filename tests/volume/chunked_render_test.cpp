// End to end: one volume stored as raw, as Zarr (zstd, blosc) and as chunked gzip HDF5, with
// chunks that do not line up with the bricks, renders the very same image from each scene
// (bricked CPU caster, in process), bit for bit.
#include <blosc.h>
#include <gtest/gtest.h>
#include <zstd.h>

#include <cstring>
#include <fstream>

#include <nlohmann/json.hpp>

#include "agent/cpu/cpu_brick_renderer.h"
#include "hdf5_writer.h"
#include "host/composite/cpu_compositor.h"
#include "host/frame/local_frame.h"
#include "host/scene/scene_parser.h"
#include "host/volume/volume_source.h"
#include "test_files.h"

namespace bc {
namespace {

using nlohmann::json;
using test::Bytes;
namespace fs = std::filesystem;

constexpr Index3 kDims{40, 36, 32};
constexpr Index3 kChunk{12, 10, 9};  // x, y, z: across the 16-cell bricks

void write_zarr(const fs::path& dir, const Bytes& voxels, const std::string& compressor) {
  fs::create_directories(dir);
  json c = compressor == "zstd" ? json{{"id", "zstd"}, {"level", 1}}
                                : json{{"id", "blosc"}, {"cname", "lz4"}, {"clevel", 5}, {"shuffle", 1}};
  const json meta = {{"zarr_format", 2},
                     {"shape", {kDims[2], kDims[1], kDims[0]}},
                     {"chunks", {kChunk[2], kChunk[1], kChunk[0]}},
                     {"dtype", "<u2"},
                     {"order", "C"},
                     {"fill_value", 0},
                     {"filters", nullptr},
                     {"compressor", c}};
  test::write_file(dir / ".zarray", test::as_bytes(meta.dump()));
  for (std::int64_t cz = 0; cz * kChunk[2] < kDims[2]; ++cz)
    for (std::int64_t cy = 0; cy * kChunk[1] < kDims[1]; ++cy)
      for (std::int64_t cx = 0; cx * kChunk[0] < kDims[0]; ++cx) {
        Bytes raw(std::size_t(kChunk[0] * kChunk[1] * kChunk[2]) * 2);
        for (std::int64_t z = 0; z < kChunk[2]; ++z)
          for (std::int64_t y = 0; y < kChunk[1]; ++y)
            for (std::int64_t x = 0; x < kChunk[0]; ++x) {
              const std::int64_t gx = cx * kChunk[0] + x, gy = cy * kChunk[1] + y, gz = cz * kChunk[2] + z;
              if (gx >= kDims[0] || gy >= kDims[1] || gz >= kDims[2]) continue;
              std::memcpy(raw.data() + 2 * std::size_t((z * kChunk[1] + y) * kChunk[0] + x),
                          voxels.data() + 2 * std::size_t((gz * kDims[1] + gy) * kDims[0] + gx), 2);
            }
        Bytes out(raw.size() + 1024);
        std::size_t n = 0;
        if (compressor == "zstd") {
          n = ZSTD_compress(out.data(), out.size(), raw.data(), raw.size(), 1);
        } else {
          n = std::size_t(
              blosc_compress_ctx(5, BLOSC_SHUFFLE, 2, raw.size(), raw.data(), out.data(), out.size(), "lz4", 0, 1));
        }
        out.resize(n);
        test::write_file(dir / (std::to_string(cz) + "." + std::to_string(cy) + "." + std::to_string(cx)), out);
      }
}

void write_hdf5(const fs::path& path, const Bytes& voxels) {
  test::H5Write w;
  w.name = "/phantom";
  w.dims = kDims;
  w.chunk = std::array<std::uint64_t, 3>{std::uint64_t(kChunk[2]), std::uint64_t(kChunk[1]), std::uint64_t(kChunk[0])};
  w.gzip = 4;
  test::write_h5(path, w, voxels);
}

// The same voxels written the other way round, as a Fortran code or an array indexed [x][y][z]
// writes them: shape (x, y, z), the last axis z fastest; uncompressed Zarr and contiguous HDF5.
void write_xyz(const fs::path& dir, const Bytes& voxels) {
  Bytes xyz(voxels.size());
  for (std::int64_t z = 0; z < kDims[2]; ++z)
    for (std::int64_t y = 0; y < kDims[1]; ++y)
      for (std::int64_t x = 0; x < kDims[0]; ++x)
        std::memcpy(xyz.data() + 2 * std::size_t((x * kDims[1] + y) * kDims[2] + z),
                    voxels.data() + 2 * std::size_t((z * kDims[1] + y) * kDims[0] + x), 2);
  const fs::path zarr = dir / "xyz.zarr";
  fs::create_directories(zarr);
  const json meta = {{"zarr_format", 2},
                     {"shape", {kDims[0], kDims[1], kDims[2]}},
                     {"chunks", {kDims[0], kDims[1], kDims[2]}},
                     {"dtype", "<u2"},
                     {"order", "C"},
                     {"fill_value", 0},
                     {"filters", nullptr},
                     {"compressor", nullptr}};
  test::write_file(zarr / ".zarray", test::as_bytes(meta.dump()));
  test::write_file(zarr / "0.0.0", xyz);
  test::H5Write w;  // shape (x, y, z): the writer's x-fastest dims reversed
  w.name = "/v";
  w.dims = {kDims[2], kDims[1], kDims[0]};
  test::write_h5(dir / "xyz.h5", w, xyz);
}

Image render(const fs::path& dir, const json& volume) {
  json scene = {{"volume", volume},
                {"camera", {{"view", "iso"}, {"projection", "orthographic"}}},
                {"image", {{"width", 48}, {"height", 40}}},
                {"render", {{"step", 0.5}, {"brick_size", 16}}},
                {"transfer_function", {{"preset", "grey"}}}};
  const fs::path file = dir / "scene.json";
  std::ofstream(file) << scene.dump();
  const Scene s = load_scene(file, {});
  const auto v = open_volume(s.volume);
  const FrameSetup frame(s, v->info(), v->default_window());
  CpuBrickRenderer renderer(2);
  CpuCompositor compositor;
  return render_local_frame(frame, *v, renderer, compositor).image;
}

// The voxels every copy holds: Shepp-Logan in uint16 (contract §9).
Bytes phantom_voxels() {
  VolumeSpec phantom;
  phantom.kind = VolumeSpec::Kind::Procedural;
  phantom.procedural = "shepp-logan";
  phantom.dims = kDims;
  phantom.type = VoxelType::UInt16;
  return test::read_all(*open_volume(phantom));
}

TEST(ChunkedFormats, RawZarrAndHdf5CopiesOfOneVolumeRenderTheIdenticalImage) {
  test::TempDir dir;
  const Bytes voxels = phantom_voxels();
  test::write_file(dir / "v.raw", voxels);
  write_zarr(dir / "v_zstd.zarr", voxels, "zstd");
  write_zarr(dir / "v_blosc.zarr", voxels, "blosc");
  write_hdf5(dir / "v.h5", voxels);

  const Image raw = render(dir.path(), {{"raw", "v.raw"}, {"dims", kDims}, {"type", "uint16"}});
  double alpha = 0;
  for (std::size_t i = 3; i < raw.rgba.size(); i += 4) alpha += raw.rgba[i];
  ASSERT_GT(alpha, 10.0) << "the phantom must show, or the comparison proves nothing";
  EXPECT_TRUE(render(dir.path(), {{"zarr", "v_zstd.zarr"}}).rgba == raw.rgba);
  EXPECT_TRUE(render(dir.path(), {{"zarr", "v_blosc.zarr/"}}).rgba == raw.rgba);
  EXPECT_TRUE(render(dir.path(), {{"hdf5", "v.h5"}, {"dataset", "/phantom"}}).rgba == raw.rgba);
}

TEST(ChunkedFormats, AxesXyzReadsFilesWrittenXSlowestAsTheZyxCopy) {
  test::TempDir dir;
  const Bytes voxels = phantom_voxels();
  write_zarr(dir / "zyx.zarr", voxels, "zstd");
  write_xyz(dir.path(), voxels);
  const Image zyx = render(dir.path(), {{"zarr", "zyx.zarr"}});
  // The spacing override is in the scene's x, y, z, applied after the axes are reversed.
  EXPECT_TRUE(render(dir.path(), {{"zarr", "xyz.zarr"}, {"axes", "xyz"}}).rgba == zyx.rgba);
  EXPECT_TRUE(render(dir.path(), {{"hdf5", "xyz.h5"}, {"axes", "xyz"}}).rgba == zyx.rgba);
  VolumeSpec xyz;
  xyz.kind = VolumeSpec::Kind::Hdf5;
  xyz.path = dir / "xyz.h5";
  xyz.axes_xyz = true;
  xyz.spacing = glm::dvec3(1, 2, 3);
  const VolumeInfo info = read_volume_info(xyz);
  EXPECT_EQ(info.dims, kDims);
  EXPECT_EQ(info.spacing, glm::dvec3(1, 2, 3));
  // Read as stored, the grid is the transpose: a different image.
  EXPECT_FALSE(render(dir.path(), {{"zarr", "xyz.zarr"}}).rgba == zyx.rgba);
}

}  // namespace
}  // namespace bc
