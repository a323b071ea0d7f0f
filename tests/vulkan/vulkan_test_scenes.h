#pragma once
// Small scenes built in code for the Vulkan tests: a smooth field in memory in any voxel type
// (float32 optionally with NaN and +-Inf voxels), a transfer function with enough opacity that
// a sample taken or missed shows, and perspective / orthographic cameras on the volume.
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include <glm/geometric.hpp>

#include "host/scene/scene.h"
#include "host/volume/memory_volume_source.h"

namespace bc::test {

template <typename T>
void store(std::vector<std::byte>& bytes, std::size_t n, T v) {
  std::memcpy(&bytes[n * sizeof(T)], &v, sizeof(T));
}

// f in [0.05, 0.95]; every 97th float32 voxel NaN and every 89th +-Inf when `specials`.
inline std::unique_ptr<VolumeSource> field_volume(const Index3& dims, VoxelType type, glm::dvec3 spacing = {1, 1, 1},
                                                  glm::dvec3 origin = {0, 0, 0}, bool specials = false) {
  VolumeInfo info;
  info.dims = dims;
  info.spacing = spacing;
  info.origin = origin;
  info.type = type;
  std::vector<std::byte> bytes(static_cast<std::size_t>(info.point_count()) * voxel_size(type));
  std::size_t n = 0;
  for (std::int64_t k = 0; k < dims[2]; ++k)
    for (std::int64_t j = 0; j < dims[1]; ++j)
      for (std::int64_t i = 0; i < dims[0]; ++i, ++n) {
        const double x = double(i) / (dims[0] - 1), y = double(j) / (dims[1] - 1), z = double(k) / (dims[2] - 1);
        const double f = 0.5 + 0.25 * std::sin(6 * x + 3 * y) * std::cos(4 * z - 2 * x) + 0.2 * std::sin(9 * y * z + 1);
        switch (type) {
          case VoxelType::UInt8: store(bytes, n, static_cast<std::uint8_t>(std::lround(255 * f))); break;
          case VoxelType::UInt16: store(bytes, n, static_cast<std::uint16_t>(std::lround(65535 * f))); break;
          case VoxelType::Int16: store(bytes, n, static_cast<std::int16_t>(std::lround(64000 * f - 32000))); break;
          case VoxelType::Float32: {
            float v = static_cast<float>(3 * f - 1);
            if (specials && n % 97 == 50) v = std::numeric_limits<float>::quiet_NaN();
            if (specials && n % 89 == 30) v = (n / 89) % 2 ? std::numeric_limits<float>::infinity()
                                                           : -std::numeric_limits<float>::infinity();
            store(bytes, n, v);
            break;
          }
        }
      }
  return std::make_unique<MemoryVolumeSource>(info, std::move(bytes), "vulkan-test-field");
}

inline TransferFunction test_transfer_function() {
  return TransferFunction({{0.0, 0.0, 0.0, 0.0, 0.0},
                           {0.3, 1.0, 0.5, 0.2, 0.06},
                           {0.5, 0.2, 0.8, 1.0, 0.3},
                           {0.5, 0.9, 0.9, 0.1, 0.12},  // a repeated s: right-continuous
                           {1.0, 1.0, 1.0, 1.0, 0.5}});
}

inline glm::dvec3 centre(const VolumeInfo& v) {
  return v.origin + glm::dvec3(v.dims[0] - 1, v.dims[1] - 1, v.dims[2] - 1) * v.spacing * 0.5;
}

// Looks at the volume's centre from `eye` (world units); 48x40 pixels.
inline Scene perspective_scene(const VolumeInfo& v, glm::dvec3 eye, std::int64_t brick_size) {
  Scene s;
  s.transfer_function = test_transfer_function();
  s.camera.projection = Camera::Projection::Perspective;
  s.camera.eye = eye;
  s.camera.target = centre(v);
  s.camera.up = {0, 0, 1};
  s.camera.fov_y = 40;
  s.image.width = 48;
  s.image.height = 40;
  s.render.step = 0.5;
  s.render.tau = 1.0;
  s.render.brick_size = brick_size;
  return s;
}

inline Scene orthographic_scene(const VolumeInfo& v, glm::dvec3 direction, double height, std::int64_t brick_size) {
  Scene s = perspective_scene(v, {0, 0, 0}, brick_size);
  s.camera.projection = Camera::Projection::Orthographic;
  s.camera.eye = s.camera.target - direction * 500.0;
  s.camera.height = height;
  if (std::abs(direction.z) > 0.99 * std::sqrt(glm::dot(direction, direction))) s.camera.up = {0, 1, 0};
  return s;
}

}  // namespace bc::test
