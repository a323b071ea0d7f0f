#pragma once
// Small scenes built in code for the renderer tests: a smooth synthetic field in memory, a
// transfer function with enough opacity that sampling errors show, and camera helpers.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include <glm/geometric.hpp>

#include "host/scene/scene.h"
#include "host/volume/memory_volume_source.h"

namespace bc::test {

// Stores f in [0, 1] as voxel n of a buffer of `type`: 255 f, 65535 f, 60000 f - 30000, or the
// float 3 f - 1 (replaced by `special` when it is set: NaN or +-Inf).
inline void store_voxel(std::vector<std::byte>& bytes, std::size_t n, VoxelType type, double f, float special = 0) {
  switch (type) {
    case VoxelType::UInt8: {
      const auto v = static_cast<std::uint8_t>(std::lround(255 * f));
      std::memcpy(&bytes[n], &v, 1);
      break;
    }
    case VoxelType::UInt16: {
      const auto v = static_cast<std::uint16_t>(std::lround(65535 * f));
      std::memcpy(&bytes[2 * n], &v, 2);
      break;
    }
    case VoxelType::Int16: {
      const auto v = static_cast<std::int16_t>(std::lround(60000 * f - 30000));
      std::memcpy(&bytes[2 * n], &v, 2);
      break;
    }
    case VoxelType::Float32: {
      const float v = special != 0 ? special : static_cast<float>(f * 3 - 1);  // NaN != 0 too
      std::memcpy(&bytes[4 * n], &v, 4);
      break;
    }
  }
}

inline VolumeInfo volume_info(const Index3& dims, VoxelType type, glm::dvec3 spacing, glm::dvec3 origin) {
  VolumeInfo info;
  info.dims = dims;
  info.spacing = spacing;
  info.origin = origin;
  info.type = type;
  return info;
}

// f in [0.05, 0.95]; with `specials`, every 97th float32 voxel NaN and every 89th +-Inf.
inline std::unique_ptr<VolumeSource> smooth_volume(const Index3& dims, VoxelType type, glm::dvec3 spacing = {1, 1, 1},
                                                   glm::dvec3 origin = {0, 0, 0}, bool specials = false) {
  const VolumeInfo info = volume_info(dims, type, spacing, origin);
  std::vector<std::byte> bytes(static_cast<std::size_t>(info.point_count()) * voxel_size(type));
  std::size_t n = 0;
  for (std::int64_t k = 0; k < dims[2]; ++k)
    for (std::int64_t j = 0; j < dims[1]; ++j)
      for (std::int64_t i = 0; i < dims[0]; ++i, ++n) {
        const double x = double(i) / (dims[0] - 1), y = double(j) / (dims[1] - 1), z = double(k) / (dims[2] - 1);
        const double f =
            0.5 + 0.25 * std::sin(7 * x + 2 * y) * std::cos(5 * z - 3 * x) + 0.2 * std::sin(11 * y * z + 1);
        float special = 0;
        if (specials && n % 97 == 50) special = std::numeric_limits<float>::quiet_NaN();
        if (specials && n % 89 == 30)
          special = (n / 89) % 2 ? std::numeric_limits<float>::infinity() : -std::numeric_limits<float>::infinity();
        store_voxel(bytes, n, type, f, special);
      }
  return std::make_unique<MemoryVolumeSource>(info, std::move(bytes), "synthetic");
}

inline TransferFunction test_transfer_function() {
  return TransferFunction({{0.0, 0.0, 0.0, 0.0, 0.0},
                           {0.3, 1.0, 0.5, 0.2, 0.05},
                           {0.55, 0.2, 0.8, 1.0, 0.35},
                           {0.55, 0.9, 0.9, 0.1, 0.1},
                           {1.0, 1.0, 1.0, 1.0, 0.6}});
}

// A perspective scene looking at the volume's centre from `eye` (world units).
inline Scene perspective_scene(const VolumeInfo& v, glm::dvec3 eye, int w = 40, int h = 32) {
  Scene s;
  s.transfer_function = test_transfer_function();
  s.camera.projection = Camera::Projection::Perspective;
  s.camera.eye = eye;
  s.camera.target = v.origin + glm::dvec3(v.dims[0] - 1, v.dims[1] - 1, v.dims[2] - 1) * v.spacing * 0.5;
  s.camera.up = {0, 0, 1};
  s.camera.fov_y = 40;
  s.image.width = w;
  s.image.height = h;
  s.render.step = 0.5;
  s.render.tau = 1.0;
  return s;
}

inline Scene orthographic_scene(const VolumeInfo& v, glm::dvec3 direction, double height, int w = 40, int h = 32) {
  Scene s = perspective_scene(v, {0, 0, 0}, w, h);
  s.camera.projection = Camera::Projection::Orthographic;
  s.camera.eye = s.camera.target - direction * 1000.0;
  s.camera.height = height;
  if (std::abs(direction.z) > 0.99 * glm::length(direction)) s.camera.up = {0, 1, 0};
  return s;
}

// The same cameras at 48x40 pixels with a given brick size.
inline Scene brick_perspective_scene(const VolumeInfo& v, glm::dvec3 eye, std::int64_t brick_size) {
  Scene s = perspective_scene(v, eye, 48, 40);
  s.render.brick_size = brick_size;
  return s;
}

inline Scene brick_orthographic_scene(const VolumeInfo& v, glm::dvec3 direction, double height,
                                      std::int64_t brick_size) {
  Scene s = orthographic_scene(v, direction, height, 48, 40);
  s.render.brick_size = brick_size;
  return s;
}

// contract §7.3's test scene: three blobs in a field of 0 (float32: with NaN and -Inf voxels in the empty space, +Inf
// ones inside the blobs): the space around them, inside bricks that hold a blob's edge, is empty.
inline std::unique_ptr<VolumeSource> blobs_volume(const Index3& dims, VoxelType type, glm::dvec3 spacing = {1, 1, 1},
                                                  glm::dvec3 origin = {0, 0, 0}) {
  const VolumeInfo info = volume_info(dims, type, spacing, origin);
  std::vector<std::byte> bytes(static_cast<std::size_t>(info.point_count()) * voxel_size(type));
  const glm::dvec3 centres[3] = {{0.3, 0.35, 0.4}, {0.7, 0.6, 0.55}, {0.45, 0.75, 0.3}};
  std::size_t n = 0;
  for (std::int64_t k = 0; k < dims[2]; ++k)
    for (std::int64_t j = 0; j < dims[1]; ++j)
      for (std::int64_t i = 0; i < dims[0]; ++i, ++n) {
        const glm::dvec3 p(double(i) / (dims[0] - 1), double(j) / (dims[1] - 1), double(k) / (dims[2] - 1));
        double f = 0;
        for (const glm::dvec3& c : centres) f = std::max(f, 1 - glm::length(p - c) / 0.18);
        float special = 0;
        if (type == VoxelType::Float32 && f == 0 && n % 97 == 50) special = std::numeric_limits<float>::quiet_NaN();
        if (type == VoxelType::Float32 && f == 0 && n % 89 == 30) special = -std::numeric_limits<float>::infinity();
        if (type == VoxelType::Float32 && f > 0.5 && n % 101 == 7) special = std::numeric_limits<float>::infinity();
        store_voxel(bytes, n, type, f, special);
      }
  return std::make_unique<MemoryVolumeSource>(info, std::move(bytes), "blobs");
}

// Opacity only above s = 0.1: the space around the blobs is empty.
inline TransferFunction high_values_only() {
  return TransferFunction(
      {{0.0, 0.0, 0.0, 0.0, 0.0}, {0.1, 0.3, 0.3, 0.3, 0.0}, {0.5, 1.0, 0.5, 0.2, 0.4}, {1.0, 1.0, 1.0, 1.0, 0.6}});
}

}  // namespace bc::test
