#include "host/scene/scene.h"

namespace bc {

const char* to_string(Interpolation i) {
  switch (i) {
    case Interpolation::Trilinear:
      return "trilinear";
    case Interpolation::TrilinearHardware:
      return "trilinear-hw";
    case Interpolation::Nearest:
      return "nearest";
  }
  return "?";
}

const char* to_string(TileFormat f) {
  switch (f) {
    case TileFormat::RGBA32F:
      return "rgba32f";
    case TileFormat::RGBA16F:
      return "rgba16f";
    case TileFormat::RGBA8:
      return "rgba8";
  }
  return "?";
}

}  // namespace bc
