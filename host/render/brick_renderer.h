#pragma once
// What an agent's renderer does: one brick in, one tile out (contract §4–5). Implementations: the
// CPU caster (agent/cpu) and the Vulkan compute caster (agent/vulkan). Both take the same
// samples as the reference renderer; only float rounding differs.
#include <cstdint>
#include <span>
#include <string>

#include "host/render/frame_setup.h"
#include "host/render/tile.h"
#include "host/volume/brick_data.h"
#include "host/volume/brick_grid.h"

namespace bc {

struct BrickJob {
  Index3 brick{0, 0, 0};
  TileRect rect;  // tile_footprint() of the brick
  // Accumulated alpha over rect (row-major) of everything in front of the brick, when the
  // caller knows it (the brick is combinable); empty means 0. Rays start from it, so early
  // termination inside the brick is exact (contract §4).
  std::span<const float> alpha_in;
};

struct BrickResult {
  Tile tile;
  std::uint64_t samples = 0;  // taken
  // contract §7.3: transparent samples skipped in empty macrocells; with `samples`, those the
  // brick takes without skipping.
  std::uint64_t samples_skipped = 0;
};

class BrickRenderer {
 public:
  virtual ~BrickRenderer() = default;
  // Fixes the frame (camera, transfer function, settings) for the following render() calls.
  virtual void begin_frame(const FrameSetup& frame, const BrickGrid& grid) = 0;
  // Called after begin_frame when the frame's renders touch only image rows [y0, y0 + rows) (a
  // striped frame, host/frame/stripes.h): per-frame caches may then cover those rows only.
  virtual void restrict_rows(int /*y0*/, int /*rows*/) {}
  virtual BrickResult render(const BrickData& brick, const BrickJob& job) = 0;
  virtual std::string name() const = 0;    // "cpu" | "vulkan"
  virtual std::string device() const = 0;  // e.g. "cpu (2 threads)", "llvmpipe (LLVM 15.0.6, 256 bits)"
};

}  // namespace bc
