// contract §13: the pyramid's grid and filter (against a 27-tap sum written out here and values
// worked by hand), its build box by box into the cache, and levels of detail in the CPU caster's
// frames: off changes no bit, on keeps every sample (the counts equal) and stays close to full
// resolution, each brick's level follows the rule, and a level's ranges drive empty skipping.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>

#include <nlohmann/json.hpp>

#include "agent/cpu/cpu_brick_renderer.h"
#include "host/composite/cpu_compositor.h"
#include "host/frame/local_frame.h"
#include "host/render/brick_lod.h"
#include "host/scene/scene_parser.h"
#include "host/volume/brick_grid.h"
#include "host/volume/memory_volume_source.h"
#include "host/volume/volume_pyramid.h"
#include "test_files.h"

namespace bc {
namespace {

using nlohmann::json;
using test::Bytes;
namespace fs = std::filesystem;

template <typename T>
std::unique_ptr<MemoryVolumeSource> memory_volume(const Index3& dims, const std::vector<T>& values) {
  VolumeInfo info;
  info.dims = dims;
  info.type = std::is_same_v<T, float>           ? VoxelType::Float32
              : std::is_same_v<T, std::uint8_t>  ? VoxelType::UInt8
              : std::is_same_v<T, std::uint16_t> ? VoxelType::UInt16
                                                 : VoxelType::Int16;
  std::vector<std::byte> bytes(values.size() * sizeof(T));
  std::memcpy(bytes.data(), values.data(), bytes.size());
  return std::make_unique<MemoryVolumeSource>(info, std::move(bytes), "test");
}

template <typename T>
std::vector<T> level_one(const VolumeSource& v, ValueRange window = {0, 1}) {
  const Index3 d = level_dims(v.info().dims, 1);
  std::vector<T> out(std::size_t(d[0] * d[1] * d[2]));
  downsample_box(v, GridBox{{0, 0, 0}, d}, window, std::as_writable_bytes(std::span(out)));
  return out;
}

// contract §13 written out as 27 taps, not separated: weights (1/4, 1/2, 1/4) per axis, indices
// clamped, NaN taps dropped and the rest renormalised, NaN when the dropped weight is >= 1/2.
double tent(const std::vector<double>& f, const Index3& n, std::int64_t i, std::int64_t j, std::int64_t k) {
  const double w[3] = {0.25, 0.5, 0.25};
  double num = 0, kept = 0, dropped = 0;
  for (int c = 0; c < 3; ++c)
    for (int b = 0; b < 3; ++b)
      for (int a = 0; a < 3; ++a) {
        const std::int64_t x = std::clamp<std::int64_t>(2 * i - 1 + a, 0, n[0] - 1);
        const std::int64_t y = std::clamp<std::int64_t>(2 * j - 1 + b, 0, n[1] - 1);
        const std::int64_t z = std::clamp<std::int64_t>(2 * k - 1 + c, 0, n[2] - 1);
        const double v = f[std::size_t((z * n[1] + y) * n[0] + x)];
        const double weight = w[a] * w[b] * w[c];
        if (std::isnan(v)) {
          dropped += weight;
          continue;
        }
        num += weight * v;
        kept += weight;
      }
  return dropped >= 0.5 ? std::numeric_limits<double>::quiet_NaN() : num / kept;
}

TEST(Pyramid, LevelGridsHalveTheCellsRoundingOddCountsUp) {
  EXPECT_EQ(level_dims({5, 4, 2}, 1), (Index3{3, 3, 2}));  // 4 cells -> 2, 3 -> 2, 1 -> 1
  EXPECT_EQ(level_dims({5, 4, 2}, 2), (Index3{2, 2, 2}));
  EXPECT_EQ(level_dims({257, 256, 4097}, 3), (Index3{33, 33, 513}));
  // A brick's level cells cover its box [a, min(a + b, dims - 1)] / 2^l outward.
  const BrickGrid grid({21, 9, 9}, 4);
  EXPECT_EQ(grid.level_cells({1, 0, 0}, 1), (GridBox{{2, 0, 0}, {4, 2, 2}}));
  EXPECT_EQ(grid.level_cells({1, 0, 0}, 3), (GridBox{{0, 0, 0}, {1, 1, 1}}));
  EXPECT_EQ(grid.points({4, 1, 1}, 1, 1), (GridBox{{7, 1, 1}, {11, 5, 5}}));  // level-1 dims 11 x 5 x 5
}

TEST(Pyramid, TheTentFilterOfOddSizedVolumesMatchesTheTapSumAndHandValues) {
  const Index3 n{5, 4, 3};
  std::vector<std::uint16_t> v;
  std::vector<double> f;
  for (int z = 0; z < n[2]; ++z)
    for (int y = 0; y < n[1]; ++y)
      for (int x = 0; x < n[0]; ++x) {
        v.push_back(std::uint16_t((x * 7 + y * 13 + z * 29) % 31 * 1000));
        f.push_back(double(v.back()));
      }
  const auto src = memory_volume(n, v);
  const auto got = level_one<std::uint16_t>(*src);
  const Index3 d = level_dims(n, 1);
  ASSERT_EQ(d, (Index3{3, 3, 2}));
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i)
        EXPECT_EQ(got[std::size_t((k * d[1] + j) * d[0] + i)], std::uint16_t(std::round(tent(f, n, i, j, k))))
            << i << " " << j << " " << k;

