// Protocol decoding, both directions (docs/protocol.md): the header frame through decode(), the
// whole multipart message through the real receive() on a ROUTER (what agents send the
// manager) or a DEALER (what the manager sends agents), and every payload frame through
// decode_ranges(). Input: one byte (bit 0: to the manager), then frames (fuzz_support.h).
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "host/protocol/messages.h"
#include "host/protocol/zmq_transport.h"
#include "tests/fuzz/fuzz_support.h"
#include "tests/fuzz/inproc_link.h"

namespace {

namespace proto = bc::protocol;

[[noreturn]] void broken(const char* what) {
  std::fprintf(stderr, "protocol invariant broken: %s\n", what);
  std::abort();
}

std::vector<std::byte> bytes_of(std::span<const std::uint8_t> s) {
  std::vector<std::byte> v(s.size());
  if (!s.empty()) std::memcpy(v.data(), s.data(), s.size());
  return v;
}

// decode() is exact: a header it accepts is the encoding of what it returns, byte for byte,
// except the tile's pad byte, which it reads and ignores.
void check_round_trip(std::span<const std::uint8_t> frame, const proto::Message& m) {
  std::vector<std::byte> again = proto::encode(m);
  std::vector<std::byte> original = bytes_of(frame);
  if (again.size() != original.size()) broken("re-encoded header has another size");
  if (std::holds_alternative<proto::TileResult>(m))
    again[19] = original[19];  // magic 4, version 2, type 2, frame, brick, attempt, format
  if (again != original) broken("re-encoded header differs");
  // The transport keeps at most kMaxFrames of a message, its header included.
  if (proto::payload_frames(m) > proto::kMaxFrames - 1) broken("more payload frames than the transport keeps");
  if (!proto::type_name(m)) broken("no type name");
}

void check_ranges(std::span<const std::uint8_t> payload, std::size_t count) {
  const auto ranges = proto::decode_ranges(payload.data(), payload.size(), count);
  if (!ranges) return;
  if (ranges->size() != count) broken("decode_ranges gave another count");
  if (proto::encode_ranges(*ranges) != bytes_of(payload)) broken("re-encoded ranges differ");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static bc::fuzz::InprocLink link;
  const bool to_manager = data[0] & 1;
  const auto frames = bc::fuzz::split_frames(std::span(data + 1, size - 1), 6);

  const proto::Decoded d = proto::decode(frames[0].data(), frames[0].size());
  if (d.message)
    check_round_trip(frames[0], *d.message);
  else if (d.error.empty())
    broken("refused header without a reason");

  const proto::Received r = link.deliver(frames, to_manager);
  if (to_manager && r.routing_id != "agent-0") broken("routing id lost");
  if (r.envelope) {
    if (!d.message) broken("receive() accepted a header decode() refuses");
    if (proto::encode(r.envelope->message) != proto::encode(*d.message)) broken("receive() decoded another message");
    if (r.envelope->payload.size() != proto::payload_frames(r.envelope->message))
      broken("wrong payload frame count accepted");
    if (r.envelope->payload.size() != frames.size() - 1) broken("payload frames lost");
  } else if (r.error.empty()) {
    broken("refused message without a reason");
  } else if (d.message && proto::payload_frames(*d.message) == frames.size() - 1) {
    broken("receive() refused a well-formed message");
  }

  for (std::size_t i = 1; i < frames.size(); ++i) {
    check_ranges(frames[i], frames[i].size() / proto::kRangeBytes);
    // A histogram frame (contract §2.1) decodes only at its exact size, and back to its bytes.
    if (const auto h = proto::decode_histogram(frames[i].data(), frames[i].size()))
      if (proto::encode_histogram(*h) != bytes_of(frames[i])) broken("a histogram does not encode back to its bytes");
    if (d.message)
      if (const auto* s = std::get_if<proto::SurveyResult>(&*d.message)) check_ranges(frames[i], s->bricks);
  }
  return 0;
}
