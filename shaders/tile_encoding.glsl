// The three tile pixel encodings of host/render/tile.cpp (contract §5), bit for bit: rgba32f,
// rgba16f as glm::packHalf1x16 / unpackHalf1x16 (round half up, not GLSL's packHalf2x16, whose
// rounding is the driver's) and rgba8 as lround(clamp(v, 0, 1) * 255) and b / 255.
#include "shader_interface.h"  // kTileRGBA32F, kTileRGBA16F, kTileRGBA8

// 32-bit words per pixel, per format.
int bc_tile_words_per_pixel(int format) { return format == kTileRGBA32F ? 4 : format == kTileRGBA16F ? 2 : 1; }

// glm::detail::toFloat16.
uint bc_float_to_half(float f) {
  const int i = floatBitsToInt(f);
  const int s = (i >> 16) & 0x00008000;
  int e = ((i >> 23) & 0x000000ff) - (127 - 15);
  int m = i & 0x007fffff;
  if (e <= 0) {
    if (e < -10) return uint(s);
    m = (m | 0x00800000) >> (1 - e);
    if ((m & 0x00001000) != 0) m += 0x00002000;
    return uint(s | (m >> 13));
  }
  if (e == 0xff - (127 - 15)) {
    if (m == 0) return uint(s | 0x7c00);
    m >>= 13;
    return uint(s | 0x7c00 | m | (m == 0 ? 1 : 0));
  }
  if ((m & 0x00001000) != 0) {
    m += 0x00002000;
    if ((m & 0x00800000) != 0) {
      m = 0;
      e += 1;
    }
  }
  if (e > 30) return uint(s | 0x7c00);
  return uint(s | (e << 10) | (m >> 13));
}

// glm::detail::toFloat32 (exact: every half is a float; denormals are renormalised, not flushed).
float bc_half_to_float(uint h) {
  const uint s = (h >> 15) & 1u;
  int e = int((h >> 10) & 0x1fu);
  uint m = h & 0x3ffu;
  if (e == 0) {
    if (m == 0u) return uintBitsToFloat(s << 31);
    while ((m & 0x400u) == 0u) {
      m <<= 1;
      e -= 1;
    }
    e += 1;
    m &= ~0x400u;
  } else if (e == 31) {
    return uintBitsToFloat((s << 31) | 0x7f800000u | (m << 13));
  }
  return uintBitsToFloat((s << 31) | (uint(e + (127 - 15)) << 23) | (m << 13));
}

// std::lround(clamp(v, 0, 1) * 255): round half away from zero, written so that x + 0.5 cannot
// round up in float.
uint bc_float_to_unorm8(float v) {
  precise float x = clamp(v, 0.0, 1.0) * 255.0;
  precise float r = floor(x);
  precise float frac = x - r;
  return uint(r) + (frac >= 0.5 ? 1u : 0u);
}

float bc_unorm8_to_float(uint b) {
  precise float f = float(b) / 255.0;
  return f;
}

// What a tile of `format` hands the compositor for a pixel's rgba: its encoding, decoded as
// Tile::pixel decodes it (rgba32f: the same bits).
vec4 bc_tile_round_trip(vec4 rgba, int format) {
  if (format == kTileRGBA32F) return rgba;
  if (format == kTileRGBA16F)
    return vec4(bc_half_to_float(bc_float_to_half(rgba.r)), bc_half_to_float(bc_float_to_half(rgba.g)),
                bc_half_to_float(bc_float_to_half(rgba.b)), bc_half_to_float(bc_float_to_half(rgba.a)));
  return vec4(bc_unorm8_to_float(bc_float_to_unorm8(rgba.r)), bc_unorm8_to_float(bc_float_to_unorm8(rgba.g)),
              bc_unorm8_to_float(bc_float_to_unorm8(rgba.b)), bc_unorm8_to_float(bc_float_to_unorm8(rgba.a)));
}

// contract §5: a tile pixel under the accumulated one, C = C + (1 - A) C_tile, A = A + (1 - A)
// A_tile, as host/composite/cpu_compositor.cpp.
vec4 bc_composite_under(vec4 acc, vec4 src) {
  precise float t = 1.0 - acc.a;
  precise vec4 result = acc + t * src;
  return result;
}
