#include "agent/reference/reference_renderer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <optional>
#include <thread>
#include <vector>

#include "host/error.h"
#include "host/render/grid_ray.h"
#include "host/render/preintegration_table.h"
#include "host/render/sampling.h"
#include "host/render/shading.h"
#include "host/render/voxel_access.h"
#include "host/volume/volume_source.h"

namespace bc {

namespace {

template <typename T>
struct ReferenceSampler {
  VoxelView<T> view;
  Index3 dims;
  double lo, hi;

  double value(std::int64_t i, std::int64_t j, std::int64_t k) const {
    return sampling::replace_infinity(static_cast<double>(view.at(i, j, k)), lo, hi);
  }

  // contract §1: trilinear over the cell c = min(floor(g), dims - 2); NaN if a corner is NaN.
  double trilinear(const double g[3]) const {
    std::int64_t c[3];
    double w[3];
    for (int a = 0; a < 3; ++a) {
      c[a] = std::min<std::int64_t>(static_cast<std::int64_t>(std::floor(g[a])), dims[a] - 2);
      w[a] = g[a] - static_cast<double>(c[a]);
    }
    double v = 0;
    for (int corner = 0; corner < 8; ++corner) {
      const int dx = corner & 1, dy = (corner >> 1) & 1, dz = (corner >> 2) & 1;
      const double weight = (dx ? w[0] : 1 - w[0]) * (dy ? w[1] : 1 - w[1]) * (dz ? w[2] : 1 - w[2]);
      const double f = value(c[0] + dx, c[1] + dy, c[2] + dz);
      if (std::isnan(f)) return f;
      v += weight * f;
    }
    return v;
  }

  double nearest(const double g[3]) const {
    std::int64_t n[3];
    nearest_index(g, n);
    return value(n[0], n[1], n[2]);
  }

  void nearest_index(const double g[3], std::int64_t n[3]) const {
    for (int a = 0; a < 3; ++a)
      n[a] = std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor(g[a] + 0.5)), 0, dims[a] - 1);
  }

  // contract §10: the gradient at grid point (i, j, k), world units.
  void point_gradient(std::int64_t i, std::int64_t j, std::int64_t k, const glm::dvec3& spacing, double out[3]) const {
    out[0] = shading::axis_gradient<double>([&](std::int64_t q) { return value(q, j, k); }, i, dims[0], spacing.x);
    out[1] = shading::axis_gradient<double>([&](std::int64_t q) { return value(i, q, k); }, j, dims[1], spacing.y);
    out[2] = shading::axis_gradient<double>([&](std::int64_t q) { return value(i, j, q); }, k, dims[2], spacing.z);
  }

  // contract §10: the gradient at a sample, trilinear over its cell's corner gradients (nearest:
  // the gradient of the grid point it takes).
  void gradient(const double g[3], bool nearest_point, const glm::dvec3& spacing, double out[3]) const {
    if (nearest_point) {
      std::int64_t n[3];
      nearest_index(g, n);
      point_gradient(n[0], n[1], n[2], spacing, out);
      return;
    }
    std::int64_t c[3];
    double w[3];
    for (int a = 0; a < 3; ++a) {
      c[a] = std::min<std::int64_t>(static_cast<std::int64_t>(std::floor(g[a])), dims[a] - 2);
      w[a] = g[a] - static_cast<double>(c[a]);
    }
    out[0] = out[1] = out[2] = 0;
    for (int corner = 0; corner < 8; ++corner) {
      const int dx = corner & 1, dy = (corner >> 1) & 1, dz = (corner >> 2) & 1;
      const double weight = (dx ? w[0] : 1 - w[0]) * (dy ? w[1] : 1 - w[1]) * (dz ? w[2] : 1 - w[2]);
      double q[3];
      point_gradient(c[0] + dx, c[1] + dy, c[2] + dz, spacing, q);
      for (int a = 0; a < 3; ++a) out[a] += weight * q[a];
    }
  }
};

}  // namespace

