#include "host/protocol/messages.h"

#include <string>
#include <utility>

#include "host/protocol/wire.h"

namespace bc::protocol {

namespace {

enum class Type : std::uint16_t {
  Hello = 1,
  Scene,
  SceneReady,
  Job,
  Tile,
  Heartbeat,
  Cancel,
  Bye,
  Failed,
  Survey,
  SurveyResult
};

template <typename T>
constexpr Type type_of();
template <>
constexpr Type type_of<Hello>() {
  return Type::Hello;
}
template <>
constexpr Type type_of<Scene>() {
  return Type::Scene;
}
template <>
constexpr Type type_of<SceneReady>() {
  return Type::SceneReady;
}
template <>
constexpr Type type_of<Job>() {
  return Type::Job;
}
template <>
constexpr Type type_of<TileResult>() {
  return Type::Tile;
}
template <>
constexpr Type type_of<Heartbeat>() {
  return Type::Heartbeat;
}
template <>
constexpr Type type_of<Cancel>() {
  return Type::Cancel;
}
template <>
constexpr Type type_of<Bye>() {
  return Type::Bye;
}
template <>
constexpr Type type_of<Failed>() {
  return Type::Failed;
}
template <>
constexpr Type type_of<Survey>() {
  return Type::Survey;
}
template <>
constexpr Type type_of<SurveyResult>() {
  return Type::SurveyResult;
}

void put_rect(wire::Writer& w, const TileRect& r) {
  w.put<std::int32_t>(r.x).put<std::int32_t>(r.y).put<std::int32_t>(r.width).put<std::int32_t>(r.height);
}
bool get_rect(wire::Reader& r, TileRect& t) { return r.get(t.x) && r.get(t.y) && r.get(t.width) && r.get(t.height); }

void body(wire::Writer& w, const Hello& m) {
  w.put<std::uint8_t>(static_cast<std::uint8_t>(m.kind)).put(m.threads).put(m.inflight).put(m.pid);
  const std::size_t n = std::min<std::size_t>(m.device.size(), 255);
  w.put<std::uint8_t>(static_cast<std::uint8_t>(n));
  for (std::size_t i = 0; i < n; ++i) w.put<std::uint8_t>(static_cast<std::uint8_t>(m.device[i]));
}
void body(wire::Writer& w, const Scene& m) { w.put(m.frame); }
void body(wire::Writer& w, const SceneReady& m) { w.put(m.frame); }
void body(wire::Writer& w, const Job& m) {
  w.put(m.frame).put(m.brick).put(m.attempt);
  w.put<std::uint8_t>(m.has_alpha ? 1 : 0).put<std::uint8_t>(m.inline_voxels ? 1 : 0);
  put_rect(w, m.rect);
  w.put(m.run_axis).put(m.run_length).put(m.skip);
}
void body(wire::Writer& w, const TileResult& m) {
  w.put(m.frame)
      .put(m.brick)
      .put(m.attempt)
      .put<std::uint8_t>(static_cast<std::uint8_t>(m.format))
      .put<std::uint8_t>(0);
  put_rect(w, m.rect);
  w.put(m.samples)
      .put(m.render_us)
      .put(m.setup_us)
      .put(m.load_us)
      .put(m.read_bytes)
      .put(m.bricks_read)
      .put(m.bricks_opaque);
}
void body(wire::Writer&, const Heartbeat&) {}
void body(wire::Writer& w, const Cancel& m) { w.put(m.frame).put(m.brick).put(m.attempt); }
void body(wire::Writer&, const Bye&) {}
void body(wire::Writer& w, const Failed& m) { w.put(m.frame).put(m.brick).put(m.attempt); }
void body(wire::Writer& w, const Survey& m) {
  w.put(m.id).put<std::uint8_t>(m.want_window ? 1 : 0).put<std::uint8_t>(m.want_ranges ? 1 : 0);
  w.put<std::uint8_t>(m.want_histogram ? 1 : 0).put(m.levels);
}
void body(wire::Writer& w, const SurveyResult& m) {
  w.put(m.id).put<std::uint8_t>(m.has_window ? 1 : 0).put<std::uint8_t>(m.has_ranges ? 1 : 0);
  w.put<std::uint8_t>(m.has_histogram ? 1 : 0);
  w.put(m.lo).put(m.hi).put(m.bricks).put(m.levels);
}

// Each read_body reads its type's fields (false when the header is short) and checks their
// values, saying in `why` which one is not as docs/protocol.md specifies.
bool refuse(std::string& why, std::string reason) {
  why = std::move(reason);
  return false;
}
bool read_body(wire::Reader& r, Hello& m, std::string& why) {
  std::uint8_t kind = 0, n = 0;
  if (!(r.get(kind) && r.get(m.threads) && r.get(m.inflight) && r.get(m.pid) && r.get(n))) return false;
  if (kind > 1) return refuse(why, "hello agent kind " + std::to_string(kind) + " unknown");
  m.kind = static_cast<AgentKind>(kind);
  m.device.resize(n);
  for (auto& c : m.device) {
    std::uint8_t b = 0;
    if (!r.get(b)) return false;
    c = static_cast<char>(b);
  }
  if (m.inflight < 1) return refuse(why, "hello in-flight limit 0");
  return true;
}
bool read_body(wire::Reader& r, Scene& m, std::string&) { return r.get(m.frame); }
bool read_body(wire::Reader& r, SceneReady& m, std::string&) { return r.get(m.frame); }
// A u8 that is a flag: 0 or 1, nothing else.
bool flag(std::uint8_t v, const char* name, std::string& why) {
  return v <= 1 || refuse(why, std::string(name) + " is " + std::to_string(v) + ", not 0 or 1");
}
bool read_body(wire::Reader& r, Job& m, std::string& why) {
  std::uint8_t a = 0, v = 0;
  if (!(r.get(m.frame) && r.get(m.brick) && r.get(m.attempt) && r.get(a) && r.get(v) && get_rect(r, m.rect) &&
        r.get(m.run_axis) && r.get(m.run_length) && r.get(m.skip)))
    return false;
  m.has_alpha = a != 0;
  m.inline_voxels = v != 0;
  if (!(flag(a, "job has_alpha", why) && flag(v, "job inline_voxels", why))) return false;
  // contract §5.2: what a run is without the grid; whether it lies in the grid is the agent's check.
  if (m.run_axis > 2) return refuse(why, "job run axis " + std::to_string(m.run_axis) + " is not 0, 1 or 2");
  if (m.run_length < 1 || m.run_length > std::uint16_t(kMaxRunLength))
    return refuse(why,
                  "job run length " + std::to_string(m.run_length) + " is not in 1.." + std::to_string(kMaxRunLength));
  const std::uint64_t all = m.run_length >= 64 ? ~std::uint64_t(0) : (std::uint64_t(1) << m.run_length) - 1;
  if (m.skip & ~all) return refuse(why, "job skip mask names bricks beyond the run's " + std::to_string(m.run_length));
  if (m.skip == all) return refuse(why, "job skips every brick of its run");
  return true;
}
bool read_body(wire::Reader& r, TileResult& m, std::string& why) {
  std::uint8_t format = 0, pad = 0;
  if (!(r.get(m.frame) && r.get(m.brick) && r.get(m.attempt) && r.get(format) && r.get(pad) && get_rect(r, m.rect) &&
        r.get(m.samples) && r.get(m.render_us) && r.get(m.setup_us) && r.get(m.load_us) && r.get(m.read_bytes) &&
        r.get(m.bricks_read) && r.get(m.bricks_opaque)))
    return false;
  if (format > 2) return refuse(why, "tile format " + std::to_string(format) + " unknown");
  if (pad != 0) return refuse(why, "tile pad byte is " + std::to_string(pad) + ", not 0");
  m.format = static_cast<TileFormat>(format);
  return true;
}
bool read_body(wire::Reader&, Heartbeat&, std::string&) { return true; }
bool read_body(wire::Reader& r, Cancel& m, std::string&) {
  return r.get(m.frame) && r.get(m.brick) && r.get(m.attempt);
}
bool read_body(wire::Reader&, Bye&, std::string&) { return true; }
bool read_body(wire::Reader& r, Failed& m, std::string&) {
  return r.get(m.frame) && r.get(m.brick) && r.get(m.attempt);
}
bool read_body(wire::Reader& r, Survey& m, std::string& why) {
  std::uint8_t w = 0, g = 0, h = 0;
  if (!(r.get(m.id) && r.get(w) && r.get(g) && r.get(h) && r.get(m.levels))) return false;
  m.want_window = w != 0;
  m.want_ranges = g != 0;
  m.want_histogram = h != 0;
  if (m.levels > Survey::kMaxLevels)
    return refuse(why, "survey levels " + std::to_string(m.levels) + " > " + std::to_string(Survey::kMaxLevels));
  if (m.levels > 0 && !m.want_ranges) return refuse(why, "survey levels without want_ranges");
  return flag(w, "survey want_window", why) && flag(g, "survey want_ranges", why) &&
         flag(h, "survey want_histogram", why);
}
bool read_body(wire::Reader& r, SurveyResult& m, std::string& why) {
  std::uint8_t w = 0, g = 0, h = 0;
  if (!(r.get(m.id) && r.get(w) && r.get(g) && r.get(h) && r.get(m.lo) && r.get(m.hi) && r.get(m.bricks) &&
        r.get(m.levels)))
    return false;
  if (m.levels > Survey::kMaxLevels)
    return refuse(why, "survey-result levels " + std::to_string(m.levels) + " > " + std::to_string(Survey::kMaxLevels));
  m.has_window = w != 0;
  m.has_ranges = g != 0;
  m.has_histogram = h != 0;
  return flag(w, "survey-result has_window", why) && flag(g, "survey-result has_ranges", why) &&
         flag(h, "survey-result has_histogram", why);
}

template <typename T>
Decoded decode_as(wire::Reader& r) {
  T m;
  std::string why;
  if (!read_body(r, m, why))
    return {std::nullopt, why.empty() ? std::string("malformed ") + type_name(Message(m)) + " header" : why};
  if (!r.at_end()) return {std::nullopt, std::string(type_name(Message(m))) + " header has trailing bytes"};
  return {Message(std::move(m)), {}};
}

}  // namespace

std::vector<std::byte> encode(const Message& m) {
  wire::Writer w;
  std::visit(
      [&](const auto& msg) {
        using T = std::decay_t<decltype(msg)>;
        w.put(kMagic).put(kVersion).put(static_cast<std::uint16_t>(type_of<T>()));
        body(w, msg);
      },
      m);
  return w.take();
}

Decoded decode(const void* data, std::size_t size) {
  wire::Reader r(data, size);
  std::uint32_t magic = 0;
  std::uint16_t version = 0, type = 0;
  if (!(r.get(magic) && r.get(version) && r.get(type))) return {std::nullopt, "frame shorter than a header"};
  if (magic != kMagic) return {std::nullopt, "bad magic"};
  if (version != kVersion)
    return {std::nullopt,
            "protocol version " + std::to_string(version) + " (this side speaks " + std::to_string(kVersion) + ")"};
  switch (static_cast<Type>(type)) {
    case Type::Hello:
      return decode_as<Hello>(r);
    case Type::Scene:
      return decode_as<Scene>(r);
    case Type::SceneReady:
      return decode_as<SceneReady>(r);
    case Type::Job:
      return decode_as<Job>(r);
    case Type::Tile:
      return decode_as<TileResult>(r);
    case Type::Heartbeat:
      return decode_as<Heartbeat>(r);
    case Type::Cancel:
      return decode_as<Cancel>(r);
    case Type::Bye:
      return decode_as<Bye>(r);
    case Type::Failed:
      return decode_as<Failed>(r);
    case Type::Survey:
      return decode_as<Survey>(r);
    case Type::SurveyResult:
      return decode_as<SurveyResult>(r);
  }
  return {std::nullopt, "unknown message type " + std::to_string(type)};
}

std::size_t payload_frames(const Message& m) {
  return std::visit(
      [](const auto& msg) -> std::size_t {
        using T = std::decay_t<decltype(msg)>;
        if constexpr (std::is_same_v<T, Scene>) return 2;
        if constexpr (std::is_same_v<T, Job>) return std::size_t(msg.has_alpha) + std::size_t(msg.inline_voxels);
        if constexpr (std::is_same_v<T, SurveyResult>) return 3;
        if constexpr (std::is_same_v<T, TileResult> || std::is_same_v<T, Failed> || std::is_same_v<T, Survey>) return 1;
        return 0;
      },
      m);
}

const char* type_name(const Message& m) {
  static constexpr const char* names[] = {"hello",  "scene", "scene-ready", "job",    "tile",         "heartbeat",
                                          "cancel", "bye",   "failed",      "survey", "survey-result"};
  static_assert(std::size(names) == std::variant_size_v<Message>);
  return names[m.index()];
}

std::vector<std::byte> encode_ranges(const std::vector<BrickValueRange>& ranges) {
  wire::Writer w;
  for (const BrickValueRange& r : ranges)
    w.put(r.lo).put(r.hi).put<std::uint8_t>(static_cast<std::uint8_t>((r.pos_inf ? 1 : 0) | (r.neg_inf ? 2 : 0)));
  return w.take();
}

std::optional<std::vector<BrickValueRange>> decode_ranges(const void* data, std::size_t size, std::size_t count) {
  if (count > size / kRangeBytes || size != count * kRangeBytes) return std::nullopt;
  wire::Reader r(data, size);
  std::vector<BrickValueRange> out(count);
  for (BrickValueRange& b : out) {
    std::uint8_t flags = 0;
    if (!(r.get(b.lo) && r.get(b.hi) && r.get(flags)) || flags > 3) return std::nullopt;
    b.pos_inf = flags & 1;
    b.neg_inf = flags & 2;
  }
  return out;
}

std::vector<std::byte> encode_histogram(const ValueHistogram& h) {
  wire::Writer w;
  w.put(h.lo).put(h.hi);
  for (std::uint64_t c : h.counts) w.put(c);
  return w.take();
}

std::optional<ValueHistogram> decode_histogram(const void* data, std::size_t size) {
  if (size != kHistogramBytes) return std::nullopt;
  wire::Reader r(data, size);
  ValueHistogram h;
  if (!(r.get(h.lo) && r.get(h.hi))) return std::nullopt;
  for (std::uint64_t& c : h.counts)
    if (!r.get(c)) return std::nullopt;
  return h;
}

}  // namespace bc::protocol
