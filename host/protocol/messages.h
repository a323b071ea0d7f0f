#pragma once
// The manager–agent protocol, version 3 (docs/protocol.md). Each message is a ZeroMQ multipart
// message: one fixed little-endian header frame (decoded here, size checked exactly), then the
// payload frames its type defines. Decoding never trusts a length: a frame whose size does not
// match its type is refused with a message saying why.
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "host/frame/brick_runs.h"
#include "host/render/tile.h"
#include "host/volume/brick_ranges.h"

namespace bc::protocol {

constexpr std::uint32_t kMagic = 0x54534342;  // "BCST"
// 2: tiles carry the agent's set-up and read figures; 3: a job names a run of bricks (contract §5.2).
constexpr std::uint16_t kVersion = 4;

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
static_assert(kMaxRunLength <= 64, "a job's skip mask has one bit a brick of its run (contract §5.2)");

// manager -> agent: render a run of bricks (contract §5.2; one brick when run_length is 1) and
// composite them into one tile. `brick` is the run's first brick (the lowest index on
// run_axis), the run the next run_length bricks along run_axis; bit i of `skip` set: brick
// i of the run has nothing to render (offscreen or empty, contract §7), so it is not rendered.
// `rect` is the union of the footprints of the bricks rendered. Payload frames, in order:
// alpha_in (rect float32s) when has_alpha; the voxels of the bricks rendered (BrickGrid::points,
// volume type, one after the other in the order of the run's axis) when inline_voxels.
struct Job {
  std::uint32_t frame = 0;
  std::uint32_t brick = 0;
  std::uint16_t attempt = 0;
  bool has_alpha = false;
  bool inline_voxels = false;
  TileRect rect;
  std::uint8_t run_axis = 0;
  std::uint16_t run_length = 1;
  std::uint64_t skip = 0;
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
  // The agent's per-frame fixed cost (its scene's set-up, the renderer's begin_frame), told
  // with the first tile of the frame that paid it; 0 on the others.
  std::uint32_t setup_us = 0;
  std::uint32_t load_us = 0;        // reading the job's bricks' voxels (0: it held them)
  std::uint64_t read_bytes = 0;     // voxel bytes read from the volume for the job (0: held or inline)
  std::uint16_t bricks_read = 0;    // the job's bricks it read (did not hold)
  std::uint16_t bricks_opaque = 0;  // the run's bricks it skipped as opaque (contract §7.2)
};
struct Heartbeat {};
// manager -> agent: drop this job (another copy won, or the frame is over).
struct Cancel {
  std::uint32_t frame = 0;
  std::uint32_t brick = 0;
  std::uint16_t attempt = 0;
};
struct Bye {};
// manager -> agent: the facts about the volume that need its voxels, which the manager never
// reads (contract §1 default window, per-brick value ranges for skipping). Payload frame: the scene
// JSON (the volume key and render.brick_size say which volume and bricks).
struct Survey {
  static constexpr std::uint8_t kMaxLevels = 30;  // render.lod_max_level's range
  std::uint32_t id = 0;
  bool want_window = false;
  bool want_ranges = false;
  bool want_histogram = false;  // contract §2.1: the scene's transfer function comes from it
  std::uint8_t levels = 0;      // contract §13: also the ranges of pyramid levels 1 .. levels
};
// agent -> manager: the answer. Payload frames: `bricks` ranges of kRangeBytes each
// (encode_ranges) when has_ranges, else empty; the histogram (kHistogramBytes, encode_histogram)
// when has_histogram, else empty; `levels` x `bricks` ranges, level 1 first, else empty.
struct SurveyResult {
  std::uint32_t id = 0;
  bool has_window = false;
  bool has_ranges = false;
  bool has_histogram = false;
  double lo = 0, hi = 0;  // the window, when has_window
  std::uint32_t bricks = 0;
  std::uint8_t levels = 0;
};
// agent -> manager: the job (or, with brick = kSceneFailure, the scene; kSurveyFailure, the
// survey `frame`) could not be done. Payload frame: the error message.
struct Failed {
  static constexpr std::uint32_t kSceneFailure = 0xffffffffu;
  static constexpr std::uint32_t kSurveyFailure = 0xfffffffeu;
  std::uint32_t frame = 0;
  std::uint32_t brick = 0;
  std::uint16_t attempt = 0;
};

using Message =
    std::variant<Hello, Scene, SceneReady, Job, TileResult, Heartbeat, Cancel, Bye, Failed, Survey, SurveyResult>;

std::vector<std::byte> encode(const Message& m);

struct Decoded {
  std::optional<Message> message;
  std::string error;  // why the frame was refused, when message is empty
};
Decoded decode(const void* data, std::size_t size);

// How many payload frames follow a header of this message (exactly that many are accepted).
std::size_t payload_frames(const Message& m);

const char* type_name(const Message& m);

// Brick value ranges on the wire: f64 lo, f64 hi, u8 flags (1: +Inf, 2: -Inf) each.
constexpr std::size_t kRangeBytes = 17;
std::vector<std::byte> encode_ranges(const std::vector<BrickValueRange>& ranges);
// Empty when `size` is not count * kRangeBytes or a flag byte has unknown bits.
std::optional<std::vector<BrickValueRange>> decode_ranges(const void* data, std::size_t size, std::size_t count);

// The value histogram on the wire: f64 lo, f64 hi, then kHistogramBins u64 counts.
constexpr std::size_t kHistogramBytes = 16 + 8 * std::size_t(kHistogramBins);
std::vector<std::byte> encode_histogram(const ValueHistogram& h);
// Empty when `size` is not kHistogramBytes (the values are checked by check_survey_result).
std::optional<ValueHistogram> decode_histogram(const void* data, std::size_t size);

}  // namespace bc::protocol
