#pragma once
// The Vulkan device the tests run on: BRICKCAST_TEST_VULKAN_DEVICE (set to lavapipe's
// "llvmpipe" by ctest), else the default choice. One context per test process.
#include <cstdlib>
#include <memory>
#include <string>

#include "host/vulkan/vulkan_context.h"

namespace bc::test {

inline std::shared_ptr<VulkanContext> vulkan_context() {
  static const std::shared_ptr<VulkanContext> context = [] {
    const char* name = std::getenv("BRICKCAST_TEST_VULKAN_DEVICE");
    return VulkanContext::create(name ? name : "");
  }();
  return context;
}

}  // namespace bc::test
