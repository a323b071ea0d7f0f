// Real data: the Colin27 0.5 mm MRI template from Debian's mricron-data (tools/ set-up installs it).
#include <gtest/gtest.h>

#include <algorithm>

#include "host/volume/brick_data.h"
#include "host/volume/brick_grid.h"
#include "host/volume/volume_source.h"
#include "test_files.h"

namespace bc {
namespace {

const std::filesystem::path kColin27 = "/usr/share/mricron/templates/ch2better.nii.gz";

TEST(Colin27, OpensWithItsDimsSpacingAndType) {
  ASSERT_TRUE(std::filesystem::exists(kColin27)) << "install mricron-data (tools/ set-up script)";
  auto v = open_volume(test::file_spec(kColin27));
  EXPECT_EQ(v->info().dims, (Index3{301, 370, 316}));
  EXPECT_EQ(v->info().type, VoxelType::UInt8);
  for (int a = 0; a < 3; ++a) EXPECT_DOUBLE_EQ(v->info().spacing[a], 0.5);
  EXPECT_EQ(v->describe(), "ch2better.nii.gz 301x370x316 uint8");

  // A brick in the middle of the head holds tissue; a corner brick is background.
  const BrickGrid grid(v->info().dims, 32);
  const BrickData centre = load_brick(*v, grid, {4, 5, 4});
  const BrickData corner = load_brick(*v, grid, {0, 0, 0});
  auto max_of = [](const BrickData& b) {
    return std::to_integer<int>(*std::max_element(b.voxels.begin(), b.voxels.end()));
  };
  EXPECT_GT(max_of(centre), 20);
  EXPECT_LT(max_of(corner), max_of(centre));

  const ValueRange w = v->default_window();
  EXPECT_EQ(w.lo, 0.0);
  EXPECT_GE(w.hi, max_of(centre));
  EXPECT_LE(w.hi, 255.0);
}

}  // namespace
}  // namespace bc
