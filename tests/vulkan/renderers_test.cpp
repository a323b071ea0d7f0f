// agent/renderers.h: every program picks its brick renderer by name through one function.
#include "agent/renderers.h"

#include <gtest/gtest.h>

#include "host/error.h"

TEST(RendererByName, CpuNeedsNoVulkanContext) {
  std::shared_ptr<bc::VulkanContext> vulkan;
  const auto r = bc::make_brick_renderer("cpu", 1, vulkan);
  EXPECT_EQ(r->name(), "cpu");
  EXPECT_EQ(vulkan, nullptr);
}

TEST(RendererByName, VulkanCreatesTheContextOnceAndSharesIt) {
  std::shared_ptr<bc::VulkanContext> vulkan;
  const auto first = bc::make_brick_renderer("vulkan", 0, vulkan);
  EXPECT_EQ(first->name(), "vulkan");
  ASSERT_NE(vulkan, nullptr);
  const auto context = vulkan;
  const auto second = bc::make_brick_renderer("vulkan", 0, vulkan);
  EXPECT_EQ(vulkan, context);
}

TEST(RendererByName, AnUnknownNameIsRefusedListingTheKnownOnes) {
  std::shared_ptr<bc::VulkanContext> vulkan;
  try {
    bc::make_brick_renderer("cuda", 0, vulkan);
    FAIL() << "no error";
  } catch (const bc::Error& e) {
    EXPECT_STREQ(e.what(), "unknown brick renderer \"cuda\" (known: cpu, vulkan)");
  }
}