  // By hand, a 3 x 2 x 2 grid constant in y and z with x values (0, 2, 6): point 0 takes taps
  // -1, 0, 1 -> clamped 0, 0, 1: 3/4 * 0 + 1/4 * 2 = 0.5, rounded away from zero to 1; point 1
  // takes 1, 2, 3 -> 1, 2, 2: 1/4 * 2 + 3/4 * 6 = 5.
  const auto small = memory_volume<std::uint8_t>({3, 2, 2}, {0, 2, 6, 0, 2, 6, 0, 2, 6, 0, 2, 6});
  const auto s1 = level_one<std::uint8_t>(*small);
  ASSERT_EQ(s1.size(), 2u * 2 * 2);
  EXPECT_EQ(s1[0], 1);
  EXPECT_EQ(s1[1], 5);
  // int16: -0.5 rounds to -1.
  const auto neg = memory_volume<std::int16_t>({3, 2, 2}, {0, -2, 6, 0, -2, 6, 0, -2, 6, 0, -2, 6});
  EXPECT_EQ(level_one<std::int16_t>(*neg)[0], -1);
}

TEST(Pyramid, NanTapsAreDroppedAndRenormalisedAndInfinitiesTakeTheWindow) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  // x values (NaN, 4, 8) in every row: point 0's taps weigh 3/4 on the NaN -> NaN; point 1's
  // (4, 8, 8) hold no NaN: 1/4 * 4 + 3/4 * 8 = 7.
  const auto a = memory_volume<float>({3, 2, 2}, {nan, 4, 8, nan, 4, 8, nan, 4, 8, nan, 4, 8});
  const auto la = level_one<float>(*a);
  EXPECT_TRUE(std::isnan(la[0]));
  EXPECT_EQ(la[1], 7.0f);
  // (4, NaN, 8): point 0 drops 1/4 (kept 3/4 on the 4): 4; point 1 drops 1/4: 8.
  const auto b = memory_volume<float>({3, 2, 2}, {4, nan, 8, 4, nan, 8, 4, nan, 8, 4, nan, 8});
  const auto lb = level_one<float>(*b);
  EXPECT_EQ(lb[0], 4.0f);
  EXPECT_EQ(lb[1], 8.0f);
  // A dropped weight of exactly 1/2 gives NaN: 5 x 2 x 2, NaN at x = 2 only, point 1 takes
  // taps 1, 2, 3 with 1/2 on x = 2.
  const auto c = memory_volume<float>({5, 2, 2}, {1, 1, nan, 1, 1, 1, 1, nan, 1, 1, 1, 1, nan, 1, 1, 1, 1, nan, 1, 1});
  const auto lc = level_one<float>(*c);
  EXPECT_EQ(lc[0], 1.0f);
  EXPECT_TRUE(std::isnan(lc[1]));
  // +Inf is the window's hi, -Inf its lo, before filtering: (Inf, 0, -Inf) with window [-8, 8]:
  // point 0 = 3/4 * 8 = 6, point 1 = 1/4 * 0 + 3/4 * -8 = -6.
  const auto d = memory_volume<float>({3, 2, 2}, {inf, 0, -inf, inf, 0, -inf, inf, 0, -inf, inf, 0, -inf});
  const auto ld = level_one<float>(*d, ValueRange{-8, 8});
  EXPECT_EQ(ld[0], 6.0f);
  EXPECT_EQ(ld[1], -6.0f);
}

