#pragma once
// How an agent opens a scene's volume. A compressed file is decoded whole into memory by its
// source (host/volume/itk_volume_source.h), so an agent reading bricks from it would hold every
// voxel. An agent instead decodes it once into a raw file in its cache ($XDG_CACHE_HOME/brickcast,
// default ~/.cache/brickcast; checked against the file's size and modification time) and reads
// bricks from that with pread: after the one decode it holds only the bricks it renders (its
// brick cache), and a later run on the same host skips the decode. Where no cache folder can be
// written, the decoded volume stays in memory as before.
#include <memory>

#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"

namespace bc {

std::shared_ptr<const VolumeSource> open_agent_volume(const VolumeSpec& spec);

}  // namespace bc
