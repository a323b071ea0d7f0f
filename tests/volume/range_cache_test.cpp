// The brick-range cache: what it writes it reads back (all-NaN bricks included), it is keyed by
// everything that changes the voxels, and a damaged cache file is a miss, never an error; a
// pyramid level's ranges (contract §13) are cached beside them, so a second survey reads no voxel.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/volume/brick_ranges.h"
#include "host/volume/volume_pyramid.h"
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

// A level as a survey reads it, counting the grid points read.
class CountingSource final : public VolumeSource {
 public:
  explicit CountingSource(const VolumeSource& inner) : inner_(inner) {}
  const VolumeInfo& info() const override { return inner_.info(); }
  void read(const GridBox& box, std::span<std::byte> dst) const override {
    points += std::uint64_t(box.count());
    inner_.read(box, dst);
  }
  ValueRange default_window() const override { return inner_.default_window(); }
  std::string describe() const override { return inner_.describe(); }
  mutable std::uint64_t points = 0;

 private:
  const VolumeSource& inner_;
};

TEST(RangeCache, ALevelsRangesAreCachedByLevelAndWindowSoASecondSurveyReadsNoVoxel) {
  const NanVolume v;
  const VolumePyramid pyramid(VolumeSpec{}, *v.volume, 2, {0, 2});  // in memory: the default spec names nothing
  const ValueRange window{0, 2};
  int opened = 0;  // how often the survey had to open a level (the pyramid)
  std::vector<std::unique_ptr<CountingSource>> sources;
  const auto survey = [&](int level, ValueRange w) {
    return level_brick_ranges(v.spec, v.grid, level, VoxelType::Float32, w, [&]() -> const VolumeSource& {
      ++opened;
      sources.push_back(std::make_unique<CountingSource>(pyramid.level(level)));
      return *sources.back();
    });
  };
  const auto first = survey(1, window);
  ASSERT_EQ(opened, 1);
  EXPECT_GT(sources.back()->points, 0u);
  const auto expected = compute_level_ranges(pyramid.level(1), v.grid, 1);
  const fs::path cache = v.spec.path.string() + ".brickcast-ranges-b4-level1.json";
  ASSERT_TRUE(fs::exists(cache));
  const auto second = survey(1, window);
  EXPECT_EQ(opened, 1) << "the second survey of level 1 opened the level";
  ASSERT_EQ(first.size(), expected.size());
  ASSERT_EQ(second.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(first[i].lo, expected[i].lo) << i;
    EXPECT_EQ(second[i].lo, expected[i].lo) << i;
    EXPECT_EQ(second[i].hi, expected[i].hi) << i;
    EXPECT_EQ(second[i].pos_inf, expected[i].pos_inf) << i;
  }
  // Each level its own entry; a float32 level is per window (infinities take its ends), to the bit.
  survey(2, window);
  EXPECT_EQ(opened, 2);
  survey(2, window);
  EXPECT_EQ(opened, 2);
  survey(1, ValueRange{0, std::nextafter(2.0, 3.0)});
  EXPECT_EQ(opened, 3) << "a window one ulp away reused level 1's ranges";
  // An integer volume's levels do not depend on the window: another window hits.
  const test::TempDir tmp;
  std::vector<std::uint16_t> u(9 * 9 * 9);
  for (std::size_t i = 0; i < u.size(); ++i) u[i] = std::uint16_t(i * 37 % 1000);
  const fs::path f = tmp / "u16.raw";
  std::ofstream(f, std::ios::binary).write(reinterpret_cast<const char*>(u.data()), std::streamsize(u.size() * 2));
  const VolumeSpec spec16 = raw_spec(f, {9, 9, 9}, VoxelType::UInt16);
  const auto volume16 = open_volume(spec16);
  const VolumePyramid pyramid16(VolumeSpec{}, *volume16, 1, {0, 1});
  int opened16 = 0;
  for (const ValueRange w : {ValueRange{0, 1}, ValueRange{5, 900}})
    level_brick_ranges(spec16, v.grid, 1, VoxelType::UInt16, w, [&]() -> const VolumeSource& {
      ++opened16;
      return pyramid16.level(1);
    });
  EXPECT_EQ(opened16, 1);
}

}  // namespace
}  // namespace bc
