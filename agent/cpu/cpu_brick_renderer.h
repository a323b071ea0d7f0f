#pragma once
// The native CPU brick caster: float marching between the exact ends of each ray's owned
// samples (host/render/grid_ray.h), 4 adjacent rays at a time across SSE2 lanes, or 8 across
// AVX2 lanes where the CPU has them (agent/cpu/march_avx2.h), rows spread over a oneTBB task arena.
#include <memory>
#include <optional>
#include <vector>

#include <tbb/task_arena.h>

#include "host/render/brick_renderer.h"
#include "host/render/grid_ray.h"
#include "host/render/preintegration_table.h"

namespace bc {

struct CpuFloatTf;
class OpacityTable;

// Which SIMD path the trilinear march takes. Auto: AVX2 where the CPU runs it, unless the
// environment sets BRICKCAST_CPU_SIMD=sse2; Sse2: the 4-wide path everywhere. Both take the
// same samples; their images agree within rounding (AVX2 fuses multiply-adds in the lerps).
enum class CpuSimd { Auto, Sse2 };

class CpuBrickRenderer final : public BrickRenderer {
 public:
  // threads = 0: every hardware thread.
  explicit CpuBrickRenderer(int threads = 0, CpuSimd simd = CpuSimd::Auto);
  ~CpuBrickRenderer() override;

  void begin_frame(const FrameSetup& frame, const BrickGrid& grid) override;
  void restrict_rows(int y0, int rows) override;
  BrickResult render(const BrickData& brick, const BrickJob& job) override;
  std::string name() const override { return "cpu"; }
  std::string device() const override;
  // Whether the trilinear march runs 8-wide on AVX2 (else 4-wide on SSE2).
  bool avx2() const { return avx2_; }

 private:
  int threads_;
  bool avx2_;
  std::unique_ptr<tbb::task_arena> arena_;
  std::optional<FrameSetup> frame_;
  std::optional<BrickGrid> grid_;
  std::shared_ptr<const CpuFloatTf> tf_;
  std::vector<float> table_;                           // contract §11 entries as floats, when the frame pre-integrates
  PreintegrationInputs table_inputs_;                  // what table_ was built from
  std::shared_ptr<const OpacityTable> opacity_table_;  // contract §2 per frame, for exponents other than 1 and 1/2
  std::vector<float>
      gradients_;  // contract §10 the current brick's grid-point gradients (kept: no reallocation per brick)
  // The frame's rays in grid units, one per pixel of rows [rays_y0_, rays_y0_ + rays_rows_);
  // empty beyond kMaxCachedRays pixels (a striped frame caches its stripe's rows only). A ray is
  // built the first time a brick's rect needs it: an agent pays for the pixels of its own
  // bricks, not for the whole image (issue #12).
  static constexpr std::int64_t kMaxCachedRays = std::int64_t(4096) * 4096;
  void prepare_rays();
  void ensure_rays(const TileRect& rect);
  std::vector<GridRay> rays_;
  std::vector<std::uint8_t> ray_built_;  // per cached pixel: rays_ holds this frame's ray
  int rays_y0_ = 0, rays_rows_ = 0;
  bool rays_pending_ = false;
};

}  // namespace bc
