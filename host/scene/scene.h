#pragma once
// A scene: what to render and how (the JSON keys of the scene file; see scene_parser.h).
#include <array>
#include <optional>
#include <string>

#include "host/scene/camera.h"
#include "host/scene/camera_framing.h"
#include "host/scene/transfer_function.h"
#include "host/volume/volume_spec.h"

namespace bc {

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
  bool preintegrated = false;       // contract §11: samples look up a pre-integrated segment table
  int preintegration_table = 256;   // N: the table has N x N entries (contract §11)
};

// contract §10: the headlight of gradient shading; off unless enabled.
struct ShadingSettings {
  bool enabled = false;
  double ambient = 0.3;
  double diffuse = 0.7;
  double specular = 0.3;
  double shininess = 32;
};

struct Scene {
  VolumeSpec volume;
  std::optional<std::array<double, 2>> window;  // [lo, hi]; default: contract §1
  TransferFunction transfer_function;
  Camera camera;                   // contract §3, framed at load time where the scene left it open
  std::optional<Framing> framing;  // how it was framed (contract §14), when it was
  ImageSpec image;
  RenderSettings render;
  ShadingSettings shading;
};

const char* to_string(Interpolation);
const char* to_string(TileFormat);

}  // namespace bc
