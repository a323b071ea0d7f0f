#pragma once
// How a process that reads bricks opens a scene's volume (an agent; the manager in Inline mode).
// A compressed file is decoded whole into memory by its source (host/volume/itk_volume_source.h),
// so reading bricks from it would hold every voxel. Instead it is decoded once into a raw file in its cache
// ($XDG_CACHE_HOME/brickcast, default ~/.cache/brickcast; checked against the file's size and modification time) and
// reads bricks from that with pread: after the one decode the process holds only the bricks it reads (an agent: its
// brick cache), and a later run on the same host skips the decode. Where no cache folder can be written, the decoded
// volume stays in memory as before.
#include <filesystem>
#include <memory>
#include <optional>

#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"

namespace bc {

std::shared_ptr<const VolumeSource> open_brick_source(const VolumeSpec& spec);

// The decoded copy of the spec's file that open_brick_source would use, if one is there and
// matches (for `brickcast info`); nothing is decoded or written.
std::optional<std::filesystem::path> existing_decoded_copy(const VolumeSpec& spec);

}  // namespace bc
