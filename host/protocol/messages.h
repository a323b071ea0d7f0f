#pragma once
// The manager–agent protocol, version 1 (docs/protocol.md). Each message is a ZeroMQ multipart
// message: one fixed little-endian header frame (decoded here, size checked exactly), then the
// payload frames its type defines. Decoding never trusts a length: a frame whose size does not
// match its type is refused with a message saying why.
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "host/render/tile.h"

namespace bc::protocol {

constexpr std::uint32_t kMagic = 0x54534342;  // "BCST"
constexpr std::uint16_t kVersion = 1;

enum class AgentKind : std::uint8_t { Cpu = 0, Vulkan = 1 };

// agent -> manager: who I am. Payload: none (the device name is in the header frame's tail).
struct Hello {
  AgentKind kind = AgentKind::Cpu;
  std::uint16_t threads = 1;
  std::uint16_t inflight = 1;
  std::uint32_t pid = 0;  // the agent's process id on its host, for operators' logs
  std::string device;     // at most 255 bytes
};
// manager -> agent: the frame's scene. Payload frame: the scene JSON (volume paths absolute),
// plus a second frame "inline" or "shared" (how brick voxels reach the agent).
struct Scene {
  std::uint32_t frame = 0;
};
// agent -> manager: the scene of `frame` is loaded; jobs may come.
struct SceneReady {
  std::uint32_t frame = 0;
};
// manager -> agent: render a brick. Payload frames, in order: alpha_in (rect float32s) when
// has_alpha; the brick's voxels (BrickGrid::points, volume type) when inline_voxels.
struct Job {
  std::uint32_t frame = 0;
  std::uint32_t brick = 0;
  std::uint16_t attempt = 0;
  bool has_alpha = false;
  bool inline_voxels = false;
  TileRect rect;
};
// agent -> manager: a rendered tile. Payload frame: the pixels (rect x bytes_per_pixel(format)).
struct TileResult {
  std::uint32_t frame = 0;
  std::uint32_t brick = 0;
  std::uint16_t attempt = 0;
  TileFormat format = TileFormat::RGBA32F;
  TileRect rect;
  std::uint64_t samples = 0;
  std::uint32_t render_us = 0;
};
struct Heartbeat {};
// manager -> agent: drop this job (another copy won, or the frame is over).
struct Cancel {
  std::uint32_t frame = 0;
  std::uint32_t brick = 0;
  std::uint16_t attempt = 0;
};
struct Bye {};
// agent -> manager: the job (or, with brick = kNoBrick, the scene) could not be rendered.
// Payload frame: the error message.
struct Failed {
  static constexpr std::uint32_t kSceneFailure = 0xffffffffu;
  std::uint32_t frame = 0;
  std::uint32_t brick = 0;
  std::uint16_t attempt = 0;
};

using Message = std::variant<Hello, Scene, SceneReady, Job, TileResult, Heartbeat, Cancel, Bye, Failed>;

std::vector<std::byte> encode(const Message& m);

struct Decoded {
  std::optional<Message> message;
  std::string error;  // why the frame was refused, when message is empty
};
Decoded decode(const void* data, std::size_t size);

// How many payload frames follow a header of this message (exactly that many are accepted).
std::size_t payload_frames(const Message& m);

const char* type_name(const Message& m);

}  // namespace bc::protocol
