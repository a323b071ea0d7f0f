#pragma once
// A scene: what to render and how (the JSON keys of the scene file; see scene_parser.h).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "host/scene/camera.h"
#include "host/scene/camera_framing.h"
#include "host/scene/histogram_tf.h"
#include "host/scene/transfer_function.h"
#include "host/volume/volume_spec.h"

namespace bc {

class VolumeSource;

enum class Interpolation { Trilinear, TrilinearHardware, Nearest };
enum class TileFormat { RGBA32F, RGBA16F, RGBA8 };

struct ImageSpec {
  int width = 512;
  int height = 512;
  std::array<double, 3> background{0, 0, 0};
};

struct RenderSettings {
  double step = 0.5;  // voxels: dt = step * min(spacing) (contract §4)
  double tau = 1.0;   // early termination threshold; 1 disables it
  Interpolation interpolation = Interpolation::Trilinear;
  TileFormat tile_format = TileFormat::RGBA32F;
  std::int64_t brick_size = 64;     // cells per brick side
  double reference_distance = 1.0;  // voxels: d_ref = reference_distance * min(spacing) (contract §2)
  bool skip_empty = true;           // skip bricks the transfer function makes fully transparent
  bool skip_opaque = true;          // skip bricks behind an opaque footprint (with tau < 1)
  bool pass_alpha = true;           // rays start from the alpha in front of the brick (with tau < 1)
  bool skip_macrocells = true;      // contract §7.3: rays skip empty macrocells inside a brick
  bool preintegrated = false;       // contract §11: samples look up a pre-integrated segment table
  int preintegration_table = 256;   // N: the table has N x N entries (contract §11)
  bool jitter = false;              // contract §12: each pixel's samples start j(x, y) of a step later
  std::uint32_t jitter_seed = 0;    // contract §12
  int lod_max_level = 0;            // contract §13 L: the coarsest pyramid level a brick may use; 0 = off
  double lod_pixel_ratio = 1;       // contract §13 r: a level's voxel may cover up to r pixels
};

// contract §10: the headlight of gradient shading; off unless enabled.
struct ShadingSettings {
  bool enabled = false;
  double ambient = 0.3;
  double diffuse = 0.7;
  double specular = 0.3;
  double shininess = 32;
};

// contract §16: a scene's `animation`, its keyframes resolved at load time.
struct Keyframe {
  double time = 0;
  Camera camera;                               // resolved (§14) when the keyframe gave one
  bool has_camera = false;                     // else the previous keyframe's (the scene's for the first)
  std::optional<std::vector<TfPoint>> points;  // else the previous keyframe's (the scene's for the first)
};

struct Animation {
  std::vector<Keyframe> keyframes;  // at least one, times strictly increasing
  int frames = 0;                   // frame i at time t0 + i (t1 - t0) / (frames - 1)
};

struct Scene {
  VolumeSpec volume;
  std::optional<std::array<double, 2>> window;  // [lo, hi]; default: contract §1
  TransferFunction transfer_function;
  // contract §2.1: set while the transfer function is still to come from the histogram (the
  // scene gave none, or "auto"); transfer_function then holds the preset's own points until
  // resolve_histogram_tf() replaces them and clears this.
  std::optional<HistogramTf> histogram_tf;
  Camera camera;                   // contract §3, framed at load time where the scene left it open
  std::optional<Framing> framing;  // how it was framed (contract §14), when it was
  ImageSpec image;
  RenderSettings render;
  ShadingSettings shading;
  std::optional<Animation> animation;  // contract §16
};

// contract §2.1: replaces an unresolved histogram_tf by its points over the scene's window (or
// `default_window`, §1.1) and clears it; nothing when the scene has its own transfer function.
void resolve_histogram_tf(Scene& scene, const ValueHistogram& histogram, ValueRange default_window);
// The same for a command that reads the volume itself: the histogram and the default window from
// the brick survey at the scene's brick size (brick_ranges.h: cached, as the agents' survey).
void resolve_histogram_tf(Scene& scene, const VolumeSource& volume);

const char* to_string(Interpolation);
const char* to_string(TileFormat);

}  // namespace bc
