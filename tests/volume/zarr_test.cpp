// Zarr v2 and OME-Zarr volumes: stores written by hand here (the .zarray / .zattrs JSON of the
// Zarr v2 spec and NGFF 0.4, chunk files compressed with zlib, gzip, zstd and blosc directly),
// read back box by box through open_volume.
#include <blosc.h>
#include <gtest/gtest.h>
#include <zstd.h>

#include <cmath>
#include <cstring>

#include <nlohmann/json.hpp>

#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"
#include "host/volume/zarr_volume_source.h"
#include "test_files.h"

namespace bc {
namespace {

using nlohmann::json;
using test::Bytes;
namespace fs = std::filesystem;

struct ZarrWrite {
  Index3 dims{13, 11, 9};  // x, y, z
  Index3 chunk{4, 5, 6};   // x, y, z
  VoxelType type = VoxelType::UInt16;
  bool big_endian = false;
  std::string compressor = "zlib";  // none, zlib, gzip, zstd, blosc
  json fill = 0;
  char separator = '.';
  int leading = 0;  // extra size-1 axes in front (OME's t, c)
};

std::string dtype(VoxelType t, bool big) {
  const char order = voxel_size(t) == 1 ? '|' : big ? '>' : '<';
  switch (t) {
    case VoxelType::UInt8:
      return std::string(1, order) + "u1";
    case VoxelType::UInt16:
      return std::string(1, order) + "u2";
    case VoxelType::Int16:
      return std::string(1, order) + "i2";
    case VoxelType::Float32:
      return std::string(1, order) + "f4";
  }
  return "";
}

Bytes encode(const Bytes& raw, const std::string& compressor, std::size_t typesize) {
  if (compressor == "zlib") return test::zlib_deflate(raw);
  if (compressor == "gzip") return test::gzip(raw);
  if (compressor == "zstd") {
    Bytes out(ZSTD_compressBound(raw.size()));
    const std::size_t n = ZSTD_compress(out.data(), out.size(), raw.data(), raw.size(), 3);
    EXPECT_FALSE(ZSTD_isError(n));
    out.resize(n);
    return out;
  }
  if (compressor == "blosc") {
    Bytes out(raw.size() + BLOSC_MAX_OVERHEAD);
    const int n =
        blosc_compress_ctx(5, BLOSC_SHUFFLE, typesize, raw.size(), raw.data(), out.data(), out.size(), "lz4", 0, 1);
    EXPECT_GT(n, 0);
    out.resize(std::size_t(n));
    return out;
  }
  return raw;
}

json compressor_json(const std::string& c) {
  if (c == "none") return nullptr;
  if (c == "blosc") return {{"id", "blosc"}, {"cname", "lz4"}, {"clevel", 5}, {"shuffle", 1}, {"blocksize", 0}};
  if (c == "zstd") return {{"id", "zstd"}, {"level", 3}};
  return {{"id", c}, {"level", 6}};
}

std::string chunk_key(const ZarrWrite& w, const Index3& c) {
  std::string key;
  for (int i = 0; i < w.leading; ++i) key += std::string("0") + w.separator;
  return key + std::to_string(c[2]) + w.separator + std::to_string(c[1]) + w.separator + std::to_string(c[0]);
}

// Writes the array into `dir` and returns its voxels (native, x fastest). Edge chunks are
// padded to full size with 0xAB bytes, which no read may return.
Bytes write_zarr(const fs::path& dir, const ZarrWrite& w) {
  fs::create_directories(dir);
  json shape = json::array(), chunks = json::array();
  for (int i = 0; i < w.leading; ++i) {
    shape.push_back(1);
    chunks.push_back(1);
  }
  for (int a = 2; a >= 0; --a) {
    shape.push_back(w.dims[a]);
    chunks.push_back(w.chunk[a]);
  }
  json meta = {
      {"zarr_format", 2}, {"shape", shape},       {"chunks", chunks},   {"dtype", dtype(w.type, w.big_endian)},
      {"order", "C"},     {"fill_value", w.fill}, {"filters", nullptr}, {"compressor", compressor_json(w.compressor)}};
  if (w.separator == '/') meta["dimension_separator"] = "/";
  test::write_file(dir / ".zarray", test::as_bytes(meta.dump()));
  const std::size_t vs = voxel_size(w.type);
  const Bytes voxels = test::make_voxels(w.dims, w.type);
  const Bytes stored = w.big_endian ? test::to_big_endian(voxels, w.type) : voxels;
  Index3 c{};
  for (c[2] = 0; c[2] * w.chunk[2] < w.dims[2]; ++c[2])
    for (c[1] = 0; c[1] * w.chunk[1] < w.dims[1]; ++c[1])
      for (c[0] = 0; c[0] * w.chunk[0] < w.dims[0]; ++c[0]) {
        Bytes raw(std::size_t(w.chunk[0] * w.chunk[1] * w.chunk[2]) * vs, std::byte{0xAB});
        for (std::int64_t z = 0; z < w.chunk[2]; ++z)
          for (std::int64_t y = 0; y < w.chunk[1]; ++y)
            for (std::int64_t x = 0; x < w.chunk[0]; ++x) {
              const Index3 g{c[0] * w.chunk[0] + x, c[1] * w.chunk[1] + y, c[2] * w.chunk[2] + z};
              if (g[0] >= w.dims[0] || g[1] >= w.dims[1] || g[2] >= w.dims[2]) continue;
              std::memcpy(raw.data() + std::size_t(((z * w.chunk[1] + y) * w.chunk[0] + x)) * vs,
                          stored.data() + std::size_t((g[2] * w.dims[1] + g[1]) * w.dims[0] + g[0]) * vs, vs);
            }
        const fs::path file = dir / chunk_key(w, c);
        fs::create_directories(file.parent_path());
        test::write_file(file, encode(raw, w.compressor, vs));
      }
  return voxels;
}

VolumeSpec zarr_spec(const fs::path& dir, std::int64_t level = 0) {
  VolumeSpec s;
  s.kind = VolumeSpec::Kind::Zarr;
  s.path = dir;
  s.level = level;
  return s;
}

std::string zarr_error(const VolumeSpec& spec) {
  return test::error_of([&] { test::read_all(*open_volume(spec)); });
}

const std::vector<GridBox> kEdgeBoxes = {
    GridBox{{3, 4, 5}, {5, 6, 7}},     // the corner where 8 chunks meet
    GridBox{{0, 0, 0}, {13, 11, 9}},   // everything, edge chunks included
    GridBox{{11, 9, 7}, {13, 11, 9}},  // inside the padded edge chunks only
    GridBox{{1, 2, 0}, {12, 3, 9}},    // a thin slab through every z chunk
};

TEST(Zarr, EveryCompressorAndVoxelTypeReadsEveryVoxelAndBoxesAcrossChunkEdges) {
  test::TempDir dir;
  int n = 0;
  for (const std::string c : {"none", "zlib", "gzip", "zstd", "blosc"})
    for (VoxelType t : {VoxelType::UInt8, VoxelType::UInt16, VoxelType::Int16, VoxelType::Float32})
      for (bool big : {false, true}) {
        if (big && voxel_size(t) == 1) continue;
        ZarrWrite w;
        w.compressor = c;
        w.type = t;
        w.big_endian = big;
        // Appended, not "a" + std::to_string(n): gcc 12 warns falsely on that (-Wrestrict).
        std::string name = "a";
        name += std::to_string(n++);
        const fs::path store = dir / (name + ".zarr");
        const Bytes voxels = write_zarr(store, w);
        const auto v = open_volume(zarr_spec(store));
        const std::string what = c + " " + dtype(t, big);
        EXPECT_EQ(v->info().dims, w.dims) << what;
        EXPECT_EQ(v->info().type, t) << what;
        for (const GridBox& box : kEdgeBoxes)
          EXPECT_TRUE(test::read_box(*v, box) == test::cut(voxels, w.dims, box, voxel_size(t))) << what;
      }
}

TEST(Zarr, SlashSeparatedKeysAndLeadingUnitAxesRead) {
  test::TempDir dir;
  ZarrWrite w;
  w.separator = '/';
  w.leading = 2;
  w.compressor = "blosc";
  const Bytes voxels = write_zarr(dir / "s.zarr", w);
  EXPECT_TRUE(test::read_all(*open_volume(zarr_spec(dir / "s.zarr"))) == voxels);
}

TEST(Zarr, AMissingChunkReadsAsFillValue) {
  test::TempDir dir;
  ZarrWrite w;
  w.fill = 7;
  Bytes voxels = write_zarr(dir / "f.zarr", w);
  fs::remove(dir / "f.zarr" / "1.1.1");  // z [6, 9), y [5, 10), x [4, 8)
  const auto v = open_volume(zarr_spec(dir / "f.zarr"));
  const Bytes got = test::read_all(*v);
  for (std::int64_t z = 0; z < 9; ++z)
    for (std::int64_t y = 0; y < 11; ++y)
      for (std::int64_t x = 0; x < 13; ++x) {
        const std::size_t i = std::size_t((z * 11 + y) * 13 + x);
        std::uint16_t a, b;
        std::memcpy(&a, got.data() + 2 * i, 2);
        std::memcpy(&b, voxels.data() + 2 * i, 2);
        const bool missing = z >= 6 && y >= 5 && y < 10 && x >= 4 && x < 8;
        ASSERT_EQ(a, missing ? 7 : b) << x << " " << y << " " << z;
      }

  ZarrWrite f;
  f.type = VoxelType::Float32;
  f.fill = "NaN";
  write_zarr(dir / "n.zarr", f);
  fs::remove(dir / "n.zarr" / "0.0.0");
  const Bytes corner = test::read_box(*open_volume(zarr_spec(dir / "n.zarr")), GridBox{{0, 0, 0}, {2, 2, 2}});
  float first;
  std::memcpy(&first, corner.data(), 4);
  EXPECT_TRUE(std::isnan(first));
}

TEST(Zarr, OnlyTheChunksABoxTouchesAreDecoded) {
  test::TempDir dir;
  ZarrWrite w;
  const Bytes voxels = write_zarr(dir / "o.zarr", w);
  // Every chunk but 0.0.0 is garbage: a box inside chunk 0.0.0 never opens them.
  for (const auto& e : fs::directory_iterator(dir / "o.zarr"))
    if (e.path().filename() != ".zarray" && e.path().filename() != "0.0.0")
      test::write_file(e.path(), test::as_bytes("not zlib"));
  const auto v = open_volume(zarr_spec(dir / "o.zarr"));
  const GridBox inside{{0, 0, 0}, {4, 5, 6}};
  EXPECT_TRUE(test::read_box(*v, inside) == test::cut(voxels, w.dims, inside, 2));
  const std::string e = test::error_of([&] { test::read_box(*v, GridBox{{0, 0, 0}, {5, 5, 6}}); });
  EXPECT_EQ(e.rfind("file " + (dir / "o.zarr" / "0.0.1").string() + " (chunk 0.0.1): corrupt zlib/gzip stream", 0), 0u)
      << e;
}

// An OME-Zarr (NGFF 0.4) image: a group of two levels, axes (c, z, y, x), per-level scale and
// translation and a multiscale-wide scale.
TEST(Zarr, OmeZarrLevelsGiveTheirGridAndSpacingAndOrigin) {
  test::TempDir dir;
  const fs::path root = dir / "image.ome.zarr";
  ZarrWrite l0;
  l0.leading = 1;
  const Bytes v0 = write_zarr(root / "0", l0);
  ZarrWrite l1 = l0;
  l1.dims = {7, 6, 5};
  l1.compressor = "blosc";
  const Bytes v1 = write_zarr(root / "1", l1);
  json axes = json::array();
  for (const char* name : {"c", "z", "y", "x"})
    axes.push_back({{"name", name}, {"type", name[0] == 'c' ? "channel" : "space"}});
  json scale0 = {{"type", "scale"}, {"scale", {1, 4, 2, 1}}};
  json scale1 = {{"type", "scale"}, {"scale", {1, 8, 4, 2}}};
  json shift1 = {{"type", "translation"}, {"translation", {0, 1.5, 0.5, 0.5}}};
  json datasets = json::array();
  datasets.push_back({{"path", "0"}, {"coordinateTransformations", json::array({scale0})}});
  datasets.push_back({{"path", "1"}, {"coordinateTransformations", json::array({scale1, shift1})}});
  json group_scale = {{"type", "scale"}, {"scale", {1, 0.5, 0.5, 0.5}}};
  json multiscale = {{"version", "0.4"}, {"axes", axes}, {"datasets", datasets}};
  multiscale["coordinateTransformations"] = json::array({group_scale});
  json attrs = json::object();
  attrs["multiscales"] = json::array({multiscale});
  test::write_file(root / ".zattrs", test::as_bytes(attrs.dump()));
  test::write_file(root / ".zgroup", test::as_bytes(R"({"zarr_format": 2})"));

  const auto a = open_volume(zarr_spec(root));
  EXPECT_EQ(a->info().dims, l0.dims);
  EXPECT_EQ(a->info().spacing, glm::dvec3(0.5, 1.0, 2.0));
  EXPECT_EQ(a->info().origin, glm::dvec3(0.0));
  EXPECT_TRUE(test::read_all(*a) == v0);
  const auto b = open_volume(zarr_spec(root, 1));
  EXPECT_EQ(b->info().dims, l1.dims);
  EXPECT_EQ(b->info().spacing, glm::dvec3(1.0, 2.0, 4.0));
  EXPECT_EQ(b->info().origin, glm::dvec3(0.25, 0.25, 0.75));
  EXPECT_TRUE(test::read_all(*b) == v1);
  EXPECT_EQ(zarr_error(zarr_spec(root, 2)),
            "file " + (root / ".zattrs").string() + ": level 2 asked for, the multiscale has 2 (0 .. 1)");
}

std::string zarray_error(const std::string& text) {
  return test::error_of([&] { parse_zarray(text, "z"); });
}

TEST(Zarr, ZarrayMetadataItCannotHonourIsRefusedNamingTheKey) {
  const std::string base =
      R"("zarr_format": 2, "shape": [4, 4, 4], "chunks": [2, 2, 2], "order": "C", "fill_value": 0)";
  EXPECT_EQ(zarray_error("{" + base + R"(, "dtype": "<u2", "compressor": {"id": "lz4"}})"),
            "z: compressor.id: \"lz4\" is not supported (one of: zlib, gzip, zstd, blosc)");
  EXPECT_EQ(zarray_error("{" + base + R"(, "dtype": "<f8", "compressor": null})"),
            "z: dtype: \"<f8\" is not supported (one of: |u1, <u2, >u2, <i2, >i2, <f4, >f4)");
  EXPECT_EQ(
      zarray_error(R"({"zarr_format": 2, "shape": [4, 4, 4], "chunks": [2, 2, 2], "order": "F", "dtype": "<u2"})"),
      "z: order: \"F\" is not supported (only \"C\": the last axis fastest)");
  EXPECT_EQ(zarray_error("{" + base + R"(, "dtype": "<u2", "filters": [{"id": "delta"}]})"),
            "z: filters: filters are not supported (got an array of 1 elements)");
  EXPECT_EQ(zarray_error(R"({"zarr_format": 3, "shape": [4, 4, 4], "chunks": [2, 2, 2], "dtype": "<u2"})"),
            "z: zarr_format: must be 2 (Zarr v2), got 3");
  EXPECT_EQ(zarray_error(R"({"zarr_format": 2, "shape": [4, 4], "chunks": [2, 2], "dtype": "<u2"})"),
            "z: shape: has 2 axes: a volume needs 3 (z, y, x)");
  EXPECT_EQ(zarray_error(R"({"zarr_format": 2, "shape": [4, 4, 4], "chunks": [2, 0, 2], "dtype": "<u2"})"),
            "z: chunks: axis 1 is 0 (allowed 1 .. 2^31)");
  EXPECT_EQ(zarray_error(R"({"zarr_format": 2, "shape": [4, 4, 4294967296], "chunks": [2, 2, 2], "dtype": "<u2"})"),
            "z: shape: axis 2 is 4294967296 (allowed 0 .. 2^31)");
  EXPECT_EQ(zarray_error(R"({"zarr_format": 2, "shape": [4, 4, 4], "chunks": [2048, 2048, 2048], "dtype": "<u2"})"),
            "z: chunks: a chunk is more than 1024 MiB decoded");
  EXPECT_EQ(zarray_error("{" + base.substr(0, base.size() - 1) + R"(300, "dtype": "|u1"})"),
            "z: fill_value: 300 does not fit uint8");
}

TEST(Zarr, BadChunksAreRefusedNamingTheChunkFile) {
  test::TempDir dir;
  const auto chunk_error = [&](const std::string& compressor, const Bytes& replacement) {
    ZarrWrite w;
    w.compressor = compressor;
    const fs::path store = dir / (compressor + ".zarr");
    write_zarr(store, w);
    test::write_file(store / "1.0.2", replacement);
    return zarr_error(zarr_spec(store));
  };
  const auto starts = [&](const std::string& e, const std::string& compressor) {
    return e.rfind("file " + (dir / (compressor + ".zarr") / "1.0.2").string() + " (chunk 1.0.2): ", 0) == 0;
  };
  const Bytes raw(4 * 5 * 6 * 2, std::byte{1});
  std::string e = chunk_error("none", Bytes(raw.begin(), raw.end() - 2));
  EXPECT_TRUE(starts(e, "none")) << e;
  EXPECT_NE(e.find("238 bytes stored for a chunk of 240 bytes (uncompressed: they must be equal)"), std::string::npos)
      << e;

  const Bytes z = test::zlib_deflate(raw);
  e = chunk_error("zlib", Bytes(z.begin(), z.begin() + std::ptrdiff_t(z.size() / 2)));
  EXPECT_TRUE(starts(e, "zlib")) << e;
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;

  e = chunk_error("zlib", test::zlib_deflate(Bytes(100, std::byte{1})));
  EXPECT_NE(e.find("decodes to 100 bytes, a chunk is 240"), std::string::npos) << e;

  Bytes pattern(240);
  for (std::size_t i = 0; i < pattern.size(); ++i) pattern[i] = std::byte(i * i % 7);
  Bytes zs = encode(pattern, "zstd", 2);
  zs.resize(zs.size() - 3);  // the header (and its declared size) intact, the block cut short
  e = chunk_error("zstd", zs);
  EXPECT_TRUE(starts(e, "zstd")) << e;
  EXPECT_NE(e.find("corrupt zstd stream"), std::string::npos) << e;

  Bytes bl = encode(raw, "blosc", 2);
  bl.resize(bl.size() - 4);  // its header's cbytes no longer match
  e = chunk_error("blosc", bl);
  EXPECT_TRUE(starts(e, "blosc")) << e;
  EXPECT_NE(e.find("corrupt blosc stream"), std::string::npos) << e;

  e = chunk_error("blosc", encode(Bytes(480, std::byte{1}), "blosc", 2));
  EXPECT_NE(e.find("decodes to 480 bytes, a chunk is 240"), std::string::npos) << e;
}

TEST(Zarr, FoldersThatAreNotZarrAreRefused) {
  test::TempDir dir;
  fs::create_directories(dir / "empty");
  EXPECT_EQ(
      zarr_error(zarr_spec(dir / "empty")),
      "zarr " + (dir / "empty").string() + ": neither a Zarr array (no .zarray) nor an OME-Zarr group (no .zattrs)");
  EXPECT_EQ(zarr_error(zarr_spec(dir / "absent")),
            "zarr " + (dir / "absent").string() + ": not a folder (a Zarr directory store)");
  fs::create_directories(dir / "group");
  test::write_file(dir / "group" / ".zattrs", test::as_bytes(R"({"other": 1})"));
  EXPECT_EQ(zarr_error(zarr_spec(dir / "group")),
            "file " + (dir / "group" / ".zattrs").string() +
                ": multiscales: missing or empty: not an OME-Zarr image (and there is no .zarray here)");
  test::write_file(dir / "group" / ".zattrs",
                   test::as_bytes(R"({"multiscales": [{"datasets": [{"path": "../../etc"}]}]})"));
  EXPECT_NE(zarr_error(zarr_spec(dir / "group")).find("is not a folder inside the group"), std::string::npos);
  ZarrWrite w;
  write_zarr(dir / "plain.zarr", w);
  EXPECT_NE(zarr_error(zarr_spec(dir / "plain.zarr", 1)).find("level 1 asked for, but this is a single array"),
            std::string::npos);
}

}  // namespace
}  // namespace bc