ReferenceResult render_reference(const FrameSetup& frame, const VolumeSource& volume) {
  if (frame.render.lod_max_level > 0)
    throw Error(
        "render.lod_max_level: the reference renderer does not implement levels of detail (contract §13) "
        "yet; render with --renderer cpu, or set render.lod_max_level to 0");
  const VolumeInfo& info = volume.info();
  std::vector<std::byte> voxels(static_cast<std::size_t>(info.point_count()) * voxel_size(info.type));
  volume.read(info.whole(), voxels);

  ReferenceResult result{Image(frame.image.width, frame.image.height), 0};
  std::atomic<std::uint64_t> samples{0};
  const OwnedBox domain = domain_box(info);
  const bool nearest = frame.render.interpolation == Interpolation::Nearest;
  const double tau = frame.render.tau;
  const bool shade = frame.shading.enabled;
  const shading::Headlight<double> light{frame.shading.ambient, frame.shading.diffuse, frame.shading.specular,
                                         frame.shading.shininess};
  std::optional<PreintegrationTable> table;
  if (frame.render.preintegrated)
    table.emplace(frame.transfer_function, frame.opacity_exponent, frame.render.preintegration_table);

  dispatch_voxel_type(info.type, [&](auto tag) {
    using T = decltype(tag);
    const ReferenceSampler<T> sampler{VoxelView<T>(voxels.data(), info.whole()), info.dims, frame.window.lo,
                                      frame.window.hi};
    auto value_at = [&](const GridRay& ray, std::int64_t k) {
      double g[3];
      for (int a = 0; a < 3; ++a) g[a] = grid_position(ray, k, frame.dt, a);
      return nearest ? sampler.nearest(g) : sampler.trilinear(g);
    };
    auto render_rows = [&](int y0, int step) {
      std::uint64_t local_samples = 0;
      for (int y = y0; y < frame.image.height; y += step) {
        for (int x = 0; x < frame.image.width; ++x) {
          const Ray world = frame.rays.ray(x, y);
          const double dir[3] = {world.direction.x, world.direction.y, world.direction.z};
          const GridRay ray = frame.grid_ray(x, y);  // contract §12: with the pixel's jitter
          const auto range = sampling::sample_range(ray.o, ray.d, domain.lo, domain.hi, frame.dt, ray.j);
          double C[3] = {0, 0, 0}, A = 0;
          // contract §11: the value at p_{k-1} when it is in D (NaN: it has a NaN corner).
          double previous = std::numeric_limits<double>::quiet_NaN();
          if (table && range.first > 1 && owns_sample(ray, range.first - 1, frame.dt, domain))
            previous = value_at(ray, range.first - 1);
          for (std::int64_t k = range.first; k <= range.last; ++k) {
            if (!owns_sample(ray, k, frame.dt, domain)) {  // contract §4: p_k in D
              previous = std::numeric_limits<double>::quiet_NaN();
              continue;
            }
            double g[3];
            for (int a = 0; a < 3; ++a) g[a] = grid_position(ray, k, frame.dt, a);
            ++local_samples;
            const double f = nearest ? sampler.nearest(g) : sampler.trilinear(g);
            const double f_front = previous;
            previous = f;
            if (std::isnan(f)) continue;  // contract §1: fully transparent
            const double s = sampling::normalise(f, frame.window.lo, frame.window.hi);
            double cosine = -1;  // contract §10: < 0 leaves the sample unshaded
            if (shade) {
              double grad[3];
              sampler.gradient(g, nearest, info.spacing, grad);
              cosine = shading::headlight_cosine(grad, dir);
            }
            double c[3], alpha;  // premultiplied colour and opacity of the sample
            if (table) {
              const double s_front =
                  std::isnan(f_front) ? s : sampling::normalise(f_front, frame.window.lo, frame.window.hi);
              const auto e = table->lookup(s_front, s);
              alpha = e[3];
              for (int ch = 0; ch < 3; ++ch) c[ch] = cosine < 0 ? e[ch] : light.premultiplied(e[ch], alpha, cosine);
            } else {
              const auto tf = frame.transfer_function.evaluate<double>(s);
              alpha = sampling::corrected_alpha(tf[3], frame.opacity_exponent);
              for (int ch = 0; ch < 3; ++ch) c[ch] = alpha * (cosine < 0 ? tf[ch] : light.straight(tf[ch], cosine));
            }
            const double t = 1 - A;
            for (int ch = 0; ch < 3; ++ch) C[ch] += t * c[ch];
            A += t * alpha;
            if (tau < 1 && A >= tau) break;  // contract §4 early ray termination
          }
          float* p = result.image.pixel(x, y);
          p[0] = float(C[0]), p[1] = float(C[1]), p[2] = float(C[2]), p[3] = float(A);
        }
      }
      samples += local_samples;
    };
    const int threads = std::max(1u, std::thread::hardware_concurrency());
    std::vector<std::jthread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(render_rows, t, threads);
  });
  result.samples = samples.load();
  return result;
}

}  // namespace bc
