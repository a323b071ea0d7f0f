// contract §12: per-pixel sample jitter. The offset is §12's formula, every jittered sample is
// still owned by exactly one brick, bricked equals the reference with jitter on, and with
// jitter off the positions are §4's bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/error.h"
#include "host/render/domain_samples.h"
#include "host/render/frame_setup.h"
#include "host/render/grid_ray.h"
#include "host/render/sampling.h"
#include "host/scene/scene_parser.h"
#include "host/volume/brick_grid.h"
#include "tests/render/split_comparison.h"
#include "tests/render/test_scenes.h"

namespace bc {
namespace {

TEST(JitterOffset, IsTheContractFormulaForPixelsComputedByHand) {
  // The 24-bit numerators below were worked out from §12's formula alone (64-bit unsigned
  // arithmetic): pixel 0 of a width-1 image with seed 0 is splitmix64's well-known first
  // output for state 0, 0xE220A8397B1DCDAF, whose top 24 bits are 0xE220A8 = 14819496.
  struct Case {
    std::uint64_t x, y, width;
    std::uint32_t seed;
    std::uint32_t numerator;  // j = numerator / 2^24
  };
  const Case cases[] = {{0, 0, 1, 0, 14819496},
                        {3, 2, 640, 0, 1921161},
                        {511, 511, 512, 7, 16736476},
                        {5, 1, 3, 4294967295u, 14759583},
                        {65535, 4095, 65536, 123456789, 11906869}};
  for (const Case& c : cases)
    EXPECT_EQ(sampling::jitter(c.x, c.y, c.width, c.seed), double(c.numerator) / 16777216.0)
        << c.x << "," << c.y << " W " << c.width << " seed " << c.seed;
}

Scene jitter_scene(const VolumeInfo& info, std::uint32_t seed) {
  Scene scene = test::perspective_scene(info, {-30, -45, 60});
  scene.render.jitter = true;
  scene.render.jitter_seed = seed;
  return scene;
}

TEST(Jitter, FrameRaysCarryTheOffsetOfTheirFullImagePixel) {
  const auto volume = test::smooth_volume({17, 19, 13}, VoxelType::UInt8);
  const Scene scene = jitter_scene(volume->info(), 99);
  const FrameSetup frame(scene, volume->info(), volume->default_window());
  for (const auto& [x, y] : {std::pair{0, 0}, {39, 31}, {7, 20}})
    EXPECT_EQ(frame.grid_ray(x, y).j, sampling::jitter(std::uint64_t(x), std::uint64_t(y), 40, 99));
  Scene off = scene;
  off.render.jitter = false;
  EXPECT_EQ(FrameSetup(off, volume->info(), volume->default_window()).grid_ray(7, 20).j, 0.0);
}

// With jitter off, positions are §4's g_k = go + (k dt) gd, computed here from §3 and §4 alone.
TEST(Jitter, OffKeepsTheContractFourPositionsBitForBit) {
  const auto volume = test::smooth_volume({17, 19, 13}, VoxelType::UInt8, {0.7, 1.1, 1.9}, {-3, 2, 1});
  Scene scene = jitter_scene(volume->info(), 5);
  scene.render.jitter = false;
  const FrameSetup frame(scene, volume->info(), volume->default_window());
  const VolumeInfo& info = volume->info();
  for (int y = 0; y < scene.image.height; y += 5)
    for (int x = 0; x < scene.image.width; x += 3) {
      const Ray world = frame.rays.ray(x, y);
      const GridRay ray = frame.grid_ray(x, y);
      for (std::int64_t k = 1; k < 200; k += 7)
        for (int a = 0; a < 3; ++a) {
          const double go = (world.origin[a] - info.origin[a]) / info.spacing[a];
          const double gd = world.direction[a] / info.spacing[a];
          const double t = double(k) * frame.dt;
          const double expected = go + t * gd;
          const double got = grid_position(ray, k, frame.dt, a);
          EXPECT_EQ(std::memcmp(&expected, &got, sizeof got), 0) << x << "," << y << " k " << k;
        }
    }
}

// Every jittered sample of D belongs to exactly one brick: per pixel, the runs the bricks own
// tile the ray's run through D with neither gap nor overlap, for splits that divide the dims and
// splits that do not.
TEST(Jitter, EverySampleIsOwnedByExactlyOneBrick) {
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::UInt8);
  const VolumeInfo& info = volume->info();
  std::vector<Scene> scenes = {jitter_scene(info, 0), jitter_scene(info, 77),
                               test::orthographic_scene(info, {0.6, -0.5, -0.62}, 90)};
  scenes[2].render.jitter = true;
  scenes[1].render.step = 1.7;
  for (const Scene& scene : scenes) {
    const FrameSetup frame(scene, info, volume->default_window());
    const std::int64_t total = samples_in_domain(frame);
    ASSERT_GT(total, 0);
    for (const std::int64_t b : {1, 7, 16, 64}) {
      const BrickGrid grid(info.dims, b);
      std::int64_t owned = 0, broken_rays = 0;
      for (int y = 0; y < scene.image.height; ++y)
        for (int x = 0; x < scene.image.width; ++x) {
          const GridRay ray = frame.grid_ray(x, y);
          const auto whole = owned_samples(ray, domain_box(info), frame.dt);
          std::vector<std::pair<std::int64_t, std::int64_t>> runs;
          for (std::int64_t id = 0; id < grid.brick_count(); ++id) {
            const auto run = owned_samples(ray, owned_box(grid, grid.index(id)), frame.dt);
            if (run.last >= run.first) runs.emplace_back(run.first, run.last);
          }
          std::sort(runs.begin(), runs.end());
          std::int64_t next = whole.first;
          bool ok = true;
          for (const auto& [first, last] : runs) {
            ok = ok && first == next;
            next = last + 1;
            owned += last - first + 1;
          }
          ok = ok && (runs.empty() ? whole.last < whole.first : next == whole.last + 1);
          broken_rays += !ok;
        }
      EXPECT_EQ(broken_rays, 0) << "brick " << b;
      EXPECT_EQ(owned, total) << "brick " << b;
    }
  }
}

// The jittered frame takes other samples than the plain one, about as many.
TEST(Jitter, MovesTheSamplesButNotTheirNumber) {
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::UInt8);
  Scene scene = jitter_scene(volume->info(), 0);
  const FrameSetup on(scene, volume->info(), volume->default_window());
  scene.render.jitter = false;
  const FrameSetup off(scene, volume->info(), volume->default_window());
  const double a = double(samples_in_domain(on)), b = double(samples_in_domain(off));
  const double pixels = double(scene.image.width) * scene.image.height;
  EXPECT_LE(std::abs(a - b), pixels);  // a ray through D gains or loses at most one sample
  const test::SplitComparison c_on = test::bricked_vs_reference(jitter_scene(volume->info(), 0), *volume);
  const test::SplitComparison c_off = test::bricked_vs_reference(scene, *volume);
  EXPECT_GT(max_abs_difference(c_on.reference, c_off.reference), 1e-3);
}