// A smooth uint16 blob (continuous, zero beyond a radius), odd-sized, with an empty margin.
VolumeSpec blob_spec(const fs::path& dir, const Index3& dims) {
  std::vector<std::uint16_t> v;
  for (std::int64_t z = 0; z < dims[2]; ++z)
    for (std::int64_t y = 0; y < dims[1]; ++y)
      for (std::int64_t x = 0; x < dims[0]; ++x) {
        const double dx = (x - dims[0] * 0.5) / dims[0], dy = (y - dims[1] * 0.45) / dims[1],
                     dz = (z - dims[2] * 0.55) / dims[2];
        const double r2 = dx * dx + dy * dy + dz * dz;
        v.push_back(std::uint16_t(std::lround(60000 * std::max(0.0, std::exp(-r2 * 14) - std::exp(-14 * 0.16)))));
      }
  Bytes bytes(v.size() * 2);
  std::memcpy(bytes.data(), v.data(), bytes.size());
  test::write_file(dir / "blob.raw", bytes);
  VolumeSpec s;
  s.kind = VolumeSpec::Kind::Raw;
  s.path = dir / "blob.raw";
  s.dims = dims;
  s.type = VoxelType::UInt16;
  return s;
}

// XDG_CACHE_HOME pointed into the test's folder for the test's duration.
struct CacheHome {
  explicit CacheHome(const fs::path& dir) {
    const char* old = std::getenv("XDG_CACHE_HOME");
    if (old) saved = old;
    had = old != nullptr;
    setenv("XDG_CACHE_HOME", dir.c_str(), 1);
  }
  ~CacheHome() {
    if (had)
      setenv("XDG_CACHE_HOME", saved.c_str(), 1);
    else
      unsetenv("XDG_CACHE_HOME");
  }
  std::string saved;
  bool had = false;
};

TEST(Pyramid, LevelsBuiltBoxByBoxEqualTheWholeFilterAndComeBackFromTheCache) {
  test::TempDir dir;
  const CacheHome home(dir.path() / "cache");
  const VolumeSpec spec = blob_spec(dir.path(), {150, 77, 69});  // several 64-wide tiles, odd sizes
  const auto base = open_volume(spec);
  const VolumePyramid built(spec, *base, 2, base->default_window());
  ASSERT_EQ(built.max_level(), 2);
  EXPECT_EQ(built.origins()[0].rfind("built ", 0), 0u) << built.origins()[0];
  for (int l = 1; l <= 2; ++l) {
    const VolumeSource& finer = built.level(l - 1);
    const Index3 d = level_dims(spec.dims, l);
    ASSERT_EQ(built.level(l).info().dims, d);
    Bytes whole(std::size_t(d[0] * d[1] * d[2]) * 2);
    downsample_box(finer, GridBox{{0, 0, 0}, d}, {0, 1}, whole);
    EXPECT_TRUE(test::read_all(built.level(l)) == whole) << "level " << l;
  }
  const VolumePyramid again(spec, *base, 2, base->default_window());
  EXPECT_EQ(again.origins()[1].rfind("cache ", 0), 0u) << again.origins()[1];
  EXPECT_TRUE(test::read_all(again.level(2)) == test::read_all(built.level(2)));
}

struct Lod {
  int max_level = 0;
  double ratio = 1;
};

json blob_scene(const VolumeSpec& spec, Lod lod, const json& camera) {
  json render = {{"step", 0.5}, {"brick_size", 16}, {"tau", 1}};
  if (lod.max_level > 0) render["lod_max_level"] = lod.max_level, render["lod_pixel_ratio"] = lod.ratio;
  return {{"volume", {{"raw", spec.path.string()}, {"dims", spec.dims}, {"type", "uint16"}}},
          {"camera", camera},
          {"image", {{"width", 64}, {"height", 56}}},
          {"render", render},
          {"transfer_function", {{"points", {{0, 0, 0, 0, 0}, {0.1, 0.2, 0.4, 1, 0.05}, {1, 1, 0.9, 0.5, 0.6}}}}}};
}

