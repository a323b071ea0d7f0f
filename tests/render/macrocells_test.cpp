// contract §7.3: rays skip empty macrocells inside a brick. Only samples of alpha exactly 0 are
// skipped, so the image is the one without skipping bit for bit, the samples taken and skipped
// are together the reference's, and fewer are taken.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include <glm/geometric.hpp>

#include "agent/cpu/cpu_brick_renderer.h"
#include "host/composite/cpu_compositor.h"
#include "host/frame/local_frame.h"
#include "host/render/domain_samples.h"
#include "host/render/macrocells.h"
#include "host/render/tile_footprint.h"
#include "host/render/voxel_access.h"
#include "host/volume/memory_volume_source.h"
#include "tests/render/split_comparison.h"
#include "tests/render/test_scenes.h"

namespace bc {
namespace {

Scene sparse_scene(const VolumeInfo& info, std::int64_t brick) {
  Scene scene = test::perspective_scene(info, {-30, -45, 60}, 48, 40);
  scene.transfer_function = test::high_values_only();
  scene.render.brick_size = brick;
  return scene;
}

FrameOutput render_cpu(const Scene& scene, const VolumeSource& volume, CpuSimd simd = CpuSimd::Auto) {
  const FrameSetup frame(scene, volume.info(), volume.default_window());
  CpuBrickRenderer renderer(2, simd);
  CpuCompositor compositor;
  return render_local_frame(frame, volume, renderer, compositor);
}

// Renders with and without skipping, on each SIMD path: the same image exactly, fewer samples
// taken, and taken plus skipped equal to what is taken without skipping; the bricked frame
// equals the reference.
void expect_skipping_exact(Scene scene, const VolumeSource& volume, bool expect_saving = true) {
  for (const CpuSimd simd : test::cpu_simd_paths()) {
    SCOPED_TRACE("cpu simd path " + test::simd_name(simd));
    scene.render.skip_macrocells = false;
    const FrameOutput off = render_cpu(scene, volume, simd);
    scene.render.skip_macrocells = true;
    const FrameOutput on = render_cpu(scene, volume, simd);
    EXPECT_EQ(on.image.rgba, off.image.rgba) << "skipping changed the image";
    EXPECT_EQ(off.stats.samples_skipped, 0u);
    EXPECT_EQ(on.stats.samples + on.stats.samples_skipped, off.stats.samples);
    if (expect_saving) {
      EXPECT_LT(on.stats.samples, off.stats.samples) << "the scene must have empty macrocells";
    }
  }
  if (scene.render.tau == 1) {
    EXPECT_LE(test::bricked_vs_reference(scene, volume).max_error, 1e-5);
  }
  const FrameSetup with(scene, volume.info(), volume.default_window());
  scene.render.skip_macrocells = false;
  const FrameSetup without(scene, volume.info(), volume.default_window());
  EXPECT_EQ(samples_in_domain(with), samples_in_domain(without)) << "samples_in_volume";
}

TEST(Macrocells, SkippingKeepsTheImageExactlyAndTakesFewerSamples) {
  const auto u8 = test::blobs_volume({65, 57, 49}, VoxelType::UInt8);
  for (const std::int64_t brick : {7, 16, 32, 64}) {
    SCOPED_TRACE(testing::Message() << "brick " << brick);
    expect_skipping_exact(sparse_scene(u8->info(), brick), *u8, brick >= 16);
  }
  const auto i16 = test::blobs_volume({65, 57, 49}, VoxelType::Int16, {0.7, 1.3, 2.1}, {-5, 3, 1});
  Scene ortho = test::orthographic_scene(i16->info(), {0.6, -0.5, -0.62}, 120, 48, 40);
  ortho.transfer_function = test::high_values_only();
  ortho.render.brick_size = 32;
  expect_skipping_exact(ortho, *i16);
}

TEST(Macrocells, ExactWithFloatSpecialsJitterShadingAndAnEyeInside) {
  const auto f32 = test::blobs_volume({65, 57, 49}, VoxelType::Float32);
  expect_skipping_exact(sparse_scene(f32->info(), 32), *f32);
  const auto u16 = test::blobs_volume({65, 57, 49}, VoxelType::UInt16);
  Scene jitter = sparse_scene(u16->info(), 32);
  jitter.render.jitter = true;
  jitter.render.jitter_seed = 5;
  expect_skipping_exact(jitter, *u16);
  Scene lit = sparse_scene(u16->info(), 16);
  lit.shading.enabled = true;
  lit.render.step = 0.3;  // the general opacity correction
  expect_skipping_exact(lit, *u16);
  Scene inside = sparse_scene(u16->info(), 32);
  inside.camera.eye = {20.3, 30.7, 25.1};
  inside.camera.fov_y = 100;
  expect_skipping_exact(inside, *u16);
}

// With early termination and alpha passing, a ray ends at the same sample: skipped samples are
// transparent and leave the alpha, and a ray that alpha_in alone ends skips nothing first.
TEST(Macrocells, ExactWithEarlyTerminationAndAlphaPassing) {
  const auto volume = test::blobs_volume({65, 57, 49}, VoxelType::UInt8);
  for (const double tau : {0.9, 0.6}) {
    Scene scene = sparse_scene(volume->info(), 16);
    scene.transfer_function = TransferFunction(
        {{0.0, 0.0, 0.0, 0.0, 0.0}, {0.1, 0.3, 0.3, 0.3, 0.0}, {0.2, 1.0, 0.5, 0.2, 0.9}, {1.0, 1.0, 1.0, 1.0, 0.9}});
    scene.render.tau = tau;
    scene.render.skip_opaque = false;
    expect_skipping_exact(scene, *volume);
  }
}

TEST(Macrocells, ARayThatAlphaInEndsTakesItsFirstSampleAsWithoutSkipping) {
  const auto volume = test::blobs_volume({65, 57, 49}, VoxelType::UInt8);
  Scene scene = sparse_scene(volume->info(), 32);
  scene.render.tau = 0.99;
  const FrameSetup frame(scene, volume->info(), volume->default_window());
  const BrickGrid grid(volume->info().dims, 32);
  for (std::int64_t id = 0; id < grid.brick_count(); ++id) {
    const Index3 brick = grid.index(id);
    const TileRect rect = tile_footprint(frame, grid, brick);
    if (rect.empty()) continue;
    const std::vector<float> alpha_in(std::size_t(rect.pixel_count()), 0.995f);
    CpuBrickRenderer renderer(1);
    renderer.begin_frame(frame, grid);
    const BrickData data = load_brick(*volume, grid, brick, frame.ghost);
    const BrickResult r = renderer.render(data, BrickJob{brick, rect, alpha_in});
    std::uint64_t rays = 0;
    for (int y = 0; y < rect.height; ++y)
      for (int x = 0; x < rect.width; ++x) {
        const auto run = owned_samples(frame.grid_ray(rect.x + x, rect.y + y), owned_box(grid, brick), frame.dt);
        rays += run.first <= run.last;
      }
    EXPECT_EQ(r.samples, rays) << "brick " << id << ": each ray takes exactly its first sample";
    EXPECT_EQ(r.samples_skipped, 0u) << "brick " << id;
  }
}

// The runs kept_runs returns are exactly the samples whose cell (contract §1, clamped to the
// brick) lies in a macrocell that is not empty; and each macrocell's range holds every value
// its cells read, a cell off by one included.
TEST(Macrocells, KeptRunsAreExactlyTheSamplesOutsideEmptyMacrocells) {
  const auto volume = test::blobs_volume({65, 57, 49}, VoxelType::UInt8);
  const Scene scene = sparse_scene(volume->info(), 32);
  const FrameSetup frame(scene, volume->info(), volume->default_window());
  const BrickGrid grid(volume->info().dims, 32);
  std::int64_t kept_total = 0, skipped_total = 0;
  for (std::int64_t id = 0; id < grid.brick_count(); ++id) {
    const Index3 brick = grid.index(id);
    const GridBox cells = grid.cells(brick);
    const BrickData data = load_brick(*volume, grid, brick);
    const auto m = macrocell_ranges(data, cells);
    EXPECT_EQ(macrocell_ranges(data, cells), m) << "kept with the brick";
    const std::vector<std::uint8_t> empty = empty_macrocells(*m, frame);
    const VoxelView<std::uint8_t> view(data.voxels.data(), data.points);
    for (std::int64_t z = cells.lo[2]; z < cells.hi[2]; ++z)
      for (std::int64_t y = cells.lo[1]; y < cells.hi[1]; ++y)
        for (std::int64_t x = cells.lo[0]; x < cells.hi[0]; ++x) {
          const std::int64_t c[3] = {x, y, z};
          std::int64_t mi[3];
          for (int a = 0; a < 3; ++a) mi[a] = (c[a] - cells.lo[a]) / m->size;
          const BrickValueRange& r = m->ranges[std::size_t(mi[0] + m->count[0] * (mi[1] + m->count[1] * mi[2]))];
          for (std::int64_t dz = -1; dz <= 2; ++dz)
            for (std::int64_t dy = -1; dy <= 2; ++dy)
              for (std::int64_t dx = -1; dx <= 2; ++dx) {
                const std::int64_t p[3] = {x + dx, y + dy, z + dz};
                bool inside = true;
                for (int a = 0; a < 3; ++a) inside = inside && p[a] >= cells.lo[a] && p[a] <= cells.hi[a];
                if (!inside) continue;
                const double v = view.at(p[0], p[1], p[2]);
                ASSERT_TRUE(v >= r.lo && v <= r.hi) << "point " << p[0] << "," << p[1] << "," << p[2];
              }
        }
    const TileRect rect = tile_footprint(frame, grid, brick);
    for (int py = rect.y; py < rect.y + rect.height; ++py)
      for (int px = rect.x; px < rect.x + rect.width; ++px) {
        const GridRay ray = frame.grid_ray(px, py);
        const auto run = owned_samples(ray, owned_box(grid, brick), frame.dt);
        if (run.last < run.first) continue;
        KeptRun runs[64];
        const int n = kept_runs(*m, empty.data(), ray, frame.dt, run.first, run.last, runs, 64);
        std::vector<char> kept(std::size_t(run.last - run.first + 1), 0);
        std::int32_t taken = 0;
        for (int i = 0; i < n; ++i) {
          const std::int32_t len = runs[i].taken_end - taken;
          ASSERT_GT(len, 0);
          for (std::int32_t q = 0; q < len; ++q) kept[std::size_t(runs[i].begin + q)] = 1;
          taken = runs[i].taken_end;
        }
        // Out of room, the last run takes the rest of the ray: every sample it must take, taken.
        KeptRun few[2];
        const int n2 = kept_runs(*m, empty.data(), ray, frame.dt, run.first, run.last, few, 2);
        if (n > 2) {
          ASSERT_EQ(n2, 2);
          EXPECT_EQ(few[0].begin, runs[0].begin);
          EXPECT_EQ(few[1].begin, runs[1].begin);
          EXPECT_EQ(few[1].begin + (few[1].taken_end - few[0].taken_end), run.last - run.first + 1);
        }
        for (std::int64_t k = run.first; k <= run.last; ++k) {
          std::int64_t mi[3];
          for (int a = 0; a < 3; ++a) {
            const std::int64_t cell = std::clamp<std::int64_t>(
                std::int64_t(std::floor(grid_position(ray, k, frame.dt, a))), cells.lo[a], cells.hi[a] - 1);
            mi[a] = (cell - cells.lo[a]) / m->size;
          }
          const bool is_empty = empty[std::size_t(mi[0] + m->count[0] * (mi[1] + m->count[1] * mi[2]))];
          ASSERT_EQ(bool(kept[std::size_t(k - run.first)]), !is_empty) << "pixel " << px << "," << py << " k " << k;
          (is_empty ? skipped_total : kept_total) += 1;
        }
      }
  }
  EXPECT_GT(kept_total, 0);
  EXPECT_GT(skipped_total, 0);
}

}  // namespace
}  // namespace bc
