#include "host/render/domain_samples.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

#include "host/render/grid_ray.h"

namespace bc {

std::int64_t samples_in_domain(const FrameSetup& frame) {
  const OwnedBox domain = domain_box(frame.volume);
  const int height = frame.image.height, width = frame.image.width;
  std::atomic<std::int64_t> total{0};
  std::atomic<int> next_row{0};
  // The exact run of each pixel's ray through D (the same ends every renderer finds); rows are
  // handed out one at a time so an image of any size stays spread over the cores.
  auto count_rows = [&] {
    std::int64_t sum = 0;
    for (int y = next_row++; y < height; y = next_row++)
      for (int x = 0; x < width; ++x) {
        const sampling::SampleRange run = owned_samples(frame.grid_ray(x, y), domain, frame.dt);
        if (run.last >= run.first) sum += run.last - run.first + 1;
      }
    total += sum;
  };
  const unsigned threads = std::clamp(std::thread::hardware_concurrency(), 1u, 64u);
  {
    std::vector<std::jthread> pool;
    for (unsigned t = 1; t < threads; ++t) pool.emplace_back(count_rows);
    count_rows();
  }
  return total;
}

}  // namespace bc
