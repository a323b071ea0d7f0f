#pragma once
// What an agent needs to render a frame's bricks: the scene as the manager resolved it (window,
// volume geometry), the volume when bricks are read locally, and the brick grid. The manager
// builds the same FrameSetup from the same scene, so both sides sample identically.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "host/frame/brick_runs.h"
#include "host/frame/stripes.h"
#include "host/protocol/messages.h"
#include "host/protocol/scene_message.h"
#include "host/render/frame_setup.h"
#include "host/volume/brick_grid.h"
#include "host/volume/brick_ranges.h"
#include "host/volume/volume_pyramid.h"
#include "host/volume/volume_source.h"

namespace bc {

struct FrameAssets {
  Scene scene;
  VolumeInfo info;
  ValueRange window;
  BrickDataMode mode = BrickDataMode::Shared;
  std::shared_ptr<const VolumeSource> volume;  // Shared mode only
  // contract §13: levels 1 .. render.lod_max_level of `volume` (Shared mode, levels asked for);
  // each brick's level is brick_lod_level's, which the agent works out as the manager does.
  std::shared_ptr<const VolumePyramid> pyramid;
  std::string volume_key;  // the scene's volume key, to reuse an open volume
  std::optional<FrameSetup> frame;
  std::optional<BrickGrid> grid;
  std::optional<Stripe> rows;  // a striped frame's rows
  double load_seconds = 0;     // loading these assets: part of the agent's per-frame fixed cost
};

// What a pyramid was built for (contract §13), compared exactly: the scene's volume key, the
// level count and, for float32 only, the window (its infinities take the window's ends before
// filtering; integer levels do not depend on it).
struct PyramidKey {
  std::string volume_key;
  int levels = 0;
  std::optional<ValueRange> window;
  bool operator==(const PyramidKey& o) const {
    return volume_key == o.volume_key && levels == o.levels && window.has_value() == o.window.has_value() &&
           (!window || (window->lo == o.window->lo && window->hi == o.window->hi));
  }
};

// A volume the agent has open and the scene key it was opened for: reused while the key stays.
struct OpenedVolume {
  std::string key;
  std::shared_ptr<const VolumeSource> volume;
  // Its pyramid, reused while its key stays.
  std::shared_ptr<const VolumePyramid> pyramid;
  PyramidKey pyramid_key;
};

// Parses the two payloads of a Scene message; opens the volume in Shared mode, reusing
// `opened` when its volume is the same (and leaving the one it opened there). Throws bc::Error.
// `roots`: the folders a Shared-mode volume may lie in (agent_process.h); a path outside them, or
// a link that leads outside, is refused.
FrameAssets load_frame_assets(const std::string& scene_json, const std::string& terms_json, OpenedVolume& opened,
                              const std::vector<std::filesystem::path>& roots);

// Throws bc::Error when the scene's volume file lies outside every root (procedural: never).
void check_volume_access(const VolumeSpec& spec, const std::vector<std::filesystem::path>& roots);

// The bricks a job asks for (contract §5.2): its run's bricks front to back, less those its skip
// mask names, each with its footprint (clipped to the stripe). The job's run must lie in the grid.
std::vector<RunBrick> job_bricks(const FrameAssets& assets, const protocol::Job& job);

// Why a job cannot be rendered with these assets (empty: it can): every field checked as
// strictly as the manager checks tiles. The run must lie in the grid, every brick it renders
// have a footprint, the rect be their union (one brick: its own footprint, clipped to the
// stripe), the payloads exactly their sizes, alpha values finite in [0, 1].
std::string check_job(const FrameAssets& assets, const protocol::Job& job, const void* alpha, std::size_t alpha_bytes,
                      std::size_t voxel_bytes);

// What a Survey message asks for, from the agent's own reading of the volume (the manager never
// reads voxels): the contract §1 default window and the value range of every brick of
// render.brick_size (brick_ranges.h: cached beside the file, so a later survey is a file read).

// The value histogram (contract §2.1) comes from the same pass and cache as the ranges.
// With `levels` > 0 (contract §13), also each brick's ranges at pyramid levels 1 .. levels, cached
// beside the level-0 ones (level_brick_ranges): the pyramid is opened only when they miss.
struct VolumeSurvey {
  std::optional<ValueRange> window;
  std::optional<std::vector<BrickValueRange>> ranges;
  std::optional<ValueHistogram> histogram;
  std::vector<std::vector<BrickValueRange>> level_ranges;  // [l - 1]: level l
};
VolumeSurvey survey_volume(const std::string& scene_json, bool want_window, bool want_ranges, bool want_histogram,
                           int levels, OpenedVolume& opened, const std::vector<std::filesystem::path>& roots);

}  // namespace bc
