#include "agent/frame_assets.h"

#include <algorithm>
#include <cstring>
#include <limits>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "host/error.h"
#include "host/io/json_input.h"
#include "host/render/tile_footprint.h"
#include "host/scene/scene_parser.h"
#include "host/volume/decoded_copy.h"
#include "host/volume/volume_spec.h"

namespace bc {

using nlohmann::json;

void check_volume_access(const VolumeSpec& spec, const std::vector<std::filesystem::path>& roots) {
  if (spec.kind == VolumeSpec::Kind::Procedural) return;
  namespace fs = std::filesystem;
  std::error_code ec;
  // Links resolved: a link inside a root that points outside it is outside.
  const fs::path file = fs::weakly_canonical(spec.path, ec);
  if (!ec)
    for (const fs::path& root : roots) {
      const fs::path r = fs::weakly_canonical(root, ec);
      if (ec) continue;
      const auto [end, _] = std::mismatch(r.begin(), r.end(), file.begin(), file.end());
      if (end == r.end()) return;
    }
  throw Error("volume " + spec.path.string() + ": outside this agent's --data-root folders (" +
              std::to_string(roots.size()) + " given); start the agent with --data-root DIR");
}

std::vector<RunBrick> job_bricks(const FrameAssets& a, const protocol::Job& job) {
  std::vector<RunBrick> out;
  BrickRun run{a.grid->index(job.brick), job.run_axis, job.run_length};
  for (const Index3& b : bricks_in_order(*a.frame, *a.grid, run)) {
    if (job.skip >> (b[run.axis] - run.first[run.axis]) & 1) continue;
    TileRect rect = tile_footprint(*a.frame, *a.grid, b);
    if (a.rows) rect = clip_to_stripe(rect, *a.rows);
    out.push_back({b, rect});
  }
  return out;
}

std::string check_job(const FrameAssets& a, const protocol::Job& job, const void* alpha, std::size_t alpha_bytes,
                      std::size_t voxel_bytes) {
  // contract §5.2: the run lies in the grid (decode() checked its axis, length and skip mask).
  if (const std::string bad = check_run(*a.grid, job.brick, job.run_axis, job.run_length); !bad.empty())
    return "job's " + bad;
  TileRect expected;
  std::size_t want_voxels = 0;
  for (const RunBrick& b : job_bricks(a, job)) {
    if (b.rect.empty())
      return "job names brick " + std::to_string(a.grid->id(b.brick)) + ", which has no footprint, for rendering";
    expected = rect_union(expected, b.rect);
    want_voxels += std::size_t(a.grid->points(b.brick, a.frame->ghost).count()) * voxel_size(a.info.type);
  }
  if (!(job.rect == expected) || expected.empty())
    return job.run_length == 1 ? "job rect is not brick " + std::to_string(job.brick) + "'s footprint"
                               : "job rect is not the union of its run's footprints";
  const std::size_t pixels = std::size_t(expected.pixel_count());
  if (job.has_alpha) {
    if (alpha_bytes != pixels * sizeof(float))
      return "alpha_in of " + std::to_string(alpha_bytes) + " bytes for a rect of " + std::to_string(pixels) +
             " pixels";
    const auto* p = static_cast<const unsigned char*>(alpha);
    for (std::size_t i = 0; i < pixels; ++i) {
      float v;
      std::memcpy(&v, p + i * sizeof(float), sizeof(float));
      if (!(v >= 0.0f && v <= 1.0f)) return "alpha_in value outside [0, 1]";
    }
  }
  if (job.inline_voxels != (a.mode == BrickDataMode::Inline)) return "job's voxels do not match the frame's data mode";
  if (job.inline_voxels && voxel_bytes != want_voxels)
    return "inline voxels of " + std::to_string(voxel_bytes) + " bytes, expected " + std::to_string(want_voxels);
  return {};
}

namespace {

std::shared_ptr<const VolumeSource> open_for(const Scene& scene, const std::string& key, OpenedVolume& opened) {
  if (!opened.volume || opened.key != key) {
    try {
      opened = {key, open_brick_source(scene.volume), nullptr, {}};
    } catch (const std::exception& e) {
      // What is wrong with the file (its size, its header's values) stays in this host's log:
      // the manager, which may be anyone who reached our socket, learns only that it failed.
      spdlog::error("agent: {}", e.what());
      throw Error("volume " + scene.volume.path.string() + ": cannot be read on this agent (its log says why)");
    }
  }
  return opened.volume;
}

// contract §13: levels 1 .. render.lod_max_level of `volume`, reused from `opened` while the
// volume, the level count and the window (float32 levels are per window) stay. Built (or found
// in the cache folder, where local agents build it once under its lock) while a scene or a
// survey loads, off the agent's message loop; it keeps its level 0 alive.
std::shared_ptr<const VolumePyramid> opened_pyramid(OpenedVolume& opened, const Scene& scene,
                                                    const std::shared_ptr<const VolumeSource>& volume,
                                                    const std::string& volume_key, ValueRange window) {
  const int levels = scene.render.lod_max_level;
  PyramidKey key{volume_key, levels, std::nullopt};
  if (volume->info().type == VoxelType::Float32) key.window = window;
  if (!(opened.pyramid_key == key) || !opened.pyramid) {
    struct Held {
      Held(std::shared_ptr<const VolumeSource> b, const VolumeSpec& spec, int levels, ValueRange window)
          : base(std::move(b)), pyramid(spec, *base, levels, window) {}
      std::shared_ptr<const VolumeSource> base;
      VolumePyramid pyramid;
    };
    auto held = std::make_shared<const Held>(volume, scene.volume, levels, window);
    opened.pyramid = std::shared_ptr<const VolumePyramid>(held, &held->pyramid);
    opened.pyramid_key = key;
  }
  return opened.pyramid;
}

}  // namespace

VolumeSurvey survey_volume(const std::string& scene_json, bool want_window, bool want_ranges, bool want_histogram,
                           int levels, OpenedVolume& opened, const std::vector<std::filesystem::path>& roots) {
  const json doc = parse_json_input(scene_json, "survey message");
  const Scene scene = parse_scene(doc, "scene from manager", "/");
  check_volume_access(scene.volume, roots);
  const auto volume = open_for(scene, doc.at("volume").dump(), opened);
  VolumeSurvey out;
  const BrickGrid grid(volume->info().dims, scene.render.brick_size);
  if (want_histogram) {
    BrickSurvey survey = brick_survey(scene.volume, *volume, grid);
    out.histogram = survey.histogram;
    if (want_ranges) out.ranges = std::move(survey.ranges);
  } else if (want_ranges) {
    out.ranges = brick_ranges(scene.volume, *volume, grid);
  }
  // contract §1.1's default window, worked out once for both uses below.
  std::optional<ValueRange> default_w;
  const auto default_of = [&] {
    if (!default_w) default_w = default_window(scene.volume, *volume, out.ranges ? &*out.ranges : nullptr);
    return *default_w;
  };
  if (want_window) out.window = default_of();
  if (levels > 0) {
    // contract §13, §7.1: each level's ranges, on the pyramid the frames will read (the scene's
    // window, else the volume's default, as the manager's frames take it); from the range cache
    // when it holds them, the pyramid opened (or built) only when it does not.
    if (levels > scene.render.lod_max_level)
      throw Error("survey asks for " + std::to_string(levels) + " levels of a scene with render.lod_max_level " +
                  std::to_string(scene.render.lod_max_level));
    const ValueRange window = scene.window ? ValueRange{(*scene.window)[0], (*scene.window)[1]} : default_of();
    std::shared_ptr<const VolumePyramid> pyramid;
    for (int l = 1; l <= levels; ++l)
      out.level_ranges.push_back(
          level_brick_ranges(scene.volume, grid, l, volume->info().type, window, [&]() -> const VolumeSource& {
            if (!pyramid) pyramid = opened_pyramid(opened, scene, volume, doc.at("volume").dump(), window);
            return pyramid->level(l);
          }));
  }
  return out;
}

FrameAssets load_frame_assets(const std::string& scene_json, const std::string& terms_json, OpenedVolume& opened,
                              const std::vector<std::filesystem::path>& roots) {
  const json doc = parse_json_input(scene_json, "scene message");
  const json terms = parse_json_input(terms_json, "scene message (frame terms)");
  FrameAssets a;
  a.scene = parse_scene(doc, "scene from manager", "/");
  a.volume_key = doc.at("volume").dump();
  const FrameTerms t = read_frame_terms(terms);
  a.mode = t.mode;
  a.window = t.window;
  a.info = t.info;
  a.rows = t.rows;
  if (a.mode == BrickDataMode::Shared) {
    check_volume_access(a.scene.volume, roots);
    a.volume = open_for(a.scene, a.volume_key, opened);
    const VolumeInfo& got = a.volume->info();
    if (got.dims != a.info.dims || got.type != a.info.type)
      throw Error("the volume differs from the manager's (dims or type)");
  }
  a.frame.emplace(a.scene, a.info, a.window);
  a.grid.emplace(a.info.dims, a.scene.render.brick_size);
  if (a.scene.render.lod_max_level > 0) {
    // Inline bricks are the manager's reads, and it reads no voxel: it refuses levels there.
    if (a.mode != BrickDataMode::Shared) throw Error("render.lod_max_level: levels of detail need shared brick data");
    a.pyramid = opened_pyramid(opened, a.scene, a.volume, a.volume_key, a.window);
  }
  return a;
}

}  // namespace bc