FrameOutput render_scene(const fs::path& dir, const json& doc) {
  std::ofstream(dir / "scene.json") << doc.dump();
  const Scene s = load_scene(dir / "scene.json", {});
  const auto v = open_volume(s.volume);
  const FrameSetup frame(s, v->info(), v->default_window());
  const BrickGrid grid(frame.volume.dims, frame.render.brick_size);
  const auto ranges = compute_brick_ranges(*v, grid);
  CpuBrickRenderer renderer(2);
  CpuCompositor compositor;
  if (frame.render.lod_max_level == 0) return render_local_frame(frame, *v, renderer, compositor, nullptr, ranges);
  const VolumePyramid pyramid(s.volume, *v, frame.render.lod_max_level, frame.window);
  const FrameLevels levels = frame_levels(pyramid, grid, true);
  return render_local_frame(frame, *v, renderer, compositor, nullptr, ranges, std::nullopt, &levels);
}

const json kFar = {{"projection", "perspective"}, {"eye", {300, 220, 420}}, {"target", {44, 38, 34}}, {"fov_y", 30}};

TEST(LevelOfDetail, OffOrEveryBrickAtLevelZeroChangesNoBit) {
  test::TempDir dir;
  const CacheHome home(dir.path() / "cache");
  const VolumeSpec spec = blob_spec(dir.path(), {89, 77, 69});
  const FrameOutput off = render_scene(dir.path(), blob_scene(spec, {}, kFar));
  // Levels available, none chosen (a voxel never fits 1e-9 pixels): the very same image.
  const FrameOutput zero = render_scene(dir.path(), blob_scene(spec, {3, 1e-9}, kFar));
  EXPECT_TRUE(off.image.rgba == zero.image.rgba);
  EXPECT_EQ(off.stats.samples, zero.stats.samples);
  EXPECT_EQ(zero.stats.bricks_at_level[0], zero.stats.bricks_rendered);
}

TEST(LevelOfDetail, CoarseLevelsKeepEverySampleAndStayCloseToFullResolution) {
  test::TempDir dir;
  const CacheHome home(dir.path() / "cache");
  const VolumeSpec spec = blob_spec(dir.path(), {89, 77, 69});
  const FrameOutput off = render_scene(dir.path(), blob_scene(spec, {}, kFar));
  const FrameOutput on = render_scene(dir.path(), blob_scene(spec, {2, 4}, kFar));
  // contract §13: samples are level 0's, each in one brick, whatever the levels; counted with no
  // brick skipped (a level's ranges differ from level 0's, so the empty skip may differ).
  json all_off = blob_scene(spec, {}, kFar), all_on = blob_scene(spec, {2, 4}, kFar);
  all_off["render"]["skip_empty"] = all_on["render"]["skip_empty"] = false;
  EXPECT_EQ(render_scene(dir.path(), all_on).stats.samples, render_scene(dir.path(), all_off).stats.samples);
  ASSERT_EQ(on.stats.bricks_at_level.size(), 3u);
  EXPECT_GT(on.stats.bricks_at_level[2], 0) << "the far view must use level 2, or this proves nothing";
  EXPECT_LT(on.stats.voxels_read * 4, off.stats.voxels_read);
  // The bound, for this smooth blob seen with a level-2 voxel about a pixel wide: PSNR of the
  // premultiplied RGBA over 40 dB (44.6 measured), no channel of any pixel off by more than 0.2
  // (0.133 measured, at the blob's rim where the filter widens it).
  double se = 0, worst = 0;
  for (std::size_t i = 0; i < on.image.rgba.size(); ++i) {
    const double e = double(on.image.rgba[i]) - double(off.image.rgba[i]);
    se += e * e;
    worst = std::max(worst, std::abs(e));
  }
  const double psnr = 10 * std::log10(1.0 / (se / double(on.image.rgba.size())));
  EXPECT_LE(worst, 0.2);
  EXPECT_GE(psnr, 40.0);
  std::printf("lod 2, ratio 4: PSNR %.1f dB, worst %.4f, voxels read %llu of %llu\n", psnr, worst,
              (unsigned long long)on.stats.voxels_read, (unsigned long long)off.stats.voxels_read);
}

