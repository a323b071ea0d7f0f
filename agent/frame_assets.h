#pragma once
// What an agent needs to render a frame's bricks: the scene as the manager resolved it (window,
// volume geometry), the volume when bricks are read locally, and the brick grid. The manager
// builds the same FrameSetup from the same scene, so both sides sample identically.
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "host/render/frame_setup.h"
#include "host/volume/brick_grid.h"
#include "host/volume/volume_source.h"

namespace bc {

enum class BrickDataMode { Shared, Inline };  // agents read bricks themselves, or get them with each job

// The second payload frame of the Scene message: how bricks travel, the resolved window and the
// volume's geometry (the agent needs them even when it never opens the volume).
nlohmann::json frame_terms(BrickDataMode mode, const VolumeInfo& info, const ValueRange& window);

struct FrameAssets {
  Scene scene;
  VolumeInfo info;
  ValueRange window;
  BrickDataMode mode = BrickDataMode::Shared;
  std::shared_ptr<const VolumeSource> volume;  // Shared mode only
  std::string volume_key;                      // the scene's volume key, to reuse an open volume
  std::optional<FrameSetup> frame;
  std::optional<BrickGrid> grid;
};

// Parses the two payloads of a Scene message; opens the volume in Shared mode, reusing
// `previous` when its volume is the same. Throws bc::Error.
FrameAssets load_frame_assets(const std::string& scene_json, const std::string& terms_json, const FrameAssets* previous);

}  // namespace bc
