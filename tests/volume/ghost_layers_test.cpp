// contract §5 ghost layers: a brick reads G more grid-point layers each side, clipped to the grid;
// the cache never hands out a brick read with another ghost width or brick size.
#include <gtest/gtest.h>

#include "host/error.h"
#include "host/render/ghost_layers.h"
#include "host/volume/brick_cache.h"
#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"

namespace bc {
namespace {

std::unique_ptr<VolumeSource> small_volume() {
  VolumeSpec spec;
  spec.kind = VolumeSpec::Kind::Procedural;
  spec.procedural = "marschner-lobb";
  spec.dims = {23, 17, 31};
  spec.type = VoxelType::UInt8;
  return open_volume(spec);
}

TEST(GhostLayers, WidthFollowsShadingAndPreintegrationAsSpecFiveSays) {
  ShadingSettings shading;
  RenderSettings render;
  EXPECT_EQ(ghost_layers(shading, render), 0);
  render.step = 2.5;
  EXPECT_EQ(ghost_layers(shading, render), 0) << "point sampling reads no ghost, whatever the step";
  shading.enabled = true;
  EXPECT_EQ(ghost_layers(shading, render), 1);
  render.preintegrated = true;
  EXPECT_EQ(ghost_layers(shading, render), 3) << "max(1, ceil(2.5))";
  render.step = 0.25;
  EXPECT_EQ(ghost_layers(shading, render), 1);
  shading.enabled = false;
  EXPECT_EQ(ghost_layers(shading, render), 1) << "ceil(0.25)";
  render.step = 2;
  EXPECT_EQ(ghost_layers(shading, render), 2);
}

TEST(GhostLayers, BrickReadsItsPointsPlusGhostClippedToTheGrid) {
  const auto volume = small_volume();
  const BrickGrid grid(volume->info().dims, 8);
  // An inner brick gets 2 layers each side; a corner brick only where the grid has them.
  const BrickData inner = load_brick(*volume, grid, {1, 1, 1}, 2);
  EXPECT_EQ(inner.points, (GridBox{{6, 6, 6}, {19, 17, 19}})) << "y has 17 points: clipped at the top";
  const BrickData corner = load_brick(*volume, grid, {2, 1, 3}, 2);
  EXPECT_EQ(corner.points, (GridBox{{14, 6, 22}, {23, 17, 31}}));
  std::vector<std::byte> whole(std::size_t(volume->info().point_count()));
  volume->read(volume->info().whole(), whole);
  for (std::int64_t k = corner.points.lo[2]; k < corner.points.hi[2]; ++k)
    for (std::int64_t j = corner.points.lo[1]; j < corner.points.hi[1]; ++j)
      for (std::int64_t i = corner.points.lo[0]; i < corner.points.hi[0]; ++i) {
        const auto local = (i - 14) + 9 * ((j - 6) + 11 * (k - 22));
        ASSERT_EQ(corner.voxels[std::size_t(local)], whole[std::size_t(i + 23 * (j + 17 * k))]);
      }
}

TEST(GhostLayers, CacheKeepsBricksOfEachGhostWidthApart) {
  const auto volume = small_volume();
  const BrickGrid grid(volume->info().dims, 8);
  BrickCache cache(std::uint64_t(1) << 30);
  const auto plain = fetch_brick(*volume, grid, {1, 0, 2}, 0, &cache, "v");
  const auto ghosted = fetch_brick(*volume, grid, {1, 0, 2}, 1, &cache, "v");
  EXPECT_EQ(plain->points, grid.points({1, 0, 2}, 0));
  EXPECT_EQ(ghosted->points, grid.points({1, 0, 2}, 1));
  EXPECT_EQ(fetch_brick(*volume, grid, {1, 0, 2}, 1, &cache, "v"), ghosted) << "a hit returns the cached brick";
  EXPECT_EQ(fetch_brick(*volume, grid, {1, 0, 2}, 0, &cache, "v"), plain);
  const BrickGrid other(volume->info().dims, 4);
  EXPECT_EQ(fetch_brick(*volume, other, {1, 0, 2}, 0, &cache, "v")->points, other.points({1, 0, 2}, 0));
}

TEST(GhostLayers, ARendererRefusesABrickWithoutItsGhost) {
  const auto volume = small_volume();
  const BrickGrid grid(volume->info().dims, 8);
  const BrickData plain = load_brick(*volume, grid, {1, 1, 1}, 0);
  EXPECT_NO_THROW(require_points(plain, grid, {1, 1, 1}, 0));
  try {
    require_points(plain, grid, {1, 1, 1}, 1);
    FAIL() << "a brick without its ghost layer was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("brick (1, 1, 1): holds grid points [8, 17)"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bc
