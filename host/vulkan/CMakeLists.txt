# The Vulkan context, the compositor and the brick renderer (agent/vulkan sources too).
