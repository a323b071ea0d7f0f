#include "host/scene/scene.h"

#include "host/volume/brick_ranges.h"
#include "host/volume/volume_source.h"

namespace bc {

void resolve_histogram_tf(Scene& scene, const ValueHistogram& histogram, ValueRange default_window) {
  if (!scene.histogram_tf) return;
  const ValueRange w = scene.window ? ValueRange{(*scene.window)[0], (*scene.window)[1]} : default_window;
  scene.transfer_function = TransferFunction(histogram_tf_points(*scene.histogram_tf, histogram, w));
  scene.histogram_tf.reset();
}

void resolve_histogram_tf(Scene& scene, const VolumeSource& volume) {
  if (!scene.histogram_tf) return;
  const BrickSurvey survey = brick_survey(scene.volume, volume, BrickGrid(volume.info().dims, scene.render.brick_size));
  resolve_histogram_tf(scene, survey.histogram, default_window(scene.volume, volume, &survey.ranges));
}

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
