#include "agent/reference/reference_renderer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>
#include <vector>

#include "host/render/grid_ray.h"
#include "host/render/sampling.h"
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

  // SPEC §1: trilinear over the cell c = min(floor(g), dims - 2); NaN if a corner is NaN.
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
    for (int a = 0; a < 3; ++a)
      n[a] = std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor(g[a] + 0.5)), 0, dims[a] - 1);
    return value(n[0], n[1], n[2]);
  }
};

}  // namespace

ReferenceResult render_reference(const FrameSetup& frame, const VolumeSource& volume) {
  const VolumeInfo& info = volume.info();
  std::vector<std::byte> voxels(static_cast<std::size_t>(info.point_count()) * voxel_size(info.type));
  volume.read(info.whole(), voxels);

  ReferenceResult result{Image(frame.image.width, frame.image.height), 0};
  std::atomic<std::uint64_t> samples{0};
  const OwnedBox domain = domain_box(info);
  const bool nearest = frame.render.interpolation == Interpolation::Nearest;
  const double tau = frame.render.tau;

  dispatch_voxel_type(info.type, [&](auto tag) {
    using T = decltype(tag);
    const ReferenceSampler<T> sampler{VoxelView<T>(voxels.data(), info.whole()), info.dims, frame.window.lo,
                                      frame.window.hi};
    auto render_rows = [&](int y0, int step) {
      std::uint64_t local_samples = 0;
      for (int y = y0; y < frame.image.height; y += step) {
        for (int x = 0; x < frame.image.width; ++x) {
          const GridRay ray = to_grid(frame.rays.ray(x, y), info);
          const auto range = sampling::sample_range(ray.o, ray.d, domain.lo, domain.hi, frame.dt);
          double C[3] = {0, 0, 0}, A = 0;
          for (std::int64_t k = range.first; k <= range.last; ++k) {
            if (!owns_sample(ray, k, frame.dt, domain)) continue;  // SPEC §4: p_k in D
            double g[3];
            for (int a = 0; a < 3; ++a) g[a] = grid_position(ray, k, frame.dt, a);
            ++local_samples;
            const double f = nearest ? sampler.nearest(g) : sampler.trilinear(g);
            if (std::isnan(f)) continue;  // SPEC §1: fully transparent
            const double s = sampling::normalise(f, frame.window.lo, frame.window.hi);
            const auto tf = frame.transfer_function.evaluate<double>(s);
            const double alpha = sampling::corrected_alpha(tf[3], frame.opacity_exponent);
            const double t = 1 - A;
            for (int c = 0; c < 3; ++c) C[c] += t * alpha * tf[c];
            A += t * alpha;
            if (tau < 1 && A >= tau) break;  // SPEC §4 early ray termination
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
