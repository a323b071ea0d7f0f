// What each agent reports of its own costs (issue #12): its per-frame fixed cost and the voxel
// bytes it read; across frames bricks stay with the agent that holds them, and the image stays
// the in-process one. A second survey of a scene with levels of detail reads no voxel.
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <numeric>

#include "agent/frame_assets.h"
#include "tests/distributed/distributed_fixture.h"

namespace bc {
namespace {

std::uint64_t read_bytes(const ManagedFrame& f) {
  return std::accumulate(f.agents.begin(), f.agents.end(), std::uint64_t(0),
                         [](std::uint64_t s, const AgentReport& a) { return s + a.read_bytes; });
}

std::uint64_t copies_sent(const ManagedFrame& f) {
  return std::accumulate(f.agents.begin(), f.agents.end(), std::uint64_t(0),
                         [](std::uint64_t s, const AgentReport& a) { return s + std::uint64_t(a.copies); });
}

TEST(AgentCosts, EachAgentReportsItsPerFrameFixedCostAndTheBytesItRead) {
  const test::Reference ref(test::distributed_scene());
  Manager manager(ref.scene, test::quick_manager("combined"));
  const auto agents = test::start_agents(manager, 2);
  const ManagedFrame first = manager.render_frame();
  const ManagedFrame second = manager.render_frame();
  manager.dismiss_agents();
  for (const ManagedFrame* f : {&first, &second}) {
    EXPECT_LE(max_abs_difference(f->output.image, ref.expected), 1e-6);
    ASSERT_EQ(f->agents.size(), 2u);
    for (const AgentReport& a : f->agents) {
      if (a.copies == 0) continue;  // an agent sent nothing this frame set up nothing
      EXPECT_GT(a.setup_seconds, 0) << a.name;
      EXPECT_LT(a.setup_seconds, f->output.stats.wall_seconds) << a.name;
      EXPECT_LE(a.bricks_read, a.copies) << a.name;
    }
  }
  // Frame 1: every rendered brick was read by the agent that rendered it (49^3 uint8 in 8-cell
  // bricks with one ghost layer: at most 10^3 bytes each).
  EXPECT_GE(read_bytes(first), std::uint64_t(first.output.stats.bricks_rendered) * 8 * 8 * 8);
  EXPECT_LE(read_bytes(first), std::uint64_t(copies_sent(first)) * 11 * 11 * 11);
  // Frame 2: the agents hold what they read, and most bricks went back to where they were.
  EXPECT_LT(read_bytes(second), read_bytes(first));
  EXPECT_GT(second.bricks_at_home, 0);
  EXPECT_EQ(first.bricks_at_home, 0) << "nobody holds a brick before the first frame";
}

// A raw volume in a folder of the test's own, with XDG_CACHE_HOME (where pyramid levels go) in it.
struct RawVolumeDir {
  std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("brickcast-survey-" + std::to_string(::getpid()));
  std::string saved_cache;
  bool had_cache = false;
  RawVolumeDir() {
    std::filesystem::create_directories(dir);
    const char* old = std::getenv("XDG_CACHE_HOME");
    had_cache = old != nullptr;
    if (old) saved_cache = old;
    setenv("XDG_CACHE_HOME", (dir / "cache").c_str(), 1);
  }
  ~RawVolumeDir() {
    if (had_cache)
      setenv("XDG_CACHE_HOME", saved_cache.c_str(), 1);
    else
      unsetenv("XDG_CACHE_HOME");
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  // A 21x19x17 volume of `type` (uint16 or float32) and a scene with levels 1 and 2 of it.
  nlohmann::json scene(const std::string& type) const {
    const Index3 dims{21, 19, 17};
    const std::size_t n = std::size_t(dims[0] * dims[1] * dims[2]);
    std::ofstream out(dir / (type + ".raw"), std::ios::binary);
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint16_t u = std::uint16_t(i * 7919 % 4000);
      const float f = float(u) / 4000;
      out.write(type == "float32" ? reinterpret_cast<const char*>(&f) : reinterpret_cast<const char*>(&u),
                type == "float32" ? 4 : 2);
    }
    return {{"volume", {{"raw", (dir / (type + ".raw")).string()}, {"dims", dims}, {"type", type}}},
            {"camera", {{"projection", "perspective"}, {"eye", {90, 80, 70}}, {"target", {10, 9, 8}}, {"fov_y", 30}}},
            {"image", {{"width", 32}, {"height", 32}}},
            {"render", {{"brick_size", 8}, {"lod_max_level", 2}}},
            {"transfer_function", {{"points", {{0, 0, 0, 0, 0}, {1, 1, 1, 1, 0.5}}}}}};
  }
};

// contract §13, §7.1: the level ranges of a survey are cached beside the level-0 ones, so an
// agent that surveys the volume again (a new manager's start) opens no pyramid and reads no voxel:
// the level-0 ranges, histogram and window come from the range cache, the levels' too.
TEST(AgentCosts, ASecondSurveyOfALodSceneOpensNoPyramid) {
  const RawVolumeDir d;
  const nlohmann::json scene = d.scene("uint16");
  OpenedVolume first, second;
  const VolumeSurvey a = survey_volume(scene.dump(), true, true, true, 2, first, {d.dir});
  EXPECT_NE(first.pyramid, nullptr) << "the first survey must build the levels";
  const VolumeSurvey b = survey_volume(scene.dump(), true, true, true, 2, second, {d.dir});
  EXPECT_EQ(second.pyramid, nullptr) << "the second survey opened the pyramid";
  ASSERT_EQ(a.level_ranges.size(), 2u);
  ASSERT_EQ(b.level_ranges.size(), 2u);
  for (std::size_t l = 0; l < 2; ++l) {
    ASSERT_EQ(b.level_ranges[l].size(), a.level_ranges[l].size());
    for (std::size_t i = 0; i < a.level_ranges[l].size(); ++i) {
      EXPECT_EQ(b.level_ranges[l][i].lo, a.level_ranges[l][i].lo) << "level " << l + 1 << " brick " << i;
      EXPECT_EQ(b.level_ranges[l][i].hi, a.level_ranges[l][i].hi) << "level " << l + 1 << " brick " << i;
    }
  }
  ASSERT_TRUE(a.window && b.window);
  EXPECT_EQ(b.window->lo, a.window->lo);
  EXPECT_EQ(b.window->hi, a.window->hi);
}

// contract §13: an agent keeps its pyramid while what it was built from stays, compared exactly:
// an integer volume's levels do not depend on the window; a float32 volume's do (its infinities
// take the window's ends), to the last bit of either end.
TEST(AgentCosts, ThePyramidStaysAcrossIntegerWindowsAndIsRebuiltForAFloatWindowOneUlpAway) {
  const RawVolumeDir d;
  const auto pyramid_for = [&](const nlohmann::json& scene, ValueRange window, OpenedVolume& opened) {
    const Scene s = parse_scene(scene, "test scene", "/");
    const FrameTerms terms{BrickDataMode::Shared, window, read_volume_info(s.volume), std::nullopt};
    load_frame_assets(scene.dump(), write_frame_terms(terms).dump(), opened, {d.dir});
    return opened.pyramid;  // held, so that a new pyramid cannot take the old one's address
  };
  OpenedVolume u16;
  const nlohmann::json integer = d.scene("uint16");
  const auto p = pyramid_for(integer, {0, 4000}, u16);
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(pyramid_for(integer, {5, 3999}, u16).get(), p.get())
      << "a window change rebuilt an integer volume's pyramid";
  OpenedVolume f32;
  const nlohmann::json real = d.scene("float32");
  const auto q = pyramid_for(real, {0, 1}, f32);
  ASSERT_NE(q, nullptr);
  EXPECT_EQ(pyramid_for(real, {0, 1}, f32).get(), q.get());
  EXPECT_NE(pyramid_for(real, {0, std::nextafter(1.0, 2.0)}, f32).get(), q.get())
      << "a float32 pyramid was kept for a window one ulp away";
}

}  // namespace
}  // namespace bc
