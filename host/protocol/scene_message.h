#pragma once
// The payload of the Scene and Survey messages (docs/protocol.md): the scene as agents receive
// it, every key explicit and volume paths absolute, and the frame terms that the manager has
// resolved (how bricks travel, the window, the volume's geometry, a stripe's rows). One writer
// and one reader for each, so that what the manager writes is what the agent reads.
#include <optional>

#include <nlohmann/json.hpp>

#include "host/frame/stripes.h"
#include "host/scene/scene.h"
#include "host/volume/value_range.h"
#include "host/volume/volume_info.h"

namespace bc {

enum class BrickDataMode { Shared, Inline };  // agents read bricks themselves, or get them with each job

// Every scene key, explicit: parse_scene(scene_document(s)) gives `s` back.
nlohmann::json scene_document(const Scene& scene);

struct FrameTerms {
  BrickDataMode mode = BrickDataMode::Shared;
  ValueRange window;
  VolumeInfo info;             // dims, spacing, origin, type
  std::optional<Stripe> rows;  // a striped frame's rows
};

nlohmann::json write_frame_terms(const FrameTerms& terms);
// Throws bc::Error naming the field at fault.
FrameTerms read_frame_terms(const nlohmann::json& doc);

}  // namespace bc
