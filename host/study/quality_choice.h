#pragma once
// `render --quality psnr=DB`: the fastest settings whose error meets a budget, chosen by
// calibrating on a down-scaled preview of the same scene (the same volume, camera and transfer
// function, an image a quarter of the size on each axis) against the fine reference of the
// study (step 1/8 voxel, tau = 1, double precision).
#include <string>

#include "host/scene/scene.h"

namespace bc {

class VolumeSource;

struct QualityChoice {
  RenderSettings render;  // the scene's settings with step, tau and tile format chosen
  double target_psnr = 0;
  double predicted_psnr = 0;  // measured on the preview
  double margin_db = 0;       // the preview had to beat the target by this much
  int preview_width = 0, preview_height = 0;
  int candidates = 0;
  bool met = false;  // false: no candidate met the budget; the most accurate is used
};

// Parses "psnr=DB". Throws bc::Error naming the value.
double parse_quality(const std::string& spec);

QualityChoice choose_settings(const Scene& scene, const VolumeSource& volume, double target_psnr,
                              const std::string& renderer, const std::string& device);

}  // namespace bc
