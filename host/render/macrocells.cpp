#include "host/render/macrocells.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "host/render/brick_visibility.h"
#include "host/render/voxel_access.h"

namespace bc {

namespace {

void include(BrickValueRange& r, double v) {
  if (std::isnan(v)) return;
  if (std::isinf(v)) {
    (v > 0 ? r.pos_inf : r.neg_inf) = true;
    return;
  }
  r.lo = std::min(r.lo, v);
  r.hi = std::max(r.hi, v);
}

void merge(BrickValueRange& r, const BrickValueRange& o) {
  r.lo = std::min(r.lo, o.lo);
  r.hi = std::max(r.hi, o.hi);
  r.pos_inf = r.pos_inf || o.pos_inf;
  r.neg_inf = r.neg_inf || o.neg_inf;
}

constexpr BrickValueRange kNone{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                                false, false};

template <typename T>
std::vector<BrickValueRange> own_ranges(const BrickData& data, const MacrocellRanges& m) {
  const VoxelView<T> view(data.voxels.data(), data.points);
  std::vector<BrickValueRange> out(std::size_t(m.count[0] * m.count[1] * m.count[2]), kNone);
  Index3 c;
  for (c[2] = 0; c[2] < m.count[2]; ++c[2])
    for (c[1] = 0; c[1] < m.count[1]; ++c[1])
      for (c[0] = 0; c[0] < m.count[0]; ++c[0]) {
        // Its cells' corner points: lo .. min(lo + size, cells.hi), planes shared with neighbours.
        Index3 lo, hi;
        for (int a = 0; a < 3; ++a) {
          lo[a] = m.cells.lo[a] + c[a] * m.size;
          hi[a] = std::min(lo[a] + m.size, m.cells.hi[a]);
        }
        BrickValueRange& r = out[std::size_t(c[0] + m.count[0] * (c[1] + m.count[1] * c[2]))];
        for (std::int64_t k = lo[2]; k <= hi[2]; ++k)
          for (std::int64_t j = lo[1]; j <= hi[1]; ++j) {
            const T* row = &view.data[(lo[0] - view.lo[0]) + view.nx * (j - view.lo[1]) + view.nxy * (k - view.lo[2])];
            if constexpr (std::is_floating_point_v<T>) {
              for (std::int64_t i = 0; i <= hi[0] - lo[0]; ++i) include(r, double(row[i]));
            } else {
              T mn = row[0], mx = row[0];
              for (std::int64_t i = 1; i <= hi[0] - lo[0]; ++i) mn = std::min(mn, row[i]), mx = std::max(mx, row[i]);
              include(r, double(mn));
              include(r, double(mx));
            }
          }
      }
  return out;
}

}  // namespace

std::shared_ptr<const MacrocellRanges> macrocell_ranges(const BrickData& data, const GridBox& cells, int size) {
  if (size < 1 || (size & (size - 1)) != 0)
    throw std::invalid_argument("macrocell size must be a power of two, got " + std::to_string(size));
  return data.macrocells.get_or_make(
      [&](const MacrocellRanges& m) { return m.cells == cells && m.size == size; },
      [&] {
        auto m = std::make_shared<MacrocellRanges>();
        m->cells = cells;
        m->size = size;
        for (int a = 0; a < 3; ++a) m->count[a] = (cells.extent(a) + size - 1) / size;
        const std::vector<BrickValueRange> own =
            dispatch_voxel_type(data.type, [&](auto tag) { return own_ranges<decltype(tag)>(data, *m); });
        m->ranges.assign(own.size(), kNone);
        const Index3& n = m->count;
        for (std::int64_t z = 0; z < n[2]; ++z)
          for (std::int64_t y = 0; y < n[1]; ++y)
            for (std::int64_t x = 0; x < n[0]; ++x) {
              BrickValueRange& r = m->ranges[std::size_t(x + n[0] * (y + n[1] * z))];
              for (std::int64_t k = std::max<std::int64_t>(0, z - 1); k <= std::min(n[2] - 1, z + 1); ++k)
                for (std::int64_t j = std::max<std::int64_t>(0, y - 1); j <= std::min(n[1] - 1, y + 1); ++j)
                  for (std::int64_t i = std::max<std::int64_t>(0, x - 1); i <= std::min(n[0] - 1, x + 1); ++i)
                    merge(r, own[std::size_t(i + n[0] * (j + n[1] * k))]);
            }
        return std::shared_ptr<const MacrocellRanges>(std::move(m));
      });
}

std::vector<std::uint8_t> empty_macrocells(const MacrocellRanges& m, const FrameSetup& frame) {
  std::vector<std::uint8_t> out(m.ranges.size(), 0);
  // The casters interpolate and normalise in float: a value a few ulp outside the range, or a
  // scalar a few ulp past a transfer-function point, must still find zero opacity. 1e-5 of the
  // largest magnitude in play is far above float's rounding there (2^-23 = 1.2e-7 per operation).
  const double scale = std::max(std::abs(frame.window.lo), std::abs(frame.window.hi));
  for (std::size_t i = 0; i < m.ranges.size(); ++i) {
    BrickValueRange r = m.ranges[i];
    if (r.lo <= r.hi) {
      const double margin = 1e-5 * std::max({scale, std::abs(r.lo), std::abs(r.hi), 1e-30});
      r.lo -= margin;
      r.hi += margin;
    }
    out[i] = brick_is_empty(r, frame) ? 1 : 0;
  }
  return out;
}

int kept_runs(const MacrocellRanges& m, const std::uint8_t* empty, const GridRay& ray, double dt, std::int64_t first,
              std::int64_t last, KeptRun* out, int capacity) {
  // contract §7.3: a sample's macrocell is that of its §1 cell, clamped to the brick's cells.
  // Cells lie at or above 0, so truncation clamps as floor would; the size is a power of two.
  int shift = 0;
  while ((1 << shift) < m.size) ++shift;
  auto macro = [&](std::int64_t k, std::int64_t c[3]) {
    for (int a = 0; a < 3; ++a) {
      const double g = grid_position(ray, k, dt, a);
      const auto cell =
          std::clamp<std::int64_t>(static_cast<std::int64_t>(g), m.cells.lo[a], m.cells.hi[a] - 1) - m.cells.lo[a];
      c[a] = cell >> shift;
    }
  };
  auto same = [&](std::int64_t k, const std::int64_t c[3]) {
    std::int64_t d[3];
    macro(k, d);
    return d[0] == c[0] && d[1] == c[1] && d[2] == c[2];
  };
  // Only to guess where the ray leaves a macrocell; the guess is then settled exactly.
  double inv_d[3];
  for (int a = 0; a < 3; ++a) inv_d[a] = ray.d[a] != 0 ? 1 / ray.d[a] : 0;
  const double inv_dt = 1 / dt;
  int runs = 0;
  auto length = [&](int r) { return out[r].taken_end - (r > 0 ? out[r - 1].taken_end : 0); };
  std::int64_t c[3];
  macro(first, c);
  for (std::int64_t k = first; k <= last;) {
    // The last sample in this macrocell: where the ray leaves its box, then settled exactly
    // (the macrocell index is monotone in k on each axis).
    double t_exit = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      if (ray.d[a] > 0 && c[a] < m.count[a] - 1)
        t_exit = std::min(t_exit, (double(m.cells.lo[a] + ((c[a] + 1) << shift)) - ray.o[a]) * inv_d[a]);
      if (ray.d[a] < 0 && c[a] > 0)
        t_exit = std::min(t_exit, (double(m.cells.lo[a] + (c[a] << shift)) - ray.o[a]) * inv_d[a]);
    }
    std::int64_t end = last;
    if (t_exit < std::numeric_limits<double>::infinity()) {
      const double estimate = t_exit * inv_dt - ray.j;
      end = estimate < double(k) ? k : estimate > double(last) ? last : std::int64_t(estimate);
    }
    while (end > k && !same(end, c)) --end;
    std::int64_t next[3] = {c[0], c[1], c[2]};
    while (end < last) {
      macro(end + 1, next);
      if (next[0] != c[0] || next[1] != c[1] || next[2] != c[2]) break;
      ++end;
    }
    if (!empty[std::size_t(c[0] + m.count[0] * (c[1] + m.count[1] * c[2]))]) {
      const auto begin = std::int32_t(k - first), n = std::int32_t(end - k + 1);
      if (runs > 0 && out[runs - 1].begin + length(runs - 1) == begin) {
        out[runs - 1].taken_end += n;  // continues the run before
      } else if (runs < capacity) {
        out[runs] = {begin, (runs > 0 ? out[runs - 1].taken_end : 0) + n};
        ++runs;
      } else {
        // Out of room: the last run takes the rest of the ray, skipped samples included.
        out[runs - 1].taken_end += std::int32_t(last - first + 1) - (out[runs - 1].begin + length(runs - 1));
        return runs;
      }
    }
    for (int a = 0; a < 3; ++a) c[a] = next[a];
    k = end + 1;
  }
  return runs;
}

}  // namespace bc
