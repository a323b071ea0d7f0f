// Device selection and its errors (host/vulkan/vulkan_context.h).
#include <cstdlib>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "host/error.h"
#include "host/vulkan/vulkan_context.h"
#include "tests/vulkan/vulkan_test_device.h"

namespace bc {
namespace {

TEST(VulkanContext, FindsADeviceWithDoublePrecisionShaders) {
  const auto context = test::vulkan_context();
  EXPECT_FALSE(context->device_name().empty());
  EXPECT_TRUE(context->physical_device().getFeatures().shaderFloat64);
}

TEST(VulkanContext, PicksTheDeviceWhoseNameContainsTheGivenOne) {
  const std::string name = test::vulkan_context()->device_name();
  const auto again = VulkanContext::create(name.substr(0, 4));
  EXPECT_EQ(again->device_name().substr(0, 4), name.substr(0, 4));
}

TEST(VulkanContext, UnknownDeviceNameIsAClearError) {
  try {
    VulkanContext::create("no-such-device-4711");
    FAIL() << "expected bc::Error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("no-such-device-4711"), std::string::npos) << what;
    EXPECT_NE(what.find("available"), std::string::npos) << what;
  }
}

TEST(VulkanContext, NoDriverAtAllNamesTheFix) {
  // The loader reads VK_DRIVER_FILES / VK_ICD_FILENAMES when an instance is created; both are
  // restored afterwards for the tests that share this process.
  const auto saved = [](const char* n) {
    const char* v = std::getenv(n);
    return v ? std::optional<std::string>(v) : std::nullopt;
  };
  const auto drivers = saved("VK_DRIVER_FILES"), icds = saved("VK_ICD_FILENAMES");
  setenv("VK_DRIVER_FILES", "/nonexistent/brickcast_icd.json", 1);
  setenv("VK_ICD_FILENAMES", "/nonexistent/brickcast_icd.json", 1);
  std::string what;
  try {
    VulkanContext::create("");
  } catch (const Error& e) {
    what = e.what();
  }
  const auto restore = [](const char* n, const std::optional<std::string>& v) {
    if (v)
      setenv(n, v->c_str(), 1);
    else
      unsetenv(n);
  };
  restore("VK_DRIVER_FILES", drivers);
  restore("VK_ICD_FILENAMES", icds);
  EXPECT_NE(what.find("no Vulkan device found"), std::string::npos) << "got: '" << what << "'";
  EXPECT_NE(what.find("mesa-vulkan-drivers"), std::string::npos) << what;
}

}  // namespace
}  // namespace bc
