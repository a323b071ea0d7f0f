#version 460
// One dispatch renders one brick's tile (contract §4–5): a port of agent/cpu/cpu_brick_renderer.cpp
// that takes exactly its samples. Per pixel: the ray of RayGenerator::ray in double, the exact
// run [first, last] of samples the brick owns (grid_ray.h, in double), then float marching
// between them, front to back, from the alpha accumulated in front of the brick.
#extension GL_GOOGLE_include_directive : require
#include "shader_interface.h"
#include "sampling.glsl"
#include "tile_encoding.glsl"

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

// Specialisation constants, one pipeline per combination (cached by the host).
layout(constant_id = kSpecVoxelType) const int kVoxelType = 0;          // kVoxelUInt8 .. kVoxelFloat32
layout(constant_id = kSpecInterpolation) const int kInterpolation = 0;  // kTrilinear | kTrilinearHardware | kNearest
layout(constant_id = kSpecTerminate) const bool kTerminate = false;     // tau < 1 (contract §4)
layout(constant_id = kSpecTileFormat) const int kTileFormat = 0;        // kTileRGBA32F | kTileRGBA16F | kTileRGBA8
layout(constant_id = kSpecBalance) const bool kBalance = true;          // interleave workgroups (see main)
layout(constant_id = kSpecTfCount) const int kTfCount = 0;              // transfer-function points, <= kTfCapacity
// Opacity correction (contract §2) by exponent dt / d_ref: kAlphaExponentOne | Half | Any.
// A constant, not a branch: lavapipe runs both sides of every divergent-looking branch.
layout(constant_id = kSpecAlphaMode) const int kAlphaMode = kAlphaExponentAny;

// Fixed for the frame (bc::FrameSetup): shader_interface.h's BrickFrame.
layout(std140, set = 0, binding = kBrickBindingFrame) uniform Frame { BC_BRICK_FRAME_MEMBERS } frame;

// The alpha in front of the brick: an uploaded alpha_in over the tile, or the compositor's
// accumulated rgba image itself (the whole-frame path); job.alpha_at says where to read.
layout(std430, set = 0, binding = kBrickBindingAlphaIn) readonly buffer AlphaIn { float alpha_in[]; };
// kComposite: that accumulated image, premultiplied rgba; pixel (x, y) of the tile is at the
// index of its alpha (job.alpha_at) / 4.
layout(std430, set = 0, binding = kBrickBindingAlphaIn) buffer Accumulated { vec4 accumulated[]; };
// The tile, as whole-pixel words: llvmpipe stores each store statement in its own loop over the
// lanes, so a pixel is one vector store, not four word stores.
layout(std430, set = 0, binding = kBrickBindingTileOut) writeonly buffer TileOut32 { uvec4 tile_words4[]; };
layout(std430, set = 0, binding = kBrickBindingTileOut) writeonly buffer TileOut16 { uvec2 tile_words2[]; };
layout(std430, set = 0, binding = kBrickBindingTileOut) writeonly buffer TileOut8 { uint tile_words[]; };
// Samples per pixel of the tile, taken and (contract §7.3) skipped, summed by the host: one
// atomic per lane (llvmpipe runs them lane by lane, on a line both threads write) cost more than
// the rest of a short ray.
layout(std430, set = 0, binding = kBrickBindingCounts) writeonly buffer Counts { uvec2 pixel_samples[]; };
// contract §7.3: the brick's empty macrocells, one bit each (shader_interface.h's BrickJob.macro),
// as host/render/macrocells.h's empty_macrocells decided them for this frame.
layout(std430, set = 0, binding = kBrickBindingMacrocells) readonly buffer Macrocells { uint macro_empty[]; };
// The transfer function as the CPU caster's segments (CpuFloatTf): segment m holds where
// exactly m points lie at or below s, with its value at s0 and its slope; tf_s[m] = (s0, the
// s of the point that opens segment m, -, -). Constant segments below the first point and
// from the last one on (slope 0).
layout(std140, set = 0, binding = kBrickBindingTf) uniform Tf {
  vec4 tf_value[kTfCapacity + 1];
  vec4 tf_slope[kTfCapacity + 1];
  vec4 tf_s[kTfCapacity + 1];
};
// The brick's grid points in the volume's own type, local index (0,0,0) = points_lo. For
// exact fetches each texel holds the 8 corners of the cell at its index, corner order as the
// CPU caster's v[0..7] (x fastest, then y, then z; corners past the box repeat its edge):
// uint8 as RGBA16_UINT (two corners a channel), uint16 / int16 as RGBA32_UINT (int16 as its
// bits), float32 as two RGBA32_UINT texels of its bits at x = 2i (z plane) and 2i + 1 (z + 1
// plane). One load per sample instead of eight, and storage-image loads, not texel fetches:
// lavapipe makes each fetch a function call with the sampler's full setup; its image load is
// inline (~3% of the frame on ml256). One 64- or 128-bit load beats two 32-bit ones.
// trilinear-hw: the plain voxels as UNORM / SNORM / SFLOAT, filtered.
layout(set = 0, binding = kBrickBindingFilteredVoxels) uniform sampler3D float_voxels;
layout(set = 0, binding = kBrickBindingCells16, rgba16ui) uniform readonly restrict uimage3D cells16;
layout(set = 0, binding = kBrickBindingCells32, rgba32ui) uniform readonly restrict uimage3D cells32;
// contract §10 shading: the gradient (x, y, z, -) of each grid point of the brick's cells, at the
// local index of the point (gradient_texels.h), built on the host in the CPU caster's float.
layout(set = 0, binding = kBrickBindingGradients, rgba32f) uniform readonly restrict image3D gradients;
// contract §11 pre-integration: the frame's table as float, entry (i, j) at texel (j, i, 0)
// (PreintegrationTable::float_entries, one row of the image per front index).
layout(set = 0, binding = kBrickBindingTable, rgba32f) uniform readonly restrict image3D table;

