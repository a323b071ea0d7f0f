// contract §1 default window of file volumes: min and max of the finite values, found box by box.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "host/volume/value_range.h"
#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"
#include "test_files.h"

namespace bc {
namespace {

using test::Bytes;

VolumeSpec raw_spec(const std::filesystem::path& path, Index3 dims, VoxelType type) {
  VolumeSpec spec;
  spec.kind = VolumeSpec::Kind::Raw;
  spec.path = path;
  spec.dims = dims;
  spec.type = type;
  return spec;
}

Bytes floats(std::initializer_list<float> values) {
  Bytes b(values.size() * 4);
  std::memcpy(b.data(), values.begin(), b.size());
  return b;
}

TEST(DefaultWindow, IsMinAndMaxOfTheFiniteValuesIgnoringNaNAndInfinities) {
  test::TempDir dir;
  const float inf = std::numeric_limits<float>::infinity();
  test::write_file(dir / "f.raw", floats({3.5f, std::nanf(""), -inf, inf, -2.25f, 7.0f, 0.0f, 1.0f}));
  const ValueRange w = open_volume(raw_spec(dir / "f.raw", {2, 2, 2}, VoxelType::Float32))->default_window();
  EXPECT_EQ(w.lo, -2.25);
  EXPECT_EQ(w.hi, 7.0);
}

TEST(DefaultWindow, CoversTheWholeVolumeNotTheFirstBrick) {
  test::TempDir dir;
  const Index3 dims{40, 30, 20};
  Bytes v(static_cast<std::size_t>(dims[0] * dims[1] * dims[2]) * 2);
  const std::int16_t lo = -1234, hi = 4321;
  std::memcpy(&v[2 * 5], &hi, 2);         // near the first voxel
  std::memcpy(&v[v.size() - 2], &lo, 2);  // the very last voxel
  test::write_file(dir / "s.raw", v);
  auto volume = open_volume(raw_spec(dir / "s.raw", dims, VoxelType::Int16));
  EXPECT_EQ(volume->default_window().lo, lo);
  EXPECT_EQ(volume->default_window().hi, hi);
}

// Records the largest box it is asked for.
class SpyVolume final : public VolumeSource {
 public:
  explicit SpyVolume(std::unique_ptr<VolumeSource> inner) : inner_(std::move(inner)) {}
  const VolumeInfo& info() const override { return inner_->info(); }
  void read(const GridBox& box, std::span<std::byte> dst) const override {
    largest = std::max(largest, box.count());
    covered += box.count();
    inner_->read(box, dst);
  }
  ValueRange default_window() const override { return scan_value_range(*this, 64); }
  std::string describe() const override { return "spy"; }
  mutable std::int64_t largest = 0;
  mutable std::int64_t covered = 0;

 private:
  std::unique_ptr<VolumeSource> inner_;
};

TEST(DefaultWindow, ScansInBoxesNoLargerThanItsBudgetAndVisitsEveryPointOnce) {
  test::TempDir dir;
  const Index3 dims{50, 9, 7};
  test::write_file(dir / "u.raw", test::make_voxels(dims, VoxelType::UInt16));
  auto reference = open_volume(raw_spec(dir / "u.raw", dims, VoxelType::UInt16));
  SpyVolume spy(open_volume(raw_spec(dir / "u.raw", dims, VoxelType::UInt16)));
  const ValueRange w = spy.default_window();  // 64 bytes = 32 voxels per box
  EXPECT_LE(spy.largest, 32);
  EXPECT_EQ(spy.covered, dims[0] * dims[1] * dims[2]);
  EXPECT_EQ(w.lo, reference->default_window().lo);
  EXPECT_EQ(w.hi, reference->default_window().hi);
}

TEST(DefaultWindow, AllNaNVolumeGivesAnEmptyWindowAtZero) {
  test::TempDir dir;
  const float nan = std::nanf("");
  test::write_file(dir / "n.raw", floats({nan, nan, nan, nan, nan, nan, nan, nan}));
  const ValueRange w = open_volume(raw_spec(dir / "n.raw", {2, 2, 2}, VoxelType::Float32))->default_window();
  EXPECT_EQ(w.lo, 0.0);
  EXPECT_EQ(w.hi, 0.0);
}

}  // namespace
}  // namespace bc
