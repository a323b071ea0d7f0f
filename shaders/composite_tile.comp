#version 460
// Composites one tile under the accumulated image (contract §5): C = C + (1 - A) C_tile,
// A = A + (1 - A) A_tile, as host/composite/cpu_compositor.cpp, with the tile decoded exactly
// as Tile::pixel decodes it.
#extension GL_GOOGLE_include_directive : require
#include "shader_interface.h"
#include "tile_encoding.glsl"

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

// Premultiplied rgba, row-major, row 0 at the top (bc::Image).
layout(std430, set = 0, binding = kCompositeBindingImage) buffer Accumulated { vec4 image[]; };
// The tile, read a whole pixel per load: lavapipe runs each load statement as its own loop over
// the lanes, so one uvec4 load costs a quarter of four word loads.
layout(std430, set = 0, binding = kCompositeBindingTile) readonly buffer TileIn32 { uvec4 tile_words4[]; };
layout(std430, set = 0, binding = kCompositeBindingTile) readonly buffer TileIn16 { uvec2 tile_words2[]; };
layout(std430, set = 0, binding = kCompositeBindingTile) readonly buffer TileIn8 { uint tile_words[]; };

// shader_interface.h's CompositeJob.
layout(push_constant) uniform Job { BC_COMPOSITE_JOB_MEMBERS } job;

// The tile's format, a constant (one pipeline each): lavapipe runs both sides of a branch, so
// a run-time format would decode every pixel three ways.
layout(constant_id = kCompositeSpecFormat) const int kFormat = 0;  // kTileRGBA32F | kTileRGBA16F | kTileRGBA8

vec4 tile_pixel(int i) {
  if (kFormat == kTileRGBA32F) return uintBitsToFloat(tile_words4[i]);
  if (kFormat == kTileRGBA16F) {
    const uvec2 w = tile_words2[i];
    const uint rg = w.x, ba = w.y;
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
  image[dst] = bc_composite_under(image[dst], src);
}
