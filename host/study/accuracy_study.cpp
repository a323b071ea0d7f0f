#include "host/study/accuracy_study.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>

#include "agent/reference/reference_renderer.h"
#include "agent/renderers.h"
#include "host/composite/cpu_compositor.h"
#include "host/error.h"
#include "host/frame/local_frame.h"
#include "host/render/image.h"
#include "host/volume/brick_ranges.h"
#include "host/volume/volume_pyramid.h"
#include "host/volume/volume_source.h"
#include "host/vulkan/vulkan_context.h"

namespace bc {

namespace {

// The pyramid the study's lod axis builds once (levels 1 .. 4).
constexpr int kStudyLodLevels = 4;

std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

}  // namespace

ImageError image_error(const Image& image, const Image& reference) {
  double worst = 0, sum = 0;
  for (std::size_t i = 0; i < image.rgba.size(); ++i) {
    const double d = double(image.rgba[i]) - double(reference.rgba[i]);
    worst = std::max(worst, std::abs(d));
    sum += d * d;
  }
  const double rmse = std::sqrt(sum / double(std::max<std::size_t>(1, image.rgba.size())));
  return {worst, rmse, rmse > 0 ? 20 * std::log10(1 / rmse) : std::numeric_limits<double>::infinity()};
}

std::vector<StudySetting> study_settings(const Scene& scene, const StudyOptions& options) {
  std::vector<StudySetting> out;
  const RenderSettings base = scene.render;
  auto add = [&](std::string axis, std::string label, const std::string& renderer, RenderSettings r) {
    out.push_back({std::move(axis), std::move(label), renderer, r});
  };
  add("baseline", "scene settings", "cpu", base);
  for (const double step : {2.0, 1.0, 0.5, 0.25, 0.125}) {
    RenderSettings r = base;
    r.step = step;
    add("step", "step=" + number(step), "cpu", r);
  }
  for (const double tau : {1.0, 0.999, 0.99, 0.95}) {
    RenderSettings r = base;
    r.tau = tau;
    add("tau", "tau=" + number(tau), "cpu", r);
  }
  for (const TileFormat f : {TileFormat::RGBA32F, TileFormat::RGBA16F, TileFormat::RGBA8}) {
    RenderSettings r = base;
    r.tile_format = f;
    add("tile_format", std::string("tile_format=") + to_string(f), "cpu", r);
  }
  for (const std::int64_t b : {16, 32, 64, 128, 256}) {
    RenderSettings r = base;
    r.brick_size = b;
    add("brick_size", "brick_size=" + std::to_string(b), "cpu", r);
  }
  {
    RenderSettings r = base;
    r.interpolation = Interpolation::Nearest;
    add("interpolation", "interpolation=nearest", "cpu", r);
  }
  // contract §11: pre-integration is meant to hold the error at large steps, so it is swept over the
  // steps, and its table size (the only transfer-function table we use: point sampling evaluates
  // the exact segments) at the coarsest step, where the table's resolution matters most.
  // Also at tau 1 (when the scene terminates early), where early termination's error does not
  // hide what pre-integration changes; point sampling at tau 1 and steps 1 and 0.5 is in the
  // grid below, step 2 is added here.
  std::vector<double> taus{base.tau};
  if (base.tau != 1.0) taus.push_back(1.0);
  for (const double tau : taus)
    for (const double step : {2.0, 1.0, 0.5}) {
      RenderSettings r = base;
      r.step = step;
      r.tau = tau;
      const std::string suffix = "step=" + number(step) + (tau != base.tau ? " tau=1" : "");
      if (tau != base.tau && step == 2.0) add("preintegration", "point " + suffix, "cpu", r);
      r.preintegrated = true;
      add("preintegration", "preintegrated " + suffix, "cpu", r);
    }
  for (const int n : {64, 1024, 4096}) {
    RenderSettings r = base;
    r.step = 2.0;
    r.preintegrated = true;
    r.preintegration_table = n;
    add("preintegration_table", "preintegrated step=2 table=" + std::to_string(n), "cpu", r);
  }
  // contract §12: jitter turns the rings of samples at equal t into noise; paired with the same
  // steps without it, at the scene's tau.
  for (const double step : {2.0, 1.0, 0.5})
    for (const bool jitter : {false, true}) {
      RenderSettings r = base;
      r.step = step;
      r.jitter = jitter;
      add("jitter", std::string(jitter ? "jitter" : "no jitter") + " step=" + number(step), "cpu", r);
    }
  // contract §13: levels of detail up to level 4, the pixel ratio swept (the CPU caster only).
  for (const double ratio : {0.5, 1.0, 2.0, 4.0}) {
    RenderSettings r = base;
    r.lod_max_level = kStudyLodLevels;
    r.lod_pixel_ratio = ratio;
    add("lod", "lod ratio=" + number(ratio), "cpu", r);
  }
  for (const std::string& renderer : options.renderers) {
    if (renderer == "cpu") continue;
    add("renderer", "renderer=" + renderer, renderer, base);
    for (const Interpolation i : {Interpolation::TrilinearHardware, Interpolation::Nearest}) {
      RenderSettings r = base;
      r.interpolation = i;
      add("interpolation", renderer + " interpolation=" + to_string(i), renderer, r);
    }
  }
  for (const double step : {1.0, 0.5, 0.25})
    for (const double tau : {1.0, 0.99})
      for (const TileFormat f : {TileFormat::RGBA32F, TileFormat::RGBA8}) {
        RenderSettings r = base;
        r.step = step;
        r.tau = tau;
        r.tile_format = f;
        add("grid", "step=" + number(step) + " tau=" + number(tau) + " " + to_string(f), "cpu", r);
      }
  return out;
}

void check_study_axes(const std::vector<std::string>& axes) {
  for (const auto& a : axes)
    if (std::find(kStudyAxes.begin(), kStudyAxes.end(), a) == kStudyAxes.end()) {
      std::string known;
      for (const auto& k : kStudyAxes) known += (known.empty() ? "" : ", ") + k;
      throw Error("study: unknown axis \"" + a + "\" (the axes: " + known + ")");
    }
}

std::vector<StudyPoint> run_study(const Scene& scene, const VolumeSource& volume, const StudyOptions& options) {
  check_study_axes(options.axes);  // before the reference, the slow part
  auto log = [&](const std::string& s) {
    if (options.log) options.log(s);
  };
  Scene ref_scene = scene;
  ref_scene.render.step = 0.125;
  ref_scene.render.tau = 1.0;
  ref_scene.render.interpolation = Interpolation::Trilinear;
  ref_scene.render.jitter = false;
  ref_scene.render.lod_max_level = 0;  // the reference renders full resolution only
  const ValueRange window = volume.default_window();
  log("reference: step 1/8 voxel, tau 1, double precision");
  const Image reference = render_reference(FrameSetup(ref_scene, volume.info(), window), volume).image;

  std::shared_ptr<VulkanContext> vk;
  std::map<std::string, std::unique_ptr<BrickRenderer>> renderers;
  auto renderer_for = [&](const std::string& name) -> BrickRenderer& {
    auto& r = renderers[name];
    if (!r) r = make_brick_renderer(name, 0, vk, options.device);
    return *r;
  };
  std::map<std::int64_t, std::unique_ptr<BrickCache>> caches;  // per brick size
  std::map<std::int64_t, std::vector<BrickValueRange>> ranges;
  std::unique_ptr<VolumePyramid> pyramid;          // contract §13, built for the first lod setting
  std::map<std::int64_t, FrameLevels> lod_levels;  // per brick size

  std::vector<StudyPoint> points;
  for (const StudySetting& setting : study_settings(scene, options)) {
    if (!options.axes.empty() &&
        std::find(options.axes.begin(), options.axes.end(), setting.axis) == options.axes.end())
      continue;
    Scene s = scene;
    s.render = setting.render;
    const FrameSetup frame(s, volume.info(), window);
    const std::int64_t b = s.render.brick_size;
    if (!caches[b]) caches[b] = std::make_unique<BrickCache>(std::uint64_t(4) << 30);
    if (!ranges.count(b)) ranges[b] = brick_ranges(scene.volume, volume, BrickGrid(volume.info().dims, b));
    BrickRenderer& renderer = renderer_for(setting.renderer);
    CpuCompositor compositor;
    const FrameLevels* levels = nullptr;
    if (s.render.lod_max_level > 0) {
      if (!pyramid)
        pyramid = std::make_unique<VolumePyramid>(scene.volume, volume,
                                                  std::max(kStudyLodLevels, s.render.lod_max_level), window);
      if (!lod_levels.count(b))
        lod_levels[b] = frame_levels(*pyramid, BrickGrid(volume.info().dims, b), s.render.skip_empty);
      levels = &lod_levels[b];
    }
    StudyPoint p{setting, 0, {}, 0, 0, 0, 0, 0, 0, false};
    FrameOutput out = render_local_frame(frame, volume, renderer, compositor, caches[b].get(), ranges[b], std::nullopt,
                                         levels);  // warm-up
    for (int i = 0; i < std::max(1, options.runs); ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      out = render_local_frame(frame, volume, renderer, compositor, caches[b].get(), ranges[b], std::nullopt, levels);
      p.ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    auto sorted = p.ms;
    std::sort(sorted.begin(), sorted.end());
    p.median_ms = sorted[sorted.size() / 2];
    p.samples = out.stats.samples;
    p.tile_bytes = out.stats.tile_bytes;
    p.voxels_read = out.stats.voxels_read;
    const ImageError e = image_error(out.image, reference);
    p.max_abs = e.max_abs, p.rmse = e.rmse, p.psnr = e.psnr;
    log(setting.label + " (" + setting.renderer + "): " + number(p.median_ms) + " ms, PSNR " + number(p.psnr) + " dB");
    points.push_back(std::move(p));
  }
  for (StudyPoint& p : points)
    p.pareto = std::none_of(points.begin(), points.end(), [&](const StudyPoint& q) {
      return &q != &p && q.median_ms <= p.median_ms && q.psnr >= p.psnr &&
             (q.median_ms < p.median_ms || q.psnr > p.psnr);
    });
  return points;
}

}  // namespace bc