// shader_interface.h's BrickJob.
layout(push_constant) uniform Job { BC_BRICK_JOB_MEMBERS } job;

float low_half(uint u) { return kVoxelType == kVoxelInt16 ? float(int(u << 16) >> 16) : float(u & 0xffffu); }
float high_half(uint u) { return kVoxelType == kVoxelInt16 ? float(int(u) >> 16) : float(u >> 16); }

// A cell's texels as loaded (cell_texels.h): .a the texel at the cell's index (uint8: its
// rgba16 channels), .b float32's second texel (the z + 1 plane). Loaded one sample ahead of its
// use (see march), so the load is its own step.
struct CellTexel {
  uvec4 a;
  uvec4 b;
};
CellTexel load_cell(ivec3 l) {
  CellTexel t;
  if (kVoxelType == kVoxelFloat32) {
    t.a = imageLoad(cells32, ivec3(2 * l.x, l.yz));
    t.b = imageLoad(cells32, ivec3(2 * l.x + 1, l.yz));
  } else {
    t.a = kVoxelType == kVoxelUInt8 ? imageLoad(cells16, l) : imageLoad(cells32, l);
    t.b = uvec4(0u);
  }
  return t;
}

// The 8 corners of a loaded cell, in the volume's values.
void cell_corners(CellTexel c, out float v[8]) {
  const uvec4 t = c.a;
  if (kVoxelType == kVoxelFloat32) {
    const vec4 lo = uintBitsToFloat(t), hi = uintBitsToFloat(c.b);
    v = float[8](lo.x, lo.y, lo.z, lo.w, hi.x, hi.y, hi.z, hi.w);
    return;
  }
  if (kVoxelType == kVoxelUInt8) {
    v = float[8](float(t.x & 0xffu), float(t.x >> 8), float(t.y & 0xffu), float(t.y >> 8), float(t.z & 0xffu),
                 float(t.z >> 8), float(t.w & 0xffu), float(t.w >> 8));
    return;
  }
  v = float[8](low_half(t.x), high_half(t.x), low_half(t.y), high_half(t.y), low_half(t.z), high_half(t.z),
               low_half(t.w), high_half(t.w));
}

// The voxel at local index l: corner 0 of its cell texel.
float voxel(ivec3 l) {
  if (kVoxelType == kVoxelFloat32) return uintBitsToFloat(imageLoad(cells32, ivec3(2 * l.x, l.yz)).x);
  if (kVoxelType == kVoxelUInt8) return float(imageLoad(cells16, l).x & 0xffu);
  return low_half(imageLoad(cells32, l).x);
}

// TransferFunction::evaluate in float, as the CPU caster's CpuFloatTf: the segment of the
// last point with s_i <= x (s ascending: right-continuous where points repeat an s), by
// selects, not a search: no divergence. Up to kTfUnrolled points the segments are
// specialisation constants (shader_interface.h's kSpecTfFirst + kSpecTfStride m + k) and the
// steps are written out, so a sample reads no memory for its colour:
// reading the uniform block inside the sample loop, by a loop or at literal offsets, cost
// lavapipe more than the whole rest of a sample, and copying it into registers once per ray
// still ~10% of the frame more than constants (measured on ml256). Each transfer function is a
// pipeline of its own (ComputeProgram keeps a few).
#define BC_TF_SEGMENT(m)                                                                            \
  layout(constant_id = kSpecTfFirst + 0 + kSpecTfStride * m) const float kTfR##m = 0.0;             \
  layout(constant_id = kSpecTfFirst + 1 + kSpecTfStride * m) const float kTfG##m = 0.0;             \
  layout(constant_id = kSpecTfFirst + 2 + kSpecTfStride * m) const float kTfB##m = 0.0;             \
  layout(constant_id = kSpecTfFirst + 3 + kSpecTfStride * m) const float kTfA##m = 0.0;             \
  layout(constant_id = kSpecTfFirst + 4 + kSpecTfStride * m) const float kTfSlopeR##m = 0.0;        \
  layout(constant_id = kSpecTfFirst + 5 + kSpecTfStride * m) const float kTfSlopeG##m = 0.0;        \
  layout(constant_id = kSpecTfFirst + 6 + kSpecTfStride * m) const float kTfSlopeB##m = 0.0;        \
  layout(constant_id = kSpecTfFirst + 7 + kSpecTfStride * m) const float kTfSlopeA##m = 0.0;        \
  layout(constant_id = kSpecTfFirst + 8 + kSpecTfStride * m) const float kTfS0##m = 0.0;            \
  layout(constant_id = kSpecTfFirst + 9 + kSpecTfStride * m) const float kTfOpen##m = 0.0;
