// Protocol decoding (docs/protocol.md): every message type round-trips, and every header that
// is not exactly its type's size, version or values is refused with the reason.
#include <gtest/gtest.h>

#include <string>

#include "host/protocol/messages.h"

namespace bc::protocol {
namespace {

std::vector<Message> one_of_each() {
  Hello h;
  h.kind = AgentKind::Vulkan;
  h.threads = 3;
  h.inflight = 2;
  h.pid = 77;
  h.device = "llvmpipe";
  Job j;
  j.frame = 4;
  j.brick = 9;
  j.attempt = 2;
  j.has_alpha = true;
  j.rect = {1, 2, 3, 4};
  j.run_axis = 2;
  j.run_length = 4;
  j.skip = 0b0101;
  TileResult t;
  t.frame = 4;
  t.brick = 9;
  t.attempt = 2;
  t.format = TileFormat::RGBA8;
  t.rect = {1, 2, 3, 4};
  t.samples = 123456789;
  t.render_us = 42;
  t.setup_us = 7;
  t.load_us = 3;
  t.read_bytes = 287496;
  t.bricks_read = 3;
  t.bricks_opaque = 1;
  SurveyResult r;
  r.id = 5;
  r.has_window = true;
  r.lo = -1;
  r.hi = 2;
  r.levels = 2;
  Survey survey{5, true, true};
  survey.levels = 2;
  return {h, Scene{3}, SceneReady{3}, j, t, Heartbeat{}, Cancel{4, 9, 2}, Bye{}, Failed{4, 9, 2}, survey, r};
}

TEST(Messages, EveryTypeRoundTripsByteForByte) {
  const auto all = one_of_each();
  ASSERT_EQ(all.size(), std::variant_size_v<Message>);
  for (const Message& m : all) {
    const auto bytes = encode(m);
    const Decoded d = decode(bytes.data(), bytes.size());
    ASSERT_TRUE(d.message) << type_name(m) << ": " << d.error;
    EXPECT_EQ(d.message->index(), m.index());
    EXPECT_EQ(encode(*d.message), bytes) << type_name(m);
  }
}

TEST(Messages, EveryTruncationAndEveryExtraByteIsRefused) {
  for (const Message& m : one_of_each()) {
    auto bytes = encode(m);
    for (std::size_t n = 0; n < bytes.size(); ++n)
      EXPECT_FALSE(decode(bytes.data(), n).message) << type_name(m) << " cut to " << n << " bytes";
    bytes.push_back(std::byte{0});
    const Decoded d = decode(bytes.data(), bytes.size());
    EXPECT_FALSE(d.message) << type_name(m);
    EXPECT_NE(d.error.find("trailing bytes"), std::string::npos) << d.error;
  }
}

TEST(Messages, BadMagicVersionTypeAndFieldValuesAreRefusedWithTheReason) {
  auto bytes = encode(Heartbeat{});
  auto with = [&](std::size_t at, std::byte b) {
    auto copy = bytes;
    copy[at] = b;
    return decode(copy.data(), copy.size()).error;
  };
  EXPECT_EQ(with(0, std::byte{0}), "bad magic");
  EXPECT_EQ(with(4, std::byte{9}), "protocol version 9 (this side speaks " + std::to_string(kVersion) + ")");
  EXPECT_EQ(with(6, std::byte{99}), "unknown message type 99");
  Hello h;
  h.inflight = 0;  // a hello with no job slot
  const auto hb = encode(h);
  EXPECT_FALSE(decode(hb.data(), hb.size()).message);
  EXPECT_EQ(decode(hb.data(), hb.size()).error, "hello in-flight limit 0");
  TileResult t;
  auto tb = encode(t);
  tb[8 + 10] = std::byte{3};  // tile format 3 does not exist
  EXPECT_FALSE(decode(tb.data(), tb.size()).message);
  EXPECT_EQ(decode(tb.data(), tb.size()).error, "tile format 3 unknown");
  auto jb = encode(Job{});
  jb[8 + 10] = std::byte{2};  // has_alpha is a flag
  EXPECT_EQ(decode(jb.data(), jb.size()).error, "job has_alpha is 2, not 0 or 1");
  Survey many{1, false, true};
  many.levels = 31;  // contract §13: render.lod_max_level is at most 30
  const auto sb = encode(many);
  EXPECT_EQ(decode(sb.data(), sb.size()).error, "survey levels 31 > 30");
  Survey bare{1, true, false};
  bare.levels = 1;  // level ranges come with the ranges
  const auto bb = encode(bare);
  EXPECT_EQ(decode(bb.data(), bb.size()).error, "survey levels without want_ranges");
}

TEST(Messages, AJobWhoseRunIsNoRunIsRefusedWithTheReason) {
  // contract §5.2: a run lies on axis 0..2, holds 1..64 bricks, and its skip mask names only
  // bricks of the run and not all of them (a job with nothing to render is never sent).
  auto refused = [](auto change) {
    Job j;
    change(j);
    const auto bytes = encode(j);
    const Decoded d = decode(bytes.data(), bytes.size());
    return d.message ? std::string("(accepted)") : d.error;
  };
  EXPECT_EQ(refused([](Job& j) { j.run_axis = 3; }), "job run axis 3 is not 0, 1 or 2");
  EXPECT_EQ(refused([](Job& j) { j.run_length = 0; }), "job run length 0 is not in 1..64");
  EXPECT_EQ(refused([](Job& j) { j.run_length = 65; }), "job run length 65 is not in 1..64");
  EXPECT_EQ(refused([](Job& j) { j.run_length = 0xffff; }), "job run length 65535 is not in 1..64");
  EXPECT_EQ(refused([](Job& j) { j.run_length = 4, j.skip = 0b10000; }),
            "job skip mask names bricks beyond the run's 4");
  EXPECT_EQ(refused([](Job& j) { j.run_length = 4, j.skip = 0b1111; }), "job skips every brick of its run");
  EXPECT_EQ(refused([](Job& j) { j.run_length = 64, j.skip = ~std::uint64_t(0); }), "job skips every brick of its run");
  EXPECT_EQ(refused([](Job& j) { j.run_length = 64, j.skip = ~std::uint64_t(0) >> 1; }), "(accepted)");
  EXPECT_EQ(refused([](Job& j) { j.run_length = 1; }), "(accepted)");
}

TEST(Messages, TileWithANonzeroPadByteIsRefusedWithTheReason) {
  // docs/protocol.md: the byte after the tile's format is 0; a peer's message that is not
  // exactly as specified is refused.
  TileResult t;
  t.rect = {1, 2, 3, 4};
  auto bytes = encode(t);
  ASSERT_EQ(bytes[8 + 11], std::byte{0});
  for (const std::byte pad : {std::byte{1}, std::byte{0x80}, std::byte{0xff}}) {
    bytes[8 + 11] = pad;
    const Decoded d = decode(bytes.data(), bytes.size());
    EXPECT_FALSE(d.message) << "pad " << int(pad);
    EXPECT_EQ(d.error, "tile pad byte is " + std::to_string(int(pad)) + ", not 0");
  }
}

TEST(Messages, PayloadFrameCountsAreFixedByTheHeader) {
  Job j;
  EXPECT_EQ(payload_frames(j), 0u);
  j.has_alpha = j.inline_voxels = true;
  EXPECT_EQ(payload_frames(j), 2u);
  EXPECT_EQ(payload_frames(Scene{}), 2u);
  EXPECT_EQ(payload_frames(TileResult{}), 1u);
  EXPECT_EQ(payload_frames(Heartbeat{}), 0u);
}

TEST(Messages, BrickRangesDecodeOnlyAtTheirExactSizeAndFlags) {
  std::vector<BrickValueRange> r{{0, 1, false, false}, {2, 3, true, true}};
  auto bytes = encode_ranges(r);
  const auto back = decode_ranges(bytes.data(), bytes.size(), 2);
  ASSERT_TRUE(back);
  EXPECT_TRUE((*back)[1].pos_inf && (*back)[1].neg_inf);
  EXPECT_FALSE(decode_ranges(bytes.data(), bytes.size() - 1, 2));
  EXPECT_FALSE(decode_ranges(bytes.data(), bytes.size(), 3));
  EXPECT_FALSE(decode_ranges(bytes.data(), bytes.size(), std::size_t(-1) / 2));
  bytes[kRangeBytes - 1] = std::byte{4};  // an unknown flag bit
  EXPECT_FALSE(decode_ranges(bytes.data(), bytes.size(), 2));
}

}  // namespace
}  // namespace bc::protocol
