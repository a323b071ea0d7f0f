#include "host/vulkan/vulkan_context.h"

#include <algorithm>
#include <cstdlib>
#include <optional>
#include <vector>

#include "host/error.h"

namespace bc {

namespace {

constexpr const char* kNoDevice =
    "no Vulkan device found: install mesa-vulkan-drivers (lavapipe) or a GPU driver; VK_DRIVER_FILES=... selects an "
    "ICD";
constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

// BRICKCAST_VULKAN_VALIDATION=1 turns the Khronos validation layer on where it is installed.
bool validation_requested() {
  const char* v = std::getenv("BRICKCAST_VULKAN_VALIDATION");
  return v && std::string(v) == "1";
}

vk::raii::Instance make_instance(const vk::raii::Context& context) {
  // Vulkan 1.1: the shaders are SPIR-V 1.3 (glslang --target-env vulkan1.1).
  const vk::ApplicationInfo app("brickcast", 1, "brickcast", 1, VK_API_VERSION_1_1);
  std::vector<const char*> layers;
  if (validation_requested()) {
    const auto available = context.enumerateInstanceLayerProperties();
    if (std::any_of(available.begin(), available.end(),
                    [](const vk::LayerProperties& l) { return std::string(l.layerName.data()) == kValidationLayer; }))
      layers.push_back(kValidationLayer);
  }
  try {
    return vk::raii::Instance(context, vk::InstanceCreateInfo({}, &app, layers, {}));
  } catch (const vk::SystemError&) {
    // No loader-visible driver at all (VK_ERROR_INCOMPATIBLE_DRIVER and friends).
    throw Error(kNoDevice);
  }
}

// Lower is better: discrete, integrated, virtual, CPU (lavapipe), anything else.
int type_rank(vk::PhysicalDeviceType t) {
  switch (t) {
    case vk::PhysicalDeviceType::eDiscreteGpu:
      return 0;
    case vk::PhysicalDeviceType::eIntegratedGpu:
      return 1;
    case vk::PhysicalDeviceType::eVirtualGpu:
      return 2;
    case vk::PhysicalDeviceType::eCpu:
      return 3;
    default:
      return 4;
  }
}

vk::raii::PhysicalDevice pick_device(const vk::raii::Instance& instance, const std::string& name) {
  std::vector<vk::raii::PhysicalDevice> devices;
  try {
    devices = vk::raii::PhysicalDevices(instance);
  } catch (const vk::SystemError&) {
    throw Error(kNoDevice);
  }
  // Only Vulkan 1.1 devices can run the shaders.
  std::erase_if(devices,
                [](const vk::raii::PhysicalDevice& d) { return d.getProperties().apiVersion < VK_API_VERSION_1_1; });
  if (devices.empty()) throw Error(kNoDevice);
  if (!name.empty()) {
    std::string names;
    for (auto& d : devices) {
      const std::string n = d.getProperties().deviceName.data();
      if (n.find(name) != std::string::npos) return std::move(d);
      names += (names.empty() ? "" : ", ") + ("'" + n + "'");
    }
    throw Error("no Vulkan device named like '" + name + "' (available: " + names + ")");
  }
  std::stable_sort(devices.begin(), devices.end(), [](const auto& a, const auto& b) {
    return type_rank(a.getProperties().deviceType) < type_rank(b.getProperties().deviceType);
  });
  return std::move(devices.front());
}

std::uint32_t compute_queue_family(const vk::raii::PhysicalDevice& device) {
  const auto families = device.getQueueFamilyProperties();
  for (std::uint32_t i = 0; i < families.size(); ++i)
    if (families[i].queueFlags & vk::QueueFlagBits::eCompute) return i;
  throw Error(std::string("Vulkan device '") + device.getProperties().deviceName.data() + "' has no compute queue");
}

vk::raii::Device make_device(const vk::raii::PhysicalDevice& physical, std::uint32_t family) {
  const std::string name = physical.getProperties().deviceName.data();
  // Sample positions are decided in double (host/render/grid_ray.h): the shaders need fp64.
  if (!physical.getFeatures().shaderFloat64)
    throw Error("Vulkan device '" + name +
                "' lacks the shaderFloat64 feature (double precision in shaders), "
                "which brickcast's exact sample positions need");
  vk::PhysicalDeviceFeatures features;
  features.shaderFloat64 = VK_TRUE;
  const float priority = 1.0f;
  const vk::DeviceQueueCreateInfo queue({}, family, 1, &priority);
  return vk::raii::Device(physical, vk::DeviceCreateInfo({}, queue, {}, {}, &features));
}

}  // namespace

std::shared_ptr<VulkanContext> VulkanContext::create(const std::string& device_name) {
  return std::shared_ptr<VulkanContext>(new VulkanContext(device_name));
}

VulkanContext::VulkanContext(const std::string& device_name)
    : instance_(make_instance(context_)),
      physical_device_(pick_device(instance_, device_name)),
      device_name_(physical_device_.getProperties().deviceName.data()),
      queue_family_(compute_queue_family(physical_device_)),
      device_(make_device(physical_device_, queue_family_)),
      queue_(device_, queue_family_, 0),
      memory_(physical_device_.getMemoryProperties()) {}

void VulkanContext::submit(const vk::raii::CommandBuffer& commands, const vk::raii::Fence& fence) const {
  const vk::CommandBuffer cmd = *commands;
  const vk::SubmitInfo info({}, {}, cmd);
  const std::lock_guard lock(queue_mutex_);
  queue_.submit(info, *fence);
}

std::uint32_t VulkanContext::memory_type(std::uint32_t type_bits, vk::MemoryPropertyFlags required,
                                         vk::MemoryPropertyFlags preferred) const {
  std::optional<std::uint32_t> fallback;
  for (std::uint32_t i = 0; i < memory_.memoryTypeCount; ++i) {
    if (!(type_bits & (1u << i))) continue;
    const auto flags = memory_.memoryTypes[i].propertyFlags;
    if ((flags & required) != required) continue;
    if ((flags & preferred) == preferred) return i;
    if (!fallback) fallback = i;
  }
  if (fallback) return *fallback;
  throw Error("Vulkan device '" + device_name_ + "' has no memory type with the properties " + vk::to_string(required));
}

bool VulkanContext::supports_linear_filter(vk::Format format) const {
  const auto props = physical_device_.getFormatProperties(format);
  return bool(props.optimalTilingFeatures & vk::FormatFeatureFlagBits::eSampledImageFilterLinear);
}

}  // namespace bc
