#pragma once
// Rays in grid units and the exact set of samples a box owns (contract §4).
//
// Every renderer decides membership on the same double-precision position
// g_k = o + ((k + j) * dt) * d (grid units, no fused multiply-add; j the ray's contract §12
// jitter, 0 when off), so the reference, the CPU caster
// and the Vulkan shader take exactly the same samples, and a split volume takes each sample
// exactly once. Per axis g_k is monotone in k, so the samples a box owns form one contiguous
// run of k: renderers find its two ends exactly and march in between in float.
#include <cmath>
#include <cstdint>

#include "host/render/sampling.h"
#include "host/scene/camera.h"
#include "host/volume/brick_grid.h"
#include "host/volume/volume_info.h"

namespace bc {

struct GridRay {
  double o[3];
  double d[3];
  double j = 0;  // contract §12: the pixel's jitter in [0, 1), in steps; 0 without jitter
};

inline GridRay to_grid(const Ray& ray, const VolumeInfo& v, double jitter = 0) {
  GridRay g;
  for (int a = 0; a < 3; ++a) {
    g.o[a] = (ray.origin[a] - v.origin[a]) / v.spacing[a];
    g.d[a] = ray.direction[a] / v.spacing[a];
  }
  g.j = jitter;
  return g;
}

// contract §4, §12: g_k = o + ((k + j) dt) d. double(k) + 0 is double(k): without jitter the
// positions are §4's bit for bit.
inline double grid_position(const GridRay& r, std::int64_t k, double dt, int axis) {
  const double t = (static_cast<double>(k) + r.j) * dt;
  return r.o[axis] + t * r.d[axis];
}

// A box of grid-unit positions [lo, hi), closed at hi on the axes where `closed` is set.
struct OwnedBox {
  double lo[3];
  double hi[3];
  bool closed[3];
};

// contract §4 ownership: brick i owns i*b <= g < (i+1)*b; the last on an axis also owns dims-1.
inline OwnedBox owned_box(const BrickGrid& grid, const Index3& brick) {
  const GridBox cells = grid.cells(brick);
  OwnedBox box;
  for (int a = 0; a < 3; ++a) {
    box.lo[a] = static_cast<double>(cells.lo[a]);
    box.hi[a] = static_cast<double>(cells.hi[a]);
    box.closed[a] = grid.is_last(brick, a);
  }
  return box;
}

// contract §1: the domain D = [0, dims-1] in grid units.
inline OwnedBox domain_box(const VolumeInfo& v) {
  OwnedBox box;
  for (int a = 0; a < 3; ++a) {
    box.lo[a] = 0;
    box.hi[a] = static_cast<double>(v.dims[a] - 1);
    box.closed[a] = true;
  }
  return box;
}

inline bool owns_sample(const GridRay& r, std::int64_t k, double dt, const OwnedBox& box) {
  for (int a = 0; a < 3; ++a)
    if (!sampling::owns(grid_position(r, k, dt, a), box.lo[a], box.hi[a], box.closed[a])) return false;
  return true;
}

// The exact run [first, last] of sample indices (k >= 1) the box owns; empty when last < first.
inline sampling::SampleRange owned_samples(const GridRay& r, const OwnedBox& box, double dt) {
  sampling::SampleRange range = sampling::sample_range(r.o, r.d, box.lo, box.hi, dt, r.j);
  while (range.first <= range.last && !owns_sample(r, range.first, dt, box)) ++range.first;
  while (range.last >= range.first && !owns_sample(r, range.last, dt, box)) --range.last;
  return range;
}

}  // namespace bc
