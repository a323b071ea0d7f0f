// The brick-range cache: what it writes it reads back (all-NaN bricks included), it is keyed by
// everything that changes the voxels, and a damaged cache file is a miss, never an error.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/volume/brick_ranges.h"
#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"
#include "test_files.h"

namespace bc {
namespace {

namespace fs = std::filesystem;

VolumeSpec raw_spec(const fs::path& file, Index3 dims, VoxelType type) {
  VolumeSpec s;
  s.kind = VolumeSpec::Kind::Raw;
  s.path = file;
  s.dims = dims;
  s.type = type;
  return s;
}

fs::path cache_of(const fs::path& file, int brick) {
  return file.parent_path() / (file.filename().string() + ".brickcast-ranges-b" + std::to_string(brick) + ".json");
}

// 9^3 float32: brick 4 (of 8 at brick size 4) all NaN, the rest 1.5.
fs::path write_nan_brick_volume(const fs::path& dir) {
  std::vector<float> v(9 * 9 * 9, 1.5f);
  for (int z = 0; z < 9; ++z)
    for (int y = 0; y < 9; ++y)
      for (int x = 0; x < 9; ++x)
        if (x <= 4 && y <= 4 && z >= 4) v[std::size_t((z * 9 + y) * 9 + x)] = std::nanf("");
  const fs::path f = dir / "nan.raw";
  std::ofstream(f, std::ios::binary).write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size() * 4));
  return f;
}

// The volume above, at brick size 4 (8 bricks), in a folder of its own.
struct NanVolume {
  test::TempDir tmp;
  VolumeSpec spec = raw_spec(write_nan_brick_volume(tmp / ""), {9, 9, 9}, VoxelType::Float32);
  std::shared_ptr<const VolumeSource> volume = open_volume(spec);
  BrickGrid grid{{9, 9, 9}, 4};
};

TEST(RangeCache, AnAllNanBrickSurvivesTheCacheOnTheSecondRun) {
  const NanVolume v;
  const VolumeSpec& spec = v.spec;
  const auto& volume = v.volume;
  const BrickGrid& grid = v.grid;
  const auto first = brick_ranges(spec, *volume, grid);
  ASSERT_TRUE(fs::exists(cache_of(spec.path, 4)));
  ASSERT_GT(first[4].lo, first[4].hi) << "brick 4 holds no finite value";
  const auto second = brick_ranges(spec, *volume, grid);
  ASSERT_EQ(second.size(), first.size());
  for (std::size_t i = 0; i < first.size(); ++i) {
    EXPECT_EQ(second[i].lo, first[i].lo) << i;
    EXPECT_EQ(second[i].hi, first[i].hi) << i;
  }
}

TEST(RangeCache, TheSecondRunIsACacheHit) {
  const NanVolume v;
  const VolumeSpec& spec = v.spec;
  const auto& volume = v.volume;
  const BrickGrid& grid = v.grid;
  brick_ranges(spec, *volume, grid);
  // Rewrite the cached ranges by hand with a marker value: a hit returns it.
  const fs::path cache = cache_of(spec.path, 4);
  std::ifstream in(cache);
  auto doc = nlohmann::json::parse(in);
  doc["ranges"][0] = {-7.0, 7.0, false, false};
  std::ofstream(cache) << doc.dump();
  EXPECT_EQ(brick_ranges(spec, *volume, grid)[0].lo, -7.0) << "the cache was not read";
}

TEST(RangeCache, TheSameFileReadAsAnotherRawLayoutGetsItsOwnRanges) {
  const test::TempDir tmp;
  const fs::path d = tmp / "";
  const fs::path f = write_nan_brick_volume(d);
  // One brick either way: 9^3 float32 at brick 8, and the same 2916 bytes as 9x9x18 uint16 at brick 17.
  const VolumeSpec as_float = raw_spec(f, {9, 9, 9}, VoxelType::Float32);
  const auto fa = brick_ranges(as_float, *open_volume(as_float), BrickGrid({9, 9, 9}, 8));
  EXPECT_EQ(fa[0].hi, 1.5);
  const VolumeSpec as_u16 = raw_spec(f, {9, 9, 18}, VoxelType::UInt16);
  const fs::path cache17 = cache_of(f, 17);
  fs::copy_file(cache_of(f, 8), cache17);  // the old stamp (size and time only) would match this
  const auto fb = brick_ranges(as_u16, *open_volume(as_u16), BrickGrid({9, 9, 18}, 17));
  EXPECT_NE(fb[0].hi, 1.5) << "ranges of the float32 reading were reused for the uint16 one";
  EXPECT_GE(fb[0].hi, 0.0);
}

TEST(RangeCache, AMalformedCacheFileIsAMissNotAnError) {
  const NanVolume v;
  const VolumeSpec& spec = v.spec;
  const auto& volume = v.volume;
  const BrickGrid& grid = v.grid;
  const auto good = brick_ranges(spec, *volume, grid);
  const fs::path cache = cache_of(spec.path, 4);
  std::ifstream in(cache);
  auto doc = nlohmann::json::parse(in);
  for (const nlohmann::json& bad :
       {nlohmann::json("x"), nlohmann::json::array({1, 2}), nlohmann::json::array({"a", 1, true, false}),
        nlohmann::json::array({nullptr, 1, true, false})}) {
    auto broken = doc;
    broken["ranges"][1] = bad;
    std::ofstream(cache) << broken.dump();
    const auto again = brick_ranges(spec, *volume, grid);
    EXPECT_EQ(again[1].lo, good[1].lo) << bad.dump();
  }
  std::ofstream(cache) << std::string(100000, '[');
  EXPECT_EQ(brick_ranges(spec, *volume, grid)[1].hi, good[1].hi);
}

}  // namespace
}  // namespace bc