BC_TF_SEGMENT(0) BC_TF_SEGMENT(1) BC_TF_SEGMENT(2) BC_TF_SEGMENT(3) BC_TF_SEGMENT(4) BC_TF_SEGMENT(5)
BC_TF_SEGMENT(6) BC_TF_SEGMENT(7) BC_TF_SEGMENT(8) BC_TF_SEGMENT(9) BC_TF_SEGMENT(10) BC_TF_SEGMENT(11)
BC_TF_SEGMENT(12) BC_TF_SEGMENT(13) BC_TF_SEGMENT(14) BC_TF_SEGMENT(15) BC_TF_SEGMENT(16)
// Orthographic projection: a constant, as lavapipe would run the perspective ray's double
// square root and division for every ray otherwise. After the segments' ids.
layout(constant_id = kSpecOrthographic) const bool kOrthographic = false;
// contract §10 gradient shading and §11 pre-integration; false: the shader is the unshaded one.
layout(constant_id = kSpecShade) const bool kShade = false;
layout(constant_id = kSpecPreint) const bool kPreint = false;
// contract §7.3: rays skip the empty macrocells of bricks that have one (trilinear only); false:
// the shader is the one without skipping. kRunCapacity: the most kept runs of a ray.
layout(constant_id = kSpecMacrocells) const bool kMacrocells = false;
layout(constant_id = kSpecRunCapacity) const int kRunCapacity = 16;
// The whole-frame path: composite into the accumulated image here (one dispatch a brick, not
// two, and no tile written and read back: ~5 % of the ml256 frame), exactly as the composite
// shader would the tile.
layout(constant_id = kSpecComposite) const bool kComposite = false;

