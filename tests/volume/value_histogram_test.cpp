// The survey's value histogram (contract §2.1): every grid point counted once, however the
// bricks split the volume (neighbours share a plane), the same from the cache, float32 too.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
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

// 10 x 10 x 10 uint8 with a known census: 600 points 0, 300 points 100, 100 points 200 (by x
// slab: x < 6, 6 <= x < 9, x = 9).
template <typename T>
fs::path write_census(const fs::path& dir, const char* name) {
  std::vector<T> v(1000);
  for (int z = 0; z < 10; ++z)
    for (int y = 0; y < 10; ++y)
      for (int x = 0; x < 10; ++x) v[std::size_t((z * 10 + y) * 10 + x)] = T(x < 6 ? 0 : x < 9 ? 100 : 200);
  const fs::path f = dir / name;
  std::ofstream(f, std::ios::binary)
      .write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size() * sizeof(T)));
  return f;
}

void expect_census(const ValueHistogram& h) {
  EXPECT_EQ(h.lo, 0);
  EXPECT_EQ(h.hi, 200);
  EXPECT_EQ(h.total(), 1000u);
  EXPECT_EQ(h.counts[0], 600u);
  EXPECT_EQ(h.counts[std::size_t(h.bin_of(100))], 300u);
  EXPECT_EQ(h.counts[255], 100u);
  EXPECT_EQ(h.bin_of(100), 128);
}

TEST(ValueHistogram, EveryGridPointIsCountedOnceWhateverTheBrickSize) {
  const test::TempDir tmp;
  const VolumeSpec spec = raw_spec(write_census<std::uint8_t>(tmp / "", "census.raw"), {10, 10, 10}, VoxelType::UInt8);
  const auto volume = open_volume(spec);
  for (std::int64_t b : {1, 3, 4, 9, 64}) {
    SCOPED_TRACE("brick size " + std::to_string(b));
    expect_census(compute_brick_survey(*volume, BrickGrid({10, 10, 10}, b)).histogram);
  }
}

TEST(ValueHistogram, Float32IsBinnedAsTheIntegersAre) {
  const test::TempDir tmp;
  const VolumeSpec spec = raw_spec(write_census<float>(tmp / "", "census.f32"), {10, 10, 10}, VoxelType::Float32);
  expect_census(compute_brick_survey(*open_volume(spec), BrickGrid({10, 10, 10}, 4)).histogram);
}

TEST(ValueHistogram, PercentilesInterpolateWithinTheirBin) {
  ValueHistogram h;
  h.lo = 0;
  h.hi = 256;
  h.counts[0] = 600;
  h.counts[100] = 300;
  h.counts[255] = 100;
  EXPECT_DOUBLE_EQ(h.percentile(0.3), 0.5);     // half of bin 0's 600
  EXPECT_DOUBLE_EQ(h.percentile(0.75), 100.5);  // half of bin 100's 300, after 600
  EXPECT_DOUBLE_EQ(h.percentile(0.99), 255.9);
  EXPECT_DOUBLE_EQ(h.percentile(1.0), 256);
  EXPECT_EQ(ValueHistogram{}.percentile(0.5), 0) << "nothing counted: lo";
}

TEST(ValueHistogram, IsCachedWithTheRangesAndReadBack) {
  const test::TempDir tmp;
  const VolumeSpec spec = raw_spec(write_census<std::uint8_t>(tmp / "", "census.raw"), {10, 10, 10}, VoxelType::UInt8);
  const auto volume = open_volume(spec);
  const BrickGrid grid({10, 10, 10}, 4);
  const BrickSurvey first = brick_survey(spec, *volume, grid);
  const fs::path cache = spec.path.parent_path() / "census.raw.brickcast-ranges-b4.json";
  ASSERT_TRUE(fs::exists(cache));
  auto doc = nlohmann::json::parse(std::ifstream(cache));
  ASSERT_TRUE(doc.contains("histogram"));
  // A marker moved between bins (the total kept): a hit returns it, so the cache was read.
  doc["histogram"]["counts"][0] = 599;
  doc["histogram"]["counts"][1] = 1;
  std::ofstream(cache) << doc.dump();
  const BrickSurvey second = brick_survey(spec, *volume, grid);
  EXPECT_EQ(second.histogram.counts[1], 1u) << "the cache was not read";
  EXPECT_EQ(second.ranges.size(), first.ranges.size());
  // A histogram that does not fit the ranges (another range) is a miss: computed again.
  doc["histogram"]["hi"] = 300;
  std::ofstream(cache) << doc.dump();
  expect_census(brick_survey(spec, *volume, grid).histogram);
}

}  // namespace
}  // namespace bc