TEST(Jitter, BrickedEqualsTheReference) {
  const auto u8 = test::smooth_volume({37, 53, 29}, VoxelType::UInt8);
  const auto f32 = test::smooth_volume({37, 53, 29}, VoxelType::Float32, {0.7, 1.3, 2.1}, {-5, 3, 1}, true);
  for (const std::int64_t brick : {1, 7, 16, 64}) {
    Scene scene = jitter_scene(u8->info(), 3);
    scene.render.brick_size = brick;
    EXPECT_LE(test::bricked_vs_reference(scene, *u8).max_error, 1e-5) << "brick " << brick;
    Scene ortho = test::orthographic_scene(f32->info(), {0.6, -0.5, -0.62}, 90);
    ortho.render.jitter = true;
    ortho.render.brick_size = brick;
    EXPECT_LE(test::bricked_vs_reference(ortho, *f32).max_error, 1e-5) << "orthographic, brick " << brick;
  }
}

TEST(Jitter, BrickedEqualsTheReferenceWithNearestShadingPreintegrationAndTermination) {
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::UInt16);
  Scene nearest = jitter_scene(volume->info(), 11);
  nearest.render.interpolation = Interpolation::Nearest;
  nearest.render.brick_size = 7;
  EXPECT_LE(test::bricked_vs_reference(nearest, *volume).max_error, 1e-5);
  for (const double step : {0.5, 1.7}) {
    Scene lit = jitter_scene(volume->info(), 12);
    lit.render.preintegrated = true;
    lit.shading.enabled = true;
    lit.render.step = step;
    lit.render.brick_size = 16;
    EXPECT_LE(test::bricked_vs_reference(lit, *volume).max_error, 3e-5) << "step " << step;
  }
  Scene eye_inside = jitter_scene(volume->info(), 13);
  eye_inside.camera.eye = {10.3, 20.7, 9.1};
  eye_inside.camera.target = {30, 40, 20};
  eye_inside.camera.fov_y = 100;
  eye_inside.render.brick_size = 8;
  EXPECT_LE(test::bricked_vs_reference(eye_inside, *volume).max_error, 1e-5);
}

TEST(Jitter, SceneKeysParseAndBadSeedsAreRefusedByName) {
  auto scene_with = [](const char* render) {
    nlohmann::json doc = nlohmann::json::parse(
        R"({"volume": {"procedural": "marschner-lobb", "dims": [9, 9, 9]}, "image": {"width": 8, "height": 8}})");
    doc["render"] = nlohmann::json::parse(render);
    return parse_scene(doc, "s.json", "/data");
  };
  const Scene on = scene_with(R"({"jitter": true, "jitter_seed": 4294967295})");
  EXPECT_TRUE(on.render.jitter);
  EXPECT_EQ(on.render.jitter_seed, 4294967295u);
  const Scene plain = scene_with("{}");
  EXPECT_FALSE(plain.render.jitter);
  EXPECT_EQ(plain.render.jitter_seed, 0u);
  for (const char* bad :
       {R"({"jitter_seed": -1})", R"({"jitter_seed": 4294967296})", R"({"jitter_seed": 1.5})", R"({"jitter": 1})"}) {
    try {
      scene_with(bad);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("render.jitter"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace bc
