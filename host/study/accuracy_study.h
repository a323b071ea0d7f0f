#pragma once
// The speed/accuracy trade, measured: a fine double-precision reference (step 1/8 voxel,
// tau = 1), then the scene rendered under settings varied one axis at a time and on a small
// grid of combinations; for each setting the median time of several frames, the samples, the
// tile bytes and the error against the reference (max abs, RMSE, PSNR).
#include <functional>
#include <string>
#include <vector>

#include "host/scene/scene.h"

namespace bc {

class VolumeSource;

// The study's axes, in the order it runs them.
inline const std::vector<std::string> kStudyAxes{"baseline",
                                                 "step",
                                                 "tau",
                                                 "tile_format",
                                                 "brick_size",
                                                 "interpolation",
                                                 "preintegration",
                                                 "preintegration_table",
                                                 "jitter",
                                                 "lod",
                                                 "renderer",
                                                 "grid"};

// Throws bc::Error naming the first of `axes` that is not one of kStudyAxes.
void check_study_axes(const std::vector<std::string>& axes);

struct StudySetting {
  std::string axis;   // one of kStudyAxes
  std::string label;  // e.g. "step=0.25"
  std::string renderer = "cpu";
  RenderSettings render;
};

struct StudyPoint {
  StudySetting setting;
  double median_ms = 0;
  std::vector<double> ms;
  std::uint64_t samples = 0;
  std::uint64_t tile_bytes = 0;
  std::uint64_t voxels_read = 0;  // grid points of the bricks rendered (their levels', contract §13)
  double max_abs = 0, rmse = 0, psnr = 0;
  bool pareto = false;  // no other point is both faster and at least as accurate
};

struct StudyOptions {
  int runs = 3;
  std::vector<std::string> renderers{"cpu", "vulkan"};
  std::string device;
  std::vector<std::string> axes;  // only the settings on these axes; empty: all
  std::function<void(const std::string&)> log;
};

// The settings of the study around the scene's own.
std::vector<StudySetting> study_settings(const Scene& scene, const StudyOptions& options);

std::vector<StudyPoint> run_study(const Scene& scene, const VolumeSource& volume, const StudyOptions& options);

// Error of an image against a reference of the same size, over all four channels.
struct ImageError {
  double max_abs, rmse, psnr;
};
struct Image;
ImageError image_error(const Image& image, const Image& reference);

}  // namespace bc
