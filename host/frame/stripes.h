#pragma once
// Images larger than the memory budget are rendered in horizontal stripes: each stripe is a frame
// restricted to its rows (every brick's footprint clipped to them, bricks composited in the
// same obstacle-flag order, contract §6), accumulated in a stripe-sized image and handed on before
// the next stripe starts. A pixel's value depends only on its own ray and the alpha in front of
// it, so a striped image equals the whole one exactly.
#include <cstdint>
#include <vector>

#include "host/render/tile.h"

namespace bc {

struct Stripe {
  int y0 = 0;  // first image row
  int rows = 0;
  bool operator==(const Stripe&) const = default;
};

// Bytes per pixel of a stripe being rendered: the accumulated RGBA32F (16), one tile as the
// renderer builds it in float (16) and encoded (at most 16), the alpha passed in front (4), and
// the CPU caster's cached ray (48, for the stripe's rows: BrickRenderer::restrict_rows).
inline constexpr std::uint64_t kStripeBytesPerPixel = 100;

// The default budget for the stripe being rendered (--image-budget): frames up to 1024² fit in
// one stripe, 2048² takes 4, 4096² 13 and 8192² 51. Stripes this small are also faster than
// whole large images: their ~20 MB buffers are reused by malloc, where buffers above its 32 MiB
// mmap threshold come fresh from the kernel each time, page faults and all (4096², cpu: 0.06 s
// a frame in 13 stripes against 0.95 s whole).
inline constexpr std::uint64_t kDefaultImageBudgetBytes = std::uint64_t(128) << 20;

// Stripes of as many rows as fit `budget_bytes` at kStripeBytesPerPixel (at least one row), top
// to bottom; a single stripe when the whole image fits.
std::vector<Stripe> plan_stripes(int width, int height, std::uint64_t budget_bytes);

// The part of `rect` (image pixels) inside the stripe's rows, in image pixels; empty if none.
TileRect clip_to_stripe(const TileRect& rect, const Stripe& stripe);

// `rect` (image pixels, inside the stripe) in the stripe's own pixels: image row y0 is row 0.
TileRect in_stripe(TileRect rect, const Stripe& stripe);

}  // namespace bc