// Step into segment m: its opening point lies at or below x.
#define BC_TF_STEP(m)                                                                           \
  if (m <= kTfCount) {                                                                          \
    const bool at = kTfOpen##m <= x;                                                            \
    value = at ? vec4(kTfR##m, kTfG##m, kTfB##m, kTfA##m) : value;                              \
    slope = at ? vec4(kTfSlopeR##m, kTfSlopeG##m, kTfSlopeB##m, kTfSlopeA##m) : slope;          \
    s0 = at ? kTfS0##m : s0;                                                                    \
  }
// The same from the uniform block, for larger transfer functions (slower, but any size).
#define BC_TF_STEP_UBO(i)                                                      \
  {                                                                            \
    const bool at = tf_s[i + 1].y <= x;                                        \
    value = at ? tf_value[i + 1] : value;                                      \
    slope = at ? tf_slope[i + 1] : slope;                                      \
    s0 = at ? tf_s[i + 1].x : s0;                                              \
  }
vec4 transfer(float x) {
  vec4 value, slope;
  float s0;
  if (kTfCount <= kTfUnrolled) {
    value = vec4(kTfR0, kTfG0, kTfB0, kTfA0), slope = vec4(kTfSlopeR0, kTfSlopeG0, kTfSlopeB0, kTfSlopeA0);
    s0 = kTfS00;
    BC_TF_STEP(1) BC_TF_STEP(2) BC_TF_STEP(3) BC_TF_STEP(4) BC_TF_STEP(5) BC_TF_STEP(6) BC_TF_STEP(7) BC_TF_STEP(8)
    BC_TF_STEP(9) BC_TF_STEP(10) BC_TF_STEP(11) BC_TF_STEP(12) BC_TF_STEP(13) BC_TF_STEP(14) BC_TF_STEP(15)
    BC_TF_STEP(16)
  } else {
    value = tf_value[0], slope = tf_slope[0], s0 = tf_s[0].x;
    for (int i = 0; i < kTfCount; ++i) BC_TF_STEP_UBO(i)
  }
  precise float d = x - s0;
  precise vec4 v = value + d * slope;
  return v;
}

// FrameSetup::grid_ray: RayGenerator::ray then to_grid, in double with the host's operation
// order (contract §3), and the pixel's contract §12 jitter (0 when off).
void grid_ray(ivec2 p, out dvec3 o, out dvec3 d, out double jitter) {
  const double width = double(frame.image.x), height = double(frame.image.y);
  precise double aspect = width / height;
  precise double u = (2.0lf * (double(p.x) + 0.5lf) / width - 1.0lf) * aspect;
  precise double v = 1.0lf - 2.0lf * (double(p.y) + 0.5lf) / height;
  precise dvec3 origin, direction;
  if (!kOrthographic) {
    const double th = frame.params.x;
    precise dvec3 q = frame.forward.xyz + (u * th) * frame.right.xyz + (v * th) * frame.up.xyz;
    precise double len2 = q.x * q.x + q.y * q.y + q.z * q.z;  // glm::dot
    precise double inv = 1.0lf / sqrt(len2);                  // glm::inversesqrt
    origin = frame.eye.xyz;
    direction = q * inv;
  } else {
    precise double h = frame.params.y * 0.5lf;
    origin = frame.eye.xyz + (u * frame.right.xyz + v * frame.up.xyz) * h;
    direction = frame.forward.xyz;
  }
  precise dvec3 go = (origin - frame.volume_origin.xyz) / frame.spacing.xyz;
  precise dvec3 gd = direction / frame.spacing.xyz;
  o = go;
  d = gd;
  jitter = frame.table.y != 0 ? bc_jitter(uint(p.x), uint(p.y), uint(frame.image.x), uint(frame.table.z)) : 0.0lf;
}

bool owns_sample(dvec3 o, dvec3 d, double k, double jitter, double dt, dvec3 lo, dvec3 hi, ivec3 closed) {
  for (int a = 0; a < 3; ++a)
    if (!bc_owns(bc_grid_position(o[a], d[a], k, jitter, dt), lo[a], hi[a], closed[a] != 0)) return false;
  return true;
}

// contract §7.3: the macrocell of ray sample k (exact, in double on g_k): that of its cell
// clamp(floor(g), lo, hi - 1) on each axis, as host/render/macrocells.cpp's kept_runs (cells
// lie at or above 0 there, so truncation is floor).
ivec3 macrocell_of(dvec3 o, dvec3 d, double k, double jitter, double dt) {
  ivec3 c;
  for (int a = 0; a < 3; ++a) {
    const double g = bc_grid_position(o[a], d[a], k, jitter, dt);
    c[a] = (clamp(int(g), job.cell_lo[a], job.cell_hi[a] - 1) - job.cell_lo[a]) >> job.macro.w;
  }
  return c;
}

bool macrocell_is_empty(ivec3 c) {
  const int i = c.x + job.macro.x * (c.y + job.macro.y * c.z);
  return ((macro_empty[i >> 5] >> (i & 31)) & 1u) != 0u;
}

// contract §7.3: a ray's runs of owned samples [first, last] outside empty macrocells, as
// kept_runs (host/render/macrocells.h) finds them: the same runs, merged and capped the same way
// (past kRunCapacity the last run takes the rest of the ray). runs[r] = (samples taken up to
// the end of run r, shift): taken sample t of run r is the ray's sample first + t + shift.
// Returns how many (0: every sample skipped).
ivec2 g_runs[kRunCapacity];
int kept_runs(dvec3 o, dvec3 d, double jitter, double dt, double first, double last) {
  const int total = int(last - first) + 1;
  // Only to guess where the ray leaves a macrocell; the guess is then settled exactly.
  dvec3 inv_d;
  for (int a = 0; a < 3; ++a) inv_d[a] = d[a] != 0.0lf ? 1.0lf / d[a] : 0.0lf;
  const double inv_dt = 1.0lf / dt;
  const int m = job.macro.w;
  int runs = 0;
  int past = -1;  // the relative index just past the last run
  ivec3 c = macrocell_of(o, d, first, jitter, dt);
  double k = first;
  while (k <= last) {
    double t_exit = 1.0e308lf;
    for (int a = 0; a < 3; ++a) {
      if (d[a] > 0.0lf && c[a] < job.macro[a] - 1)
        t_exit = min(t_exit, (double(job.cell_lo[a] + ((c[a] + 1) << m)) - o[a]) * inv_d[a]);
      if (d[a] < 0.0lf && c[a] > 0) t_exit = min(t_exit, (double(job.cell_lo[a] + (c[a] << m)) - o[a]) * inv_d[a]);
    }
    double end = last;
    if (t_exit < 1.0e308lf) end = clamp(floor(t_exit * inv_dt - jitter), k, last);
    while (end > k && macrocell_of(o, d, end, jitter, dt) != c) end -= 1.0lf;
    ivec3 next = c;
    while (end < last) {
      next = macrocell_of(o, d, end + 1.0lf, jitter, dt);
      if (next != c) break;
      end += 1.0lf;
    }
    if (!macrocell_is_empty(c)) {
      const int begin = int(k - first), n = int(end - k) + 1;
      if (runs > 0 && past == begin) {
        g_runs[runs - 1].x += n;  // continues the run before
      } else if (runs < kRunCapacity) {
        const int before = runs > 0 ? g_runs[runs - 1].x : 0;
        g_runs[runs] = ivec2(before + n, begin - before);
        ++runs;
      } else {
        g_runs[runs - 1].x += total - past;  // out of room: the last run takes the rest
        return runs;
      }
      past = begin + n;
    }
    c = next;
    k = end + 1.0lf;
  }
  return runs;
}

// Where taken sample t lies, for t increasing from 0 (contract §7.3): run is the run holding t,
// the ray's relative sample index t + shift.
struct RunCursor {
  int run, end, shift, count;
};
int sample_at(int t, inout RunCursor r) {
  if (t == r.end && r.run + 1 < r.count) {
    r.run += 1;
    r.end = g_runs[r.run].x;
    r.shift = g_runs[r.run].y;
  }
  return t + r.shift;
}

// The trilinear sample loop as a pipeline (march): sample j's step composites j, looks up the
// colour of j + 1, interpolates the scalar of j + 2 and loads the texel of j + 2 + kAhead.
// Lavapipe's sample step is ~300 instructions, about the core's reorder window, so one
// sample's chain (load, interpolate, divide, look up, square root, composite) ran nearly
// serially, stalling on every cache miss (a brick's texels, 2.2 MB at 64 cells, do not stay in
// L2); as stages of different samples, the chains overlap. Measured on ml256: loads ahead only
// 210 -> 164 ms/frame, the scalar too 158, the colour too 150, kAhead 1 (vs 2, 3) 146. The
// cell is clamped to the brick (float rounding may put g a hair outside it), so the loads past
// the last sample read texels of the brick too.
const int kAhead = 1;
struct CellRing {
  ivec3 c[kAhead];  // cells of the next kAhead samples, c[0] the next
  CellTexel t[kAhead];
  int i[kAhead];  // kMacrocells: their samples' index relative to the ray's first (see sample_at)
  RunCursor runs;
};

// One sample as the pipeline carries it: its normalised scalar, whether it is transparent
// (contract §1: a NaN corner), the headlight cosine (contract §10, < 0: unshaded) and the front
// scalar of its segment (contract §11).
struct Sample {
  float s;
  bool skip;
  float cosine;
  float front;
};

// contract §10: x = |n . d| for a gradient and the unit world direction d, as the CPU caster's
// lanes compute it (scaled by the largest component, times its reciprocal); -1 where the
// gradient is 0.
float headlight_cosine(vec3 grad, vec3 dir) {
  const float m = max(max(abs(grad.x), abs(grad.y)), abs(grad.z));
  precise float inv = 1.0 / max(m, 1e-30);
  precise vec3 q = grad * inv;
  precise float len = sqrt((q.x * q.x + q.y * q.y) + q.z * q.z);
  precise float dot_ = (q.x * dir.x + q.y * dir.y) + q.z * dir.z;
  precise float x = min(1.0, abs(dot_) / max(len, 1.0));
  return m > 0.0 ? x : -1.0;
}

vec4 lerp4(vec4 x, vec4 y, float t) {
  precise vec4 r = x + t * (y - x);
  return r;
}

// contract §10: the gradient at a sample, trilinear over its cell's corner gradients (local cell
// l, weights w), in the CPU caster's order: along x, then y, then z.
vec3 sample_gradient(ivec3 l, vec3 w) {
  const vec4 q000 = imageLoad(gradients, l), q100 = imageLoad(gradients, l + ivec3(1, 0, 0));
  const vec4 q010 = imageLoad(gradients, l + ivec3(0, 1, 0)), q110 = imageLoad(gradients, l + ivec3(1, 1, 0));
  const vec4 q001 = imageLoad(gradients, l + ivec3(0, 0, 1)), q101 = imageLoad(gradients, l + ivec3(1, 0, 1));
  const vec4 q011 = imageLoad(gradients, l + ivec3(0, 1, 1)), q111 = imageLoad(gradients, l + ivec3(1, 1, 1));
  const vec4 y0 = lerp4(lerp4(q000, q100, w.x), lerp4(q010, q110, w.x), w.y);
  const vec4 y1 = lerp4(lerp4(q001, q101, w.x), lerp4(q011, q111, w.x), w.y);
  return lerp4(y0, y1, w.z).xyz;
}

// contract §1: the trilinear value of a cell's 8 corners (cell_corners' order) at weights w, as
// the CPU caster's lanes compute it; float32 corners take the +-Inf replacement first, and
// `nan` says whether one of them is NaN (the value is then NaN too).
float trilinear_value(float v[8], vec3 w, float lo_f, float hi_f, out bool nan) {
  nan = false;
  if (kVoxelType == kVoxelFloat32) {
    for (int q = 0; q < 8; ++q) {
      nan = nan || isnan(v[q]);
      v[q] = bc_replace_infinity(v[q], lo_f, hi_f);
    }
  }
  precise float x00 = v[0] + w.x * (v[1] - v[0]), x10 = v[2] + w.x * (v[3] - v[2]);
  precise float x01 = v[4] + w.x * (v[5] - v[4]), x11 = v[6] + w.x * (v[7] - v[6]);
  precise float y0 = x00 + w.y * (x10 - x00), y1 = x01 + w.y * (x11 - x01);
  precise float z = y0 + w.z * (y1 - y0);
  return z;
}

// Trilinear sample j (position g0 + j delta, as the CPU caster computes it): takes its cell
// from the ring and loads sample j + kAhead's; its scalar, skip and (kShade) cosine.
Sample trilinear_sample(int j, inout CellRing ring, vec3 g0, vec3 delta, ivec3 cell_lo, ivec3 cell_hi,
                        ivec3 points_lo, vec3 dir) {
  const float lo_f = frame.shading.x, hi_f = frame.shading.y;
  const ivec3 c = ring.c[0];
  const CellTexel t = ring.t[0];
  // contract §7.3: taken sample j is the ray's sample i (j itself without skipping).
  const int i = kMacrocells ? ring.i[0] : j;
  for (int q = 0; q + 1 < kAhead; ++q) ring.c[q] = ring.c[q + 1], ring.t[q] = ring.t[q + 1], ring.i[q] = ring.i[q + 1];
  const int ia = kMacrocells ? sample_at(j + kAhead, ring.runs) : j + kAhead;
  if (kMacrocells) ring.i[kAhead - 1] = ia;
  precise vec3 ga = g0 + float(ia) * delta;
  ring.c[kAhead - 1] = clamp(ivec3(floor(ga)), cell_lo, cell_hi);
  ring.t[kAhead - 1] = load_cell(ring.c[kAhead - 1] - points_lo);
  precise vec3 g = g0 + float(i) * delta;
  precise vec3 w = g - vec3(c);
  float v[8];
  cell_corners(t, v);
  Sample r;
  const float z = trilinear_value(v, w, lo_f, hi_f, r.skip);
  r.s = bc_normalise(z, lo_f, hi_f);
  r.cosine = kShade ? headlight_cosine(sample_gradient(c - points_lo, w), dir) : -1.0;
  r.front = 0.0;  // take_front sets it (kPreint); a constant otherwise, so it costs nothing
  return r;
}

// contract §11: the table cell of a scalar, as table_cell (preintegration_table.h) in float.
void table_cell(float s, int n, out int i0, out float w) {
  precise float x = s * float(n - 1);
  i0 = clamp(int(x), 0, n - 2);
  precise float r = x - float(i0);
  w = r;
}

// contract §11: the premultiplied (r, g, b, a) of the segment from scalar `front` to `back`,
// bilinear in the table as the CPU caster's table_lookup.
vec4 table_lookup(float front, float back) {
  const int n = frame.table.x;
  int i0, j0;
  float wi, wj;
  table_cell(front, n, i0, wi);
  table_cell(back, n, j0, wj);
  const vec4 e00 = imageLoad(table, ivec3(j0, i0, 0)), e01 = imageLoad(table, ivec3(j0 + 1, i0, 0));
  const vec4 e10 = imageLoad(table, ivec3(j0, i0 + 1, 0)), e11 = imageLoad(table, ivec3(j0 + 1, i0 + 1, 0));
  return lerp4(lerp4(e00, e01, wj), lerp4(e10, e11, wj), wi);
}

// A sample's colour: rgb and the corrected opacity (contract §2).
vec4 colour_of(Sample q, float exponent) {
  const vec4 tfv = transfer(q.s);
  return vec4(tfv.rgb, bc_corrected_alpha(tfv.a, exponent, kAlphaMode));
}

// With shading or pre-integration, a sample's colour: the table's premultiplied segment
// (contract §11) or colour_of, shaded by the headlight where its cosine is >= 0 (contract §10). Its
// own function, applied after colour_of by a statement of its own (lit): a branch on the
// constants inside colour_of, even a dead one, changed lavapipe's plain loop (+4% on ml256).
vec4 colour_lit(Sample q, float exponent) {
  vec4 c = kPreint ? table_lookup(q.front, q.s) : colour_of(q, exponent);
  if (kShade && q.cosine >= 0.0) {
    const float x = q.cosine;
    precise float factor = frame.light.x + frame.light.y * x;
    precise float highlight = frame.light.z * pow(x, frame.light.w);
    const float cap = kPreint ? c.a : 1.0;
    precise float add = kPreint ? c.a * highlight : highlight;
    precise vec3 shaded = min(vec3(cap), c.rgb * factor + add);
    c.rgb = shaded;
  }
  return c;
}

// The colour of a sample into `colour`.
void colour_into(out vec4 colour, Sample q, float exponent) {
  colour = colour_of(q, exponent);
  if (kShade || kPreint) colour = colour_lit(q, exponent);
}

// contract §11: whether p_{k-1}, in front of a ray's first sample k in the brick, counts: k > 1
// and p_{k-1} in D (positions in double, as the CPU caster decides it).
bool has_front(dvec3 o, dvec3 d, double k, double jitter, double dt) {
  if (k <= 1.0lf) return false;
  for (int a = 0; a < 3; ++a)
    if (!bc_owns(bc_grid_position(o[a], d[a], k - 1.0lf, jitter, dt), 0.0lf, double(frame.dims[a] - 1), true))
      return false;
  return true;
}

// contract §11: the value at p_{k-1} (NaN: none, or a NaN corner), from the ghost layers. Nearest:
// the voxel of the double position, as the CPU caster's front_value. Trilinear: as its lanes,
// at g0 - delta in float with the cell clamped to the brick's points.
float front_value(dvec3 o, dvec3 d, double k, double jitter, double dt, vec3 g0, vec3 delta, ivec3 points_lo,
                  double scale, ivec3 level_dims) {
  const float nan_ = uintBitsToFloat(0x7fc00000u);
  const float lo_f = frame.shading.x, hi_f = frame.shading.y;
  if (!has_front(o, d, k, jitter, dt)) return nan_;
  if (kInterpolation == kNearest) {
    ivec3 n;
    for (int a = 0; a < 3; ++a)
      n[a] = clamp(int(floor(bc_grid_position(o[a], d[a], k - 1.0lf, jitter, dt) * scale + 0.5lf)), 0,
                   level_dims[a] - 1);
    const float f = voxel(n - points_lo);
    return kVoxelType == kVoxelFloat32 ? bc_replace_infinity(f, lo_f, hi_f) : f;
  }
  precise vec3 g = g0 + -1.0 * delta;
  const ivec3 c = clamp(ivec3(floor(g)), points_lo, points_lo + job.points_ext.xyz - 2);
  precise vec3 w = g - vec3(c);
  float v[8];
  cell_corners(load_cell(c - points_lo), v);
  bool nan;
  const float z = trilinear_value(v, w, lo_f, hi_f, nan);
  return nan ? nan_ : z;
}

// contract §11: a sample's front scalar is the one before it (`previous`) unless that had none or
// a NaN corner (NaN); then its own. `previous` becomes this sample's.
void take_front(inout Sample q, inout float previous) {
  q.front = isnan(previous) ? q.s : previous;
  previous = q.skip ? uintBitsToFloat(0x7fc00000u) : q.s;
}

// The pipeline's next sample becomes q: its cosine only with kShade, its front (and `previous`)
// only with kPreint.
void carry(inout Sample next, Sample q, inout float previous) {
  next.s = q.s;
  next.skip = q.skip;
  if (kShade) next.cosine = q.cosine;
  if (kPreint) {
    take_front(q, previous);
    next.front = q.front;
  }
}

// contract §10: the headlight cosine of a nearest sample, as shading::headlight_cosine (the CPU
// caster's nearest path): divided by the largest component, then by the length.
float nearest_cosine(ivec3 l, vec3 dir) {
  const vec3 grad = imageLoad(gradients, l).xyz;
  const float m = max(max(abs(grad.x), abs(grad.y)), abs(grad.z));
  if (!(m > 0.0)) return -1.0;
  precise vec3 q = grad / m;
  precise float len = sqrt((q.x * q.x + q.y * q.y) + q.z * q.z);
  precise float dot_ = (q.x * dir.x + q.y * dir.y) + q.z * dir.z;
  precise float x = abs(dot_) / len;
  return min(1.0, x);
}

// ceil(x / 2^l) for x >= 0, without the overflow of (x + 2^l - 1) >> l near 2^31.
ivec3 ceil_shift(ivec3 x, int l) { return (x >> l) + ivec3(notEqual(x & ((1 << l) - 1), ivec3(0))); }

// Marches one pixel of the tile; returns the samples taken and (contract §7.3) skipped, and
// writes its premultiplied rgba.
uvec2 march(ivec2 local, out vec4 rgba) {
  rgba = vec4(0.0);
  dvec3 o, d;
  double jitter;
  grid_ray(job.rect.xy + local, o, d, jitter);
  const double dt = frame.params.z;
  const dvec3 lo = dvec3(job.cell_lo.xyz), hi = dvec3(job.cell_hi.xyz);
  const ivec3 closed = ivec3(job.cell_lo.w & 1, job.cell_lo.w & 2, job.cell_lo.w & 4);
  double first, last;
  bc_sample_range(o, d, lo, hi, dt, jitter, first, last);
  while (first <= last && !owns_sample(o, d, first, jitter, dt, lo, hi, closed)) first += 1.0lf;
  while (last >= first && !owns_sample(o, d, last, jitter, dt, lo, hi, closed)) last -= 1.0lf;
  if (last < first) return uvec2(0u);

  const float lo_f = frame.shading.x, hi_f = frame.shading.y;
  const float exponent = frame.shading.z, one_minus_tau = frame.shading.w;
  const float T_in =
      job.cell_hi.w != 0 ? 1.0 - alpha_in[job.alpha_at.x + local.y * job.alpha_at.y + local.x * job.alpha_at.z] : 1.0;
  // contract §13: a brick of level l samples its level's grid at g / 2^l (scale), its cells those
  // of BrickGrid::level_cells, its nearest voxels clamped to the level's dims (level_dims);
  // ownership, membership and dt stay level 0's (lo, hi above). Level 0: scale 1 changes no bit.
  const int level = job.points_lo.w;
  const double scale = 1.0lf / double(1 << level);
  const ivec3 cell_lo = job.cell_lo.xyz >> level;
  const ivec3 cell_hi = max(cell_lo + 1, ceil_shift(job.cell_hi.xyz, level)) - 1;
  const ivec3 level_dims = ceil_shift(frame.dims.xyz - 1, level) + 1;  // level_dims (brick_grid.h)
  const ivec3 points_lo = job.points_lo.xyz;
  vec3 g0, delta;
  for (int a = 0; a < 3; ++a) {
    precise double g = bc_grid_position(o[a], d[a], first, jitter, dt) * scale;
    g0[a] = float(g);
    precise double s = dt * d[a] * scale;
    delta[a] = float(s);
  }
  const int count = int(last - first) + 1;
  // contract §7.3: the samples to take, one run unless the brick skips macrocells; not for a ray
  // that alpha_in alone ends (it takes its first sample and stops, as without skipping).
  int steps = count;
  RunCursor runs = RunCursor(0, count, 0, 1);
  if (kMacrocells) {
    g_runs[0] = ivec2(count, 0);
    if (!(kTerminate && T_in <= one_minus_tau)) {
      const int n = kept_runs(o, d, jitter, dt, first, last);
      if (n == 0) return uvec2(0u, uint(count));  // every sample transparent: (0, 0, 0, 0)
      runs = RunCursor(0, g_runs[0].x, g_runs[0].y, n);
      steps = g_runs[n - 1].x;
    }
  }
  // contract §10: the ray's unit world direction, as the CPU caster's (grid direction times spacing).
  vec3 dir = vec3(0.0);
  if (kShade) {
    precise dvec3 wd = d * frame.spacing.xyz;
    dir = vec3(wd);
  }
  // contract §11: the front of the first sample's segment (NaN: none, s_f = s_b).
  const float front =
      kPreint ? front_value(o, d, first, jitter, dt, g0, delta, points_lo, scale, level_dims) : 0.0;
  CellRing ring;
  ring.runs = runs;
  for (int q = 0; q < kAhead; ++q) {
    const int iq = kMacrocells ? sample_at(q, ring.runs) : q;
    if (kMacrocells) ring.i[q] = iq;
    precise vec3 gq = g0 + float(iq) * delta;
    ring.c[q] = clamp(ivec3(floor(gq)), cell_lo, cell_hi);
    if (kInterpolation == kTrilinear) ring.t[q] = load_cell(ring.c[q] - points_lo);
  }
  // The scalar of the sample before (kPreint), NaN where it has none or a NaN corner.
  float previous = isnan(front) ? front : bc_normalise(front, lo_f, hi_f);
  // Trilinear: the pipeline's first stages (see kAhead) for samples 0 and 1.
  // Only what a step reads before writing is carried across steps, and a field only when it is
  // used (carry): lavapipe's divergent loop keeps every variable written in it live, with a
  // select, even one that is always the same constant.
  Sample next = Sample(0.0, false, -1.0, 0.0);
  bool colour_skip = false;
  vec4 next_colour = vec4(0.0);
  if (kInterpolation == kTrilinear) {
    Sample q0 = trilinear_sample(0, ring, g0, delta, cell_lo, cell_hi, points_lo, dir);
    if (kPreint) take_front(q0, previous);
    colour_into(next_colour, q0, exponent);
    colour_skip = q0.skip;
    carry(next, trilinear_sample(1, ring, g0, delta, cell_lo, cell_hi, points_lo, dir), previous);
  }
  vec3 C = vec3(0.0);
  float A = 0.0;
  uint samples = 0u;
  bool terminated = false;  // kMacrocells: the ray ended on its alpha
  for (int j = 0; j < steps; ++j) {
    ++samples;
    Sample q = Sample(0.0, false, -1.0, 0.0);  // skip: contract §1, a NaN value (or corner) is transparent
    if (kInterpolation == kNearest) {
      ivec3 n;
      for (int a = 0; a < 3; ++a) {
        precise double g = bc_grid_position(o[a], d[a], first + double(j), jitter, dt) * scale + 0.5lf;
        n[a] = clamp(int(floor(g)), 0, level_dims[a] - 1);
      }
      float value = voxel(n - points_lo);
      if (kVoxelType == kVoxelFloat32) value = bc_replace_infinity(value, lo_f, hi_f);
      q.skip = kVoxelType == kVoxelFloat32 && isnan(value);
      q.s = bc_normalise(value, lo_f, hi_f);
      if (kShade) q.cosine = nearest_cosine(n - points_lo, dir);
      if (kPreint) take_front(q, previous);
    } else if (kInterpolation == kTrilinearHardware) {
      precise vec3 g = g0 + float(j) * delta;
      // Clamped to the brick as the exact path clamps its cell; texel centres sit half a
      // texel in, normalised by the image's extent (it may exceed the brick's points).
      const vec3 gc = clamp(g, vec3(cell_lo), vec3(cell_hi + 1));
      const vec3 tc = (gc - vec3(points_lo) + 0.5) / vec3(job.image_ext.xyz);
      const float f = textureLod(float_voxels, tc, 0.0).r;
      const float value =
          kVoxelType == kVoxelUInt8 ? f * 255.0 : kVoxelType == kVoxelUInt16 ? f * 65535.0 : kVoxelType == kVoxelInt16 ? f * 32767.0 : f;
      q.skip = kVoxelType == kVoxelFloat32 && isnan(value);
      q.s = bc_normalise(value, lo_f, hi_f);
    }
    vec4 colour;
    if (kInterpolation == kTrilinear) {
      colour = next_colour;
      q.skip = colour_skip;
      colour_into(next_colour, next, exponent);
      colour_skip = next.skip;
      carry(next, trilinear_sample(j + 2, ring, g0, delta, cell_lo, cell_hi, points_lo, dir), previous);
    } else {
      colour_into(colour, q, exponent);
    }
    if (q.skip) {
      // contract §4: a transparent sample is taken and counts for termination, as the CPU caster
      // (it matters for a ray's first sample). Its own branch: the plain types' loop is unchanged.
      precise float remaining = T_in * (1.0 - A);
      if (kTerminate && remaining <= one_minus_tau) {
        if (kMacrocells) terminated = true;
        break;
      }
      continue;
    }
    // Premultiplied by the opacity here, or already (the pre-integrated table's entries).
    precise float t = 1.0 - A;
    precise float ta = t * colour.a;
    precise vec3 Cn = C + (kPreint ? t : ta) * colour.rgb;
    precise float An = A + ta;
    C = Cn;
    A = An;
    // contract §4: terminate on the accumulated alpha, counting what lies in front.
    if (kTerminate) {
      precise float remaining = T_in * (1.0 - A);
      if (remaining <= one_minus_tau) {
        if (kMacrocells) terminated = true;
        break;
      }
    }
  }
  rgba = vec4(C, A);
  // contract §7.3: skipped before the last sample taken, and after it unless the ray ended there.
  uint skipped = 0u;
  if (kMacrocells) {
    int r = 0;
    while (r + 1 < runs.count && g_runs[r].x <= int(samples) - 1) ++r;
    skipped = terminated ? uint(g_runs[r].y) : uint(count - steps);
  }
  return uvec2(samples, skipped);
}

void store(int pix, vec4 rgba) {
  if (kTileFormat == kTileRGBA32F) {
    tile_words4[pix] = floatBitsToUint(rgba);
  } else if (kTileFormat == kTileRGBA16F) {
    tile_words2[pix] = uvec2(bc_float_to_half(rgba.r) | (bc_float_to_half(rgba.g) << 16),
                             bc_float_to_half(rgba.b) | (bc_float_to_half(rgba.a) << 16));
  } else {
    tile_words[pix] = bc_float_to_unorm8(rgba.r) | (bc_float_to_unorm8(rgba.g) << 8) |
                      (bc_float_to_unorm8(rgba.b) << 16) | (bc_float_to_unorm8(rgba.a) << 24);
  }
}

void main() {
  // Lavapipe hands each of its threads a contiguous range of the linear workgroup index; rays
  // of one part of the tile often cost far more than another's, so give both halves of the
  // index interleaved 8x8 blocks (even blocks to the first half, odd to the second).
  const int n = int(gl_NumWorkGroups.x);
  int block = int(gl_WorkGroupID.x);
  if (kBalance) {
    const int half_n = (n + 1) / 2;
    block = block < half_n ? 2 * block : 2 * (block - half_n) + 1;
  }
  const int blocks_x = (job.rect.z + 7) / 8;
  // lavapipe runs 8 consecutive invocations as one SIMD group, to the end of its longest ray:
  // 4x2 pixels per group lie closer together than a row of 8, so their rays' runs through the
  // brick differ less (less idle lanes at the brick's silhouette).
  const int i = int(gl_LocalInvocationIndex);
  const ivec2 in_block = ivec2((i & 3) | ((i >> 1) & 4), ((i >> 2) & 1) | ((i >> 3) & 6));
  const ivec2 local = ivec2(block % blocks_x, block / blocks_x) * 8 + in_block;
  if (local.x < job.rect.z && local.y < job.rect.w) {
    vec4 rgba;
    const uvec2 samples = march(local, rgba);
    const int pix = local.y * job.rect.z + local.x;
    if (kComposite) {
      const int dst = (job.alpha_at.x + local.y * job.alpha_at.y + local.x * job.alpha_at.z) >> 2;
      accumulated[dst] = bc_composite_under(accumulated[dst], bc_tile_round_trip(rgba, kTileFormat));
    } else {
      store(pix, rgba);
    }
    pixel_samples[pix] = samples;
  }
}
