// The Vulkan compositor equals the CPU compositor (contract §5) to 1e-6 on random tiles of every
// format, for the image and for the alpha it hands back to renderers.
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "host/composite/cpu_compositor.h"
#include "host/vulkan/vulkan_compositor.h"
#include "tests/vulkan/vulkan_test_device.h"

namespace bc {
namespace {

constexpr int kWidth = 45, kHeight = 37;

// Premultiplied rgba (colour <= alpha), some values tiny enough to be half denormals.
Tile random_tile(std::mt19937& rng, TileFormat format) {
  std::uniform_int_distribution<int> x0(0, kWidth - 1), y0(0, kHeight - 1);
  TileRect r;
  r.x = x0(rng);
  r.y = y0(rng);
  r.width = std::uniform_int_distribution<int>(1, kWidth - r.x)(rng);
  r.height = std::uniform_int_distribution<int>(1, kHeight - r.y)(rng);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> rgba(std::size_t(r.pixel_count()) * 4);
  for (std::size_t p = 0; p < rgba.size(); p += 4) {
    const float a = u(rng) < 0.1f ? u(rng) * 1e-4f : u(rng);
    for (int c = 0; c < 3; ++c) rgba[p + c] = a * u(rng);
    rgba[p + 3] = a;
  }
  return Tile::encode(r, format, rgba);
}

class CompositeEveryTileFormat : public ::testing::TestWithParam<TileFormat> {};

TEST_P(CompositeEveryTileFormat, RandomTilesCompositeAsOnTheCpu) {
  std::mt19937 rng(1234 + int(GetParam()));
  CpuCompositor cpu;
  const auto vulkan = make_vulkan_compositor(test::vulkan_context());
  EXPECT_EQ(vulkan->name(), "vulkan");
  for (int frame = 0; frame < 2; ++frame) {  // begin() clears what the last frame left
    cpu.begin(kWidth, kHeight);
    vulkan->begin(kWidth, kHeight);
    for (int i = 0; i < 12; ++i) {
      const Tile tile = random_tile(rng, GetParam());
      cpu.composite(tile);
      vulkan->composite(tile);
      const TileRect probe = random_tile(rng, TileFormat::RGBA8).rect;
      std::vector<float> a(std::size_t(probe.pixel_count())), b(a.size());
      cpu.read_alpha(probe, a);
      vulkan->read_alpha(probe, b);
      for (std::size_t p = 0; p < a.size(); ++p) ASSERT_NEAR(a[p], b[p], 1e-6) << "tile " << i << " pixel " << p;
    }
    const Image a = cpu.finish(), b = vulkan->finish();
    ASSERT_EQ(b.width, kWidth);
    ASSERT_EQ(b.height, kHeight);
    EXPECT_LE(max_abs_difference(a, b), 1e-6);
    EXPECT_GT(*std::max_element(a.rgba.begin(), a.rgba.end()), 0.5f);
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, CompositeEveryTileFormat,
                         ::testing::Values(TileFormat::RGBA32F, TileFormat::RGBA16F, TileFormat::RGBA8),
                         [](const auto& info) { return std::string(to_string(info.param)); });

TEST(VulkanCompositor, TileOutsideTheImageIsRefused) {
  const auto vulkan = make_vulkan_compositor(test::vulkan_context());
  vulkan->begin(8, 8);
  const std::vector<float> rgba(4 * 4 * 4, 0.5f);
  EXPECT_THROW(vulkan->composite(Tile::encode({6, 0, 4, 4}, TileFormat::RGBA32F, rgba)), std::invalid_argument);
}

}  // namespace
}  // namespace bc