TEST(LevelOfDetail, EachBrickTakesTheCoarsestLevelWhoseVoxelFitsItsPixels) {
  test::TempDir dir;
  // Looking down +z from z = -60 with fov 90 and 64 rows: a pixel at depth z is z / 32 world
  // units; spacing 1, ratio 1: level 1 from z >= 64, level 2 from z >= 128 (max level 2). The
  // bricks of 16 cells start at z = 0, 16, ..: their nearest depths 60, 76, 92, .., 172.
  const VolumeSpec spec = blob_spec(dir.path(), {33, 33, 129});
  json doc = blob_scene(spec, {2, 1},
                        {{"projection", "perspective"},
                         {"eye", {16, 16, -60}},
                         {"target", {16, 16, 0}},
                         {"up", {0, 1, 0}},
                         {"fov_y", 90}});
  doc["image"] = {{"width", 64}, {"height", 64}};
  std::ofstream(dir / "scene.json") << doc.dump();
  const Scene s = load_scene(dir / "scene.json", {});
  const FrameSetup frame(s, open_volume(s.volume)->info(), {0, 1});
  const BrickGrid grid(spec.dims, 16);
  const int expected[8] = {0, 1, 1, 1, 1, 2, 2, 2};  // depths 60 76 92 108 124 140 156 172
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 2; ++j) EXPECT_EQ(brick_lod_level(frame, grid, {0, j, k}), expected[k]) << "brick z " << k;
  // Orthographic: one pixel is height / H everywhere: 256 / 64 = 4 world units -> level 2.
  json ortho = doc;
  ortho["camera"] = {{"projection", "orthographic"},
                     {"eye", {16, 16, -60}},
                     {"target", {16, 16, 0}},
                     {"up", {0, 1, 0}},
                     {"height", 256}};
  ortho["render"]["lod_max_level"] = 5;
  std::ofstream(dir / "scene.json") << ortho.dump();
  const Scene so = load_scene(dir / "scene.json", {});
  const FrameSetup fo(so, open_volume(so.volume)->info(), {0, 1});
  EXPECT_EQ(brick_lod_level(fo, grid, {1, 1, 3}), 2);
}

TEST(LevelOfDetail, ALevelsRangesDriveItsEmptySkip) {
  test::TempDir dir;
  const CacheHome home(dir.path() / "cache");
  // One bright voxel in a zero volume, the transfer function opaque only near the top: at level
  // 0 its brick is not empty; at level 2 the spike is averaged to a 64th and the brick is.
  const Index3 dims{33, 33, 33};
  std::vector<std::uint16_t> v(std::size_t(dims[0] * dims[1] * dims[2]), 0);
  v[std::size_t((8 * dims[1] + 8) * dims[0] + 8)] = 65535;
  Bytes bytes(v.size() * 2);
  std::memcpy(bytes.data(), v.data(), bytes.size());
  test::write_file(dir / "spike.raw", bytes);
  VolumeSpec spec;
  spec.kind = VolumeSpec::Kind::Raw;
  spec.path = dir / "spike.raw";
  spec.dims = dims;
  spec.type = VoxelType::UInt16;
  json doc = blob_scene(spec, {},
                        {{"projection", "orthographic"},
                         {"eye", {16, 16, -60}},
                         {"target", {16, 16, 0}},
                         {"up", {0, 1, 0}},
                         {"height", 512}});
  doc["transfer_function"] = {{"points", {{0, 0, 0, 0, 0}, {0.5, 1, 1, 1, 0}, {1, 1, 1, 1, 1}}}};
  doc["window"] = {0, 65535};
  const FrameOutput off = render_scene(dir.path(), doc);
  doc["render"]["lod_max_level"] = 2;
  const FrameOutput on = render_scene(dir.path(), doc);
  EXPECT_EQ(off.stats.bricks_skipped_empty, off.stats.bricks_total - 1);
  EXPECT_EQ(on.stats.bricks_skipped_empty, on.stats.bricks_total);
  EXPECT_EQ(on.stats.bricks_rendered, 0);
}

}  // namespace
}  // namespace bc
