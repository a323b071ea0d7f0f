#include "host/study/quality_choice.h"

#include <algorithm>
#include <chrono>
#include <memory>

#include "agent/reference/reference_renderer.h"
#include "agent/renderers.h"
#include "host/composite/cpu_compositor.h"
#include "host/error.h"
#include "host/frame/local_frame.h"
#include "host/study/accuracy_study.h"
#include "host/volume/brick_ranges.h"
#include "host/volume/volume_source.h"
#include "host/vulkan/vulkan_context.h"

namespace bc {

double parse_quality(const std::string& spec) {
  const std::string prefix = "psnr=";
  if (spec.rfind(prefix, 0) != 0) throw Error("--quality " + spec + ": expected psnr=DB, e.g. psnr=40");
  try {
    std::size_t used = 0;
    const double db = std::stod(spec.substr(prefix.size()), &used);
    if (used != spec.size() - prefix.size() || !(db > 0 && db < 200)) throw std::invalid_argument(spec);
    return db;
  } catch (const std::exception&) {
    throw Error("--quality " + spec + ": the PSNR must be a number of dB in (0, 200)");
  }
}

QualityChoice choose_settings(const Scene& scene, const VolumeSource& volume, double target_psnr,
                              const std::string& renderer_name, const std::string& device) {
  QualityChoice choice;
  choice.target_psnr = target_psnr;
  // The preview keeps a quarter of the pixels per axis; its rays sample the same volume.
  choice.margin_db = 1.5;
  Scene preview = scene;
  preview.image.width = std::max(16, scene.image.width / 4);
  preview.image.height = std::max(16, scene.image.height / 4);
  choice.preview_width = preview.image.width;
  choice.preview_height = preview.image.height;
  const ValueRange window = volume.default_window();

  Scene fine = preview;
  fine.render.step = 0.125;
  fine.render.tau = 1;
  fine.render.interpolation = Interpolation::Trilinear;
  const Image reference = render_reference(FrameSetup(fine, volume.info(), window), volume).image;

  std::shared_ptr<VulkanContext> vulkan;
  const std::unique_ptr<BrickRenderer> renderer = make_brick_renderer(renderer_name, 0, vulkan, device);
  BrickCache cache(std::uint64_t(2) << 30);
  const auto ranges = brick_ranges(scene.volume, volume, BrickGrid(volume.info().dims, scene.render.brick_size));

  struct Candidate {
    RenderSettings render;
    double ms, psnr;
  };
  std::vector<Candidate> tried;
  // Pre-integration (contract §11) is a candidate only at the coarse steps, where it pays.
  struct Sampling {
    double step;
    bool preintegrated;
  };
  const Sampling samplings[] = {{2.0, false}, {2.0, true},   {1.0, false},  {1.0, true},
                                {0.5, false}, {0.25, false}, {0.125, false}};
  for (const Sampling& sampling : samplings)
    for (const double tau : {1.0, 0.999, 0.99, 0.95})
      for (const TileFormat format : {TileFormat::RGBA32F, TileFormat::RGBA16F, TileFormat::RGBA8}) {
        Scene s = preview;
        s.render.step = sampling.step;
        s.render.preintegrated = sampling.preintegrated;
        s.render.tau = tau;
        s.render.tile_format = format;
        const FrameSetup frame(s, volume.info(), window);
        CpuCompositor compositor;
        render_local_frame(frame, volume, *renderer, compositor, &cache, ranges);  // warm-up
        const auto t0 = std::chrono::steady_clock::now();
        const FrameOutput out = render_local_frame(frame, volume, *renderer, compositor, &cache, ranges);
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        tried.push_back({s.render, ms, image_error(out.image, reference).psnr});
      }
  choice.candidates = static_cast<int>(tried.size());
  const Candidate* best = nullptr;
  for (const Candidate& c : tried)
    if (c.psnr >= target_psnr + choice.margin_db && (!best || c.ms < best->ms)) best = &c;
  choice.met = best != nullptr;
  if (!best)
    best = &*std::max_element(tried.begin(), tried.end(),
                              [](const Candidate& a, const Candidate& b) { return a.psnr < b.psnr; });
  choice.render = best->render;
  choice.predicted_psnr = best->psnr;
  return choice;
}

}  // namespace bc
