// The agent's survey answer as the manager takes it (host/manager/manager.cpp, handle() and
// on_survey_result()): the multipart message through the real receive() on a ROUTER, then the
// manager's own checks (check_survey_result, host/protocol/survey_check.h), then what the manager
// does with an accepted answer: the window into a FrameSetup, each brick's range into
// brick_is_empty, and the histogram into the default transfer function (contract §2.1), whose
// points must be valid §2 points.
// Input: one byte (bit 0: the manager wants the window, bit 1: the ranges, bits 2-3: brick
// size 2/4/8/16 of a 17^3 volume, bit 4: the histogram, bit 5: with the ranges, those of 2
// pyramid levels), then frames (fuzz_support.h); survey
// id 1 is outstanding.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <span>
#include <stdexcept>

#include "host/error.h"
#include "host/protocol/messages.h"
#include "host/protocol/survey_check.h"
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

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static bc::fuzz::InprocLink link;
  const bool want_window = data[0] & 1, want_ranges = data[0] & 2, want_histogram = data[0] & 16;
  const int want_levels = want_ranges && (data[0] & 32) ? 2 : 0;
  const std::int64_t brick_size = std::int64_t{2} << ((data[0] >> 2) & 3);
  const auto frames = bc::fuzz::split_frames(std::span(data + 1, size - 1), 5);

  proto::Received r = link.deliver(frames, true);
  if (!r.envelope) return 0;  // the manager drops the sender
  const auto* m = std::get_if<proto::SurveyResult>(&r.envelope->message);
  if (!m || m->id != 1) return 0;  // another message, or an answer no longer awaited

  bc::Scene scene = make_scene(brick_size);
  bc::VolumeInfo info;
  info.dims = scene.volume.dims;
  const bc::BrickGrid grid(info.dims, brick_size);
  auto bytes = [](const zmq::message_t& f) { return std::span(static_cast<const std::byte*>(f.data()), f.size()); };
  const proto::SurveyCheck checked = proto::check_survey_result(
      *m, bytes(r.envelope->payload[0]), bytes(r.envelope->payload[1]), bytes(r.envelope->payload[2]),
      {want_window, want_ranges, want_histogram, want_levels}, grid);
  if (!checked.answer) return 0;
  const proto::SurveyAnswer& accepted = *checked.answer;

  // An accepted answer must be usable as the manager uses it.
  if (!want_window) scene.window = std::array<double, 2>{0, 1};
  try {
    const bc::ValueRange window = accepted.window.value_or(bc::ValueRange{0, 1});
    if (accepted.histogram) {
      scene.histogram_tf = bc::HistogramTf{};
      bc::resolve_histogram_tf(scene, *accepted.histogram, window);
      double last = 0;
      for (const bc::TfPoint& p : scene.transfer_function.points()) {
        for (double v : {p.s, p.r, p.g, p.b, p.a})
          if (!(v >= 0 && v <= 1)) throw bc::Error("a default transfer function value outside [0, 1]");
        if (p.s < last) throw bc::Error("default transfer function points out of order");
        last = p.s;
      }
    }
    const bc::FrameSetup frame(scene, info, window);
    if (accepted.ranges)
      for (std::int64_t b = 0; b < grid.brick_count(); ++b)
        (void)bc::brick_is_empty(*accepted.ranges, grid, grid.index(b), frame);
    for (const auto& level : accepted.level_ranges)
      for (std::int64_t b = 0; b < grid.brick_count(); ++b) (void)bc::brick_is_empty(level, grid, grid.index(b), frame);
  } catch (const bc::Error& e) {
    std::fprintf(stderr, "survey result: an accepted answer cannot be used: %s\n", e.what());
    std::abort();
  }
  return 0;
}
