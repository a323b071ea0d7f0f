#version 460
// Composites one tile under the accumulated image (SPEC §5): C = C + (1 - A) C_tile,
// A = A + (1 - A) A_tile, as host/composite/cpu_compositor.cpp, with the tile decoded exactly
// as Tile::pixel decodes it.
#extension GL_GOOGLE_include_directive : require
#include "tile_encoding.glsl"

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

// Premultiplied rgba, row-major, row 0 at the top (bc::Image).
layout(std430, set = 0, binding = 0) buffer Accumulated { vec4 image[]; };
layout(std430, set = 0, binding = 1) readonly buffer TileIn { uint tile_words[]; };

layout(push_constant) uniform Job {
  ivec4 rect;  // tile: x, y, width, height
  int image_width;
  int format;  // kTileRGBA32F | kTileRGBA16F | kTileRGBA8
} job;

vec4 tile_pixel(int i) {
  if (job.format == kTileRGBA32F)
    return vec4(uintBitsToFloat(tile_words[4 * i]), uintBitsToFloat(tile_words[4 * i + 1]),
                uintBitsToFloat(tile_words[4 * i + 2]), uintBitsToFloat(tile_words[4 * i + 3]));
  if (job.format == kTileRGBA16F) {
    const uint rg = tile_words[2 * i], ba = tile_words[2 * i + 1];
    return vec4(bc_half_to_float(rg & 0xffffu), bc_half_to_float(rg >> 16), bc_half_to_float(ba & 0xffffu),
                bc_half_to_float(ba >> 16));
  }
  const uint w = tile_words[i];
  return vec4(bc_unorm8_to_float(w & 0xffu), bc_unorm8_to_float((w >> 8) & 0xffu),
              bc_unorm8_to_float((w >> 16) & 0xffu), bc_unorm8_to_float(w >> 24));
}

void main() {
  const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (p.x >= job.rect.z || p.y >= job.rect.w) return;
  const vec4 src = tile_pixel(p.y * job.rect.z + p.x);
  const int dst = (job.rect.y + p.y) * job.image_width + job.rect.x + p.x;
  const vec4 acc = image[dst];
  precise float t = 1.0 - acc.a;
  precise vec4 result = acc + t * src;
  image[dst] = result;
}
