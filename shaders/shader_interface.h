// The interface between the host code and the compute shaders, valid as C++ and as GLSL (the
// shaders include it through GL_GOOGLE_include_directive, the host through the C++ branch), so
// every binding, specialisation-constant id, capacity, enum number and block layout has one
// copy (as OSPRay's *Shared.h files). A block's members are a macro list expanded into the
// GLSL block and into a C++ struct; std140/std430 offsets follow from the order, checked by
// the static_asserts below. Plain preprocessor, nothing else both languages share.
#ifndef BC_SHADER_INTERFACE_H
#define BC_SHADER_INTERFACE_H

#ifdef __cplusplus
#include <cstddef>
#include <cstdint>
namespace bc::shader {
#define BC_CONST(name, value) inline constexpr int name = value;
#define BC_DVEC4(m) double m[4];
#define BC_VEC4(m) float m[4];
#define BC_IVEC4(m) std::int32_t m[4];
#define BC_INT(m) std::int32_t m;
#else
#define BC_CONST(name, value) const int name = value;
#define BC_DVEC4(m) dvec4 m;
#define BC_VEC4(m) vec4 m;
#define BC_IVEC4(m) ivec4 m;
#define BC_INT(m) int m;
#endif

// --- Numbers both sides use (contract §5 tile formats; bc::VoxelType; bc::Interpolation). ---
BC_CONST(kTileRGBA32F, 0)
BC_CONST(kTileRGBA16F, 1)
BC_CONST(kTileRGBA8, 2)
BC_CONST(kVoxelUInt8, 0)
BC_CONST(kVoxelUInt16, 1)
BC_CONST(kVoxelInt16, 2)
BC_CONST(kVoxelFloat32, 3)
BC_CONST(kTrilinear, 0)
BC_CONST(kTrilinearHardware, 1)
BC_CONST(kNearest, 2)
// The exact shortcuts of sampling::corrected_alpha: exponent 1, exponent 1/2, any other.
BC_CONST(kAlphaExponentOne, 0)
BC_CONST(kAlphaExponentHalf, 1)
BC_CONST(kAlphaExponentAny, 2)

// --- render_brick.comp (descriptor set 0) ---
BC_CONST(kBrickBindingFrame, 0)           // uniform Frame
BC_CONST(kBrickBindingAlphaIn, 1)         // storage: the alpha in front of the brick (or the image)
BC_CONST(kBrickBindingTileOut, 2)         // storage: the tile, whole-pixel words
BC_CONST(kBrickBindingCounts, 3)          // storage: samples taken and skipped per pixel (uvec2)
BC_CONST(kBrickBindingTf, 4)              // uniform Tf
BC_CONST(kBrickBindingFilteredVoxels, 5)  // combined image sampler (trilinear-hw)
BC_CONST(kBrickBindingCells16, 6)         // storage image rgba16ui
BC_CONST(kBrickBindingCells32, 7)         // storage image rgba32ui
BC_CONST(kBrickBindingGradients, 8)       // storage image rgba32f (contract §10)
BC_CONST(kBrickBindingTable, 9)           // storage image rgba32f (contract §11)
BC_CONST(kBrickBindingMacrocells, 10)     // storage: the brick's empty macrocells, one bit each (§7.3)
BC_CONST(kBrickBindingCount, 11)

// Transfer-function points the uniform block holds, and how many the specialisation
// constants hold (segments 0 .. kTfUnrolled, render_brick.comp's `transfer`).
BC_CONST(kTfCapacity, 256)
BC_CONST(kTfUnrolled, 16)

// Specialisation-constant ids. Segment m of an unrolled transfer function takes the ten ids
// kSpecTfFirst + kSpecTfStride m + k: value rgba (k 0-3), slope rgba (4-7), s0 (8), s_open (9).
BC_CONST(kSpecVoxelType, 0)
BC_CONST(kSpecInterpolation, 1)
BC_CONST(kSpecTerminate, 2)
BC_CONST(kSpecTileFormat, 3)
BC_CONST(kSpecBalance, 4)
BC_CONST(kSpecTfCount, 5)
BC_CONST(kSpecAlphaMode, 6)
BC_CONST(kSpecTfFirst, 7)
BC_CONST(kSpecTfStride, 10)
BC_CONST(kSpecOrthographic, 177)  // kSpecTfFirst + kSpecTfStride * (kTfUnrolled + 1)
BC_CONST(kSpecShade, 178)
BC_CONST(kSpecPreint, 179)
// contract §7.3: the shader that skips empty macrocells (for bricks that have one), and the most
// kept runs a ray holds (macrocells.h's kKeptRunCapacity, the CPU caster's).
BC_CONST(kSpecMacrocells, 180)
BC_CONST(kSpecRunCapacity, 181)
// The whole-frame path (host/vulkan/vulkan_frame.h): each pixel composites itself into the
// accumulated image (bound as AlphaIn) instead of writing the tile for a composite dispatch.
BC_CONST(kSpecComposite, 182)
BC_CONST(kSpecCount, 183)

// std140 uniform block Frame, fixed for the frame (bc::FrameSetup).
//   params: tan(fov_y / 2), camera height, dt, -
//   image: width, height, orthographic (0 | 1), transfer-function point count
//   dims: grid points per axis
//   shading: window lo, window hi, opacity exponent, 1 - tau
//   light: contract §10 headlight: ambient, diffuse, specular, shininess
//   table: contract §11: N of the pre-integration table; contract §12: jitter on (0 | 1), its
//     seed's 32 bits; -
// clang-format off
#define BC_BRICK_FRAME_MEMBERS \
  BC_DVEC4(eye)            \
  BC_DVEC4(forward)        \
  BC_DVEC4(right)          \
  BC_DVEC4(up)             \
  BC_DVEC4(volume_origin)  \
  BC_DVEC4(spacing)        \
  BC_DVEC4(params)         \
  BC_IVEC4(image)          \
  BC_IVEC4(dims)           \
  BC_VEC4(shading)         \
  BC_VEC4(light)           \
  BC_IVEC4(table)
// clang-format on

// Push-constant block Job, one brick's dispatch.
//   rect: the tile x, y, width, height
//   cell_lo, cell_hi: the brick's cells [lo, hi) per axis; cell_lo.w bit a set when the brick
//     is last on axis a; cell_hi.w 1 when alpha_in is given
//   points_lo: grid index of voxel (0,0,0) of the image (on its level's grid); points_lo.w the
//     brick's pyramid level l (contract §13: cell_lo, cell_hi stay the level-0 cells it owns);
//     image_ext: the image's extent (it may exceed the brick's points); points_ext: the brick's
//     points per axis, ghosts included
//   alpha_at: alpha_in index of tile pixel (x, y) is alpha_at.x + y alpha_at.y + x alpha_at.z
//   macro: contract §7.3: macrocells per axis (x 0: none is skipped) and log2 of their size;
//     macrocell (x, y, z) is bit i % 32 of word i / 32 of the Macrocells buffer, i = x + count.x
//     (y + count.y z), set when it is empty (host/render/macrocells.h's empty_macrocells)
// clang-format off
#define BC_BRICK_JOB_MEMBERS \
  BC_IVEC4(rect)         \
  BC_IVEC4(cell_lo)      \
  BC_IVEC4(cell_hi)      \
  BC_IVEC4(points_lo)    \
  BC_IVEC4(image_ext)    \
  BC_IVEC4(alpha_at)     \
  BC_IVEC4(points_ext)   \
  BC_IVEC4(macro)
// clang-format on

// --- composite_tile.comp (descriptor set 0) ---
BC_CONST(kCompositeBindingImage, 0)  // storage: the accumulated premultiplied rgba image
BC_CONST(kCompositeBindingTile, 1)   // storage: the tile
BC_CONST(kCompositeBindingCount, 2)
BC_CONST(kCompositeSpecFormat, 0)  // the tile's format
// Push-constant block Job: rect (tile x, y, width, height), the image's width in pixels.
#define BC_COMPOSITE_JOB_MEMBERS BC_IVEC4(rect) BC_INT(image_width)

#ifdef __cplusplus
struct BrickFrame {
  BC_BRICK_FRAME_MEMBERS
};
struct BrickJob {
  BC_BRICK_JOB_MEMBERS
};
struct CompositeJob {
  BC_COMPOSITE_JOB_MEMBERS
};
// std140 offsets (a dvec4 aligns to 32 bytes, a vec4 or ivec4 to 16): the order above keeps
// every member at its own alignment, so the C++ layout is the shader's.
static_assert(offsetof(BrickFrame, params) == 192 && offsetof(BrickFrame, image) == 224);
static_assert(offsetof(BrickFrame, table) == 288 && sizeof(BrickFrame) == 304);
// 128 bytes: the push-constant size every Vulkan device offers (maxPushConstantsSize).
static_assert(offsetof(BrickJob, macro) == 112 && sizeof(BrickJob) == 128);
static_assert(offsetof(CompositeJob, image_width) == 16 && sizeof(CompositeJob) == 20);
static_assert(kSpecOrthographic == kSpecTfFirst + kSpecTfStride * (kTfUnrolled + 1));
}  // namespace bc::shader
#endif

#undef BC_CONST
#endif  // BC_SHADER_INTERFACE_H
