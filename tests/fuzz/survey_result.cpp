// The agent's survey answer as the manager takes it (host/manager/manager.cpp, handle() and
// on_survey_result()): the multipart message through the real receive() on a ROUTER, then the
// manager's checks, then what the manager does with an accepted answer (the window into a
// FrameSetup, each brick's range into brick_is_empty, as it decides which bricks to skip).
// on_survey_result() is private to the manager and needs its socket, so its checks are
// mirrored here: keep them in step with manager.cpp.
// Input: one byte (bit 0: the manager wants the window, bit 1: the ranges, bits 2-3: brick
// size 2/4/8/16 of a 17^3 volume), then frames (fuzz_support.h); survey id 1 is outstanding.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <stdexcept>

#include "host/error.h"
#include "host/protocol/messages.h"
#include "host/render/brick_visibility.h"
#include "host/render/frame_setup.h"
#include "host/scene/scene.h"
#include "host/volume/brick_grid.h"
#include "tests/fuzz/fuzz_support.h"
#include "tests/fuzz/inproc_link.h"

namespace {

namespace proto = bc::protocol;

bc::Scene make_scene(std::int64_t brick_size) {
  bc::Scene s;
  s.volume.kind = bc::VolumeSpec::Kind::Procedural;
  s.volume.procedural = "shepp-logan";
  s.volume.dims = {17, 17, 17};
  s.transfer_function =
      bc::TransferFunction({{0, 0, 0, 0, 0}, {0.3, 0, 0, 0, 0}, {0.5, 1, 1, 1, 0.5}, {1, 1, 1, 1, 1}});
  s.camera.eye = {-40, 8, 8};
  s.camera.target = {8, 8, 8};
  s.camera.up = {0, 0, 1};
  s.image.width = s.image.height = 8;
  s.render.brick_size = brick_size;
  return s;
}

// What on_survey_result() accepts, or nullopt where the manager drops the agent.
struct Accepted {
  std::optional<bc::ValueRange> window;
  std::optional<std::vector<bc::BrickValueRange>> ranges;
};
std::optional<Accepted> manager_checks(const proto::SurveyResult& m, std::vector<zmq::message_t>& payload,
                                       bool want_window, bool want_ranges, const bc::BrickGrid& grid) {
  if (m.has_window != want_window || m.has_ranges != want_ranges) return std::nullopt;
  if (m.has_window && !(std::isfinite(m.lo) && std::isfinite(m.hi) && m.lo <= m.hi)) return std::nullopt;
  Accepted a;
  if (m.has_ranges) {
    if (m.bricks != std::uint64_t(grid.brick_count())) return std::nullopt;
    a.ranges = proto::decode_ranges(payload[0].data(), payload[0].size(), m.bricks);
    if (!a.ranges) return std::nullopt;
    for (const bc::BrickValueRange& r : *a.ranges)
      if (std::isnan(r.lo) || std::isnan(r.hi) || (r.lo <= r.hi && !(std::isfinite(r.lo) && std::isfinite(r.hi))))
        return std::nullopt;
  }
  if (m.has_window) a.window = bc::ValueRange{m.lo, m.hi};
  return a;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static bc::fuzz::InprocLink link;
  const bool want_window = data[0] & 1, want_ranges = data[0] & 2;
  const std::int64_t brick_size = std::int64_t{2} << ((data[0] >> 2) & 3);
  const auto frames = bc::fuzz::split_frames(std::span(data + 1, size - 1), 4);

  proto::Received r = link.deliver(frames, true);
  if (!r.envelope) return 0;  // the manager drops the sender
  const auto* m = std::get_if<proto::SurveyResult>(&r.envelope->message);
  if (!m || m->id != 1) return 0;  // another message, or an answer no longer awaited

  bc::Scene scene = make_scene(brick_size);
  bc::VolumeInfo info;
  info.dims = scene.volume.dims;
  const bc::BrickGrid grid(info.dims, brick_size);
  const auto accepted = manager_checks(*m, r.envelope->payload, want_window, want_ranges, grid);
  if (!accepted) return 0;

  // An accepted answer must be usable as the manager uses it.
  if (!want_window) scene.window = std::array<double, 2>{0, 1};
  try {
    const bc::FrameSetup frame(scene, info, accepted->window.value_or(bc::ValueRange{0, 1}));
    if (accepted->ranges)
      for (std::int64_t b = 0; b < grid.brick_count(); ++b)
        (void)bc::brick_is_empty(*accepted->ranges, grid, grid.index(b), frame);
  } catch (const bc::Error& e) {
    std::fprintf(stderr, "survey result: an accepted answer cannot be used: %s\n", e.what());
    std::abort();
  }
  return 0;
}
