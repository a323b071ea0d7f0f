#include "host/volume/zarr_volume_source.h"

#include <blosc.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <list>
#include <mutex>
#include <optional>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "host/error.h"
#include "host/io/json_input.h"
#include "host/volume/raw_volume_source.h"
#include "host/volume/value_range.h"
#include "host/volume/volume_checks.h"

namespace bc {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr std::int64_t kMaxAxis = std::int64_t{1} << 31;  // contract §1
// One chunk is decoded whole into memory: its declared size is capped before any allocation.
constexpr std::int64_t kMaxChunkBytes = std::int64_t{1} << 30;
// Decoded chunks kept for the next boxes (a brick's ghost layers reach into its neighbours'
// chunks); at least the one being copied from is always held.
constexpr std::int64_t kChunkCacheBytes = std::int64_t{64} << 20;
constexpr std::size_t kMaxDims = 8;

std::string file_label(const fs::path& p) { return "file " + p.string(); }

[[noreturn]] void fail(const std::string& label, const std::string& key, const std::string& problem) {
  throw Error(label + ": " + key + ": " + problem);
}

std::vector<std::int64_t> int_list(const json& doc, const std::string& key, const std::string& label) {
  if (!doc.contains(key)) fail(label, key, "missing");
  const json& v = doc[key];
  if (!v.is_array() || v.empty() || v.size() > kMaxDims)
    fail(label, key, "must be an array of 1 to " + std::to_string(kMaxDims) + " integers, got " + brief_json(v));
  std::vector<std::int64_t> out;
  for (const json& e : v) {
    if (!e.is_number_integer()) fail(label, key, "must hold integers, got " + brief_json(v));
    out.push_back(e.get<std::int64_t>());
  }
  return out;
}

template <typename T>
void store(std::array<std::byte, 4>& out, T v) {
  std::memcpy(out.data(), &v, sizeof v);
}

std::array<std::byte, 4> fill_bytes(const json& f, VoxelType type, const std::string& label) {
  std::array<std::byte, 4> out{};
  if (f.is_null()) return out;  // "no fill value": missing chunks read as 0
  if (type == VoxelType::Float32) {
    double v = 0;
    if (f.is_number()) {
      v = f.get<double>();
    } else if (f == "NaN") {
      v = std::numeric_limits<double>::quiet_NaN();
    } else if (f == "Infinity") {
      v = std::numeric_limits<double>::infinity();
    } else if (f == "-Infinity") {
      v = -std::numeric_limits<double>::infinity();
    } else {
      fail(label, "fill_value", "must be a number, \"NaN\", \"Infinity\", \"-Infinity\" or null, got " + brief_json(f));
    }
    store(out, static_cast<float>(v));
    return out;
  }
  // Integers: an integral number within the type (numpy writes 0, or 0.0 from some tools).
  if (!f.is_number() || !std::isfinite(f.get<double>()) || std::floor(f.get<double>()) != f.get<double>())
    fail(label, "fill_value",
         "must be an integer or null for " + std::string(to_string(type)) + ", got " + brief_json(f));
  const double v = f.get<double>();
  const auto [lo, hi] = type == VoxelType::UInt8    ? std::pair{0.0, 255.0}
                        : type == VoxelType::UInt16 ? std::pair{0.0, 65535.0}
                                                    : std::pair{-32768.0, 32767.0};
  if (v < lo || v > hi) fail(label, "fill_value", brief_json(f) + " does not fit " + std::string(to_string(type)));
  if (type == VoxelType::UInt8) store(out, static_cast<std::uint8_t>(v));
  if (type == VoxelType::UInt16) store(out, static_cast<std::uint16_t>(v));
  if (type == VoxelType::Int16) store(out, static_cast<std::int16_t>(v));
  return out;
}

std::string read_small_file(const fs::path& p, std::size_t max) {
  const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(file_label(p) + ": cannot open: " + std::strerror(errno));
  std::string text;
  char buffer[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int e = errno;
      ::close(fd);
      throw Error(file_label(p) + ": read failed: " + std::strerror(e));
    }
    if (n == 0) break;
    text.append(buffer, std::size_t(n));
    if (text.size() > max) {
      ::close(fd);
      throw Error(file_label(p) + ": larger than " + std::to_string(max >> 20) + " MiB: not Zarr metadata");
    }
  }
  ::close(fd);
  return text;
}

}  // namespace

std::int64_t ZarrArrayMeta::chunk_points() const {
  std::int64_t n = 1;
  for (std::int64_t c : chunks) n *= c;  // bounded by parse_zarray
  return n;
}

ZarrArrayMeta parse_zarray(std::string_view text, const std::string& label) {
  const json doc = parse_json_input(text, label);
  if (!doc.is_object()) throw Error(label + ": must be a JSON object");
  ZarrArrayMeta m;
  if (!doc.contains("zarr_format") || doc["zarr_format"] != 2)
    fail(label, "zarr_format",
         "must be 2 (Zarr v2), got " + (doc.contains("zarr_format") ? brief_json(doc["zarr_format"]) : "nothing"));
  m.shape = int_list(doc, "shape", label);
  m.chunks = int_list(doc, "chunks", label);
  if (m.shape.size() < 3)
    fail(label, "shape", "has " + std::to_string(m.shape.size()) + " axes: a volume needs 3 (z, y, x)");
  if (m.chunks.size() != m.shape.size())
    fail(label, "chunks",
         "has " + std::to_string(m.chunks.size()) + " axes, shape has " + std::to_string(m.shape.size()));
  for (std::size_t a = 0; a < m.shape.size(); ++a) {
    if (m.shape[a] < 0 || m.shape[a] > kMaxAxis)
      fail(label, "shape", "axis " + std::to_string(a) + " is " + std::to_string(m.shape[a]) + " (allowed 0 .. 2^31)");
    if (m.chunks[a] < 1 || m.chunks[a] > kMaxAxis)
      fail(label, "chunks",
           "axis " + std::to_string(a) + " is " + std::to_string(m.chunks[a]) + " (allowed 1 .. 2^31)");
  }

  if (!doc.contains("dtype") || !doc["dtype"].is_string()) fail(label, "dtype", "missing or not a string");
  const std::string dtype = doc["dtype"].get<std::string>();
  struct Dtype {
    const char* code;
    VoxelType type;
  };
  static constexpr Dtype kTypes[] = {
      {"u1", VoxelType::UInt8}, {"u2", VoxelType::UInt16}, {"i2", VoxelType::Int16}, {"f4", VoxelType::Float32}};
  bool known = false;
  if (dtype.size() == 3 && (dtype[0] == '<' || dtype[0] == '>' || dtype[0] == '|'))
    for (const Dtype& t : kTypes)
      if (dtype.compare(1, 2, t.code) == 0 && (dtype[0] != '|' || voxel_size(t.type) == 1)) {
        m.type = t.type;
        m.endian = dtype[0] == '>' ? std::endian::big : std::endian::little;
        known = true;
      }
  if (!known)
    fail(label, "dtype", brief_json(doc["dtype"]) + " is not supported (one of: |u1, <u2, >u2, <i2, >i2, <f4, >f4)");

  std::int64_t bytes = std::int64_t(voxel_size(m.type));
  for (std::int64_t c : m.chunks)
    if (__builtin_mul_overflow(bytes, c, &bytes) || bytes > kMaxChunkBytes)
      fail(label, "chunks", "a chunk is more than " + std::to_string(kMaxChunkBytes >> 20) + " MiB decoded");

  if (doc.contains("order") && doc["order"] != "C")
    fail(label, "order", brief_json(doc["order"]) + " is not supported (only \"C\": the last axis fastest)");
  if (doc.contains("filters") && !doc["filters"].is_null() && !(doc["filters"].is_array() && doc["filters"].empty()))
    fail(label, "filters", "filters are not supported (got " + brief_json(doc["filters"]) + ")");

  const json compressor = doc.contains("compressor") ? doc["compressor"] : json();
  if (!compressor.is_null()) {
    if (!compressor.is_object() || !compressor.contains("id") || !compressor["id"].is_string())
      fail(label, "compressor", "must be null or an object with an \"id\", got " + brief_json(compressor));
    const std::string id = compressor["id"].get<std::string>();
    if (id == "zlib")
      m.compressor = ZarrArrayMeta::Compressor::Zlib;
    else if (id == "gzip")
      m.compressor = ZarrArrayMeta::Compressor::Gzip;
    else if (id == "zstd")
      m.compressor = ZarrArrayMeta::Compressor::Zstd;
    else if (id == "blosc")
      m.compressor = ZarrArrayMeta::Compressor::Blosc;
    else
      fail(label, "compressor.id",
           brief_json(compressor["id"]) + " is not supported (one of: zlib, gzip, zstd, blosc)");
  }
  m.fill = fill_bytes(doc.contains("fill_value") ? doc["fill_value"] : json(), m.type, label);
  if (doc.contains("dimension_separator")) {
    const json& s = doc["dimension_separator"];
    if (s == ".")
      m.separator = '.';
    else if (s == "/")
      m.separator = '/';
    else
      fail(label, "dimension_separator", "must be \".\" or \"/\", got " + brief_json(s));
  }
  return m;
}

namespace {

// Where an OME-Zarr level puts its grid (NGFF 0.4 coordinateTransformations: scale, then
// translation; the level's, then the multiscale's own).
struct Placement {
  std::optional<std::vector<double>> scale;
  std::optional<std::vector<double>> translation;
};

// Lengths are checked against the array's rank once it is known.
void read_transforms(const json& list, const std::string& label, const std::string& key, Placement& out) {
  if (!list.is_array()) fail(label, key, "must be an array");
  for (const json& t : list) {
    if (!t.is_object() || !t.contains("type")) fail(label, key, "each entry needs a \"type\"");
    const bool is_scale = t["type"] == "scale";
    if (!is_scale && t["type"] != "translation") continue;  // "identity", or a path: nothing to apply
    const char* field = is_scale ? "scale" : "translation";
    if (!t.contains(field)) continue;
    const json& v = t[field];
    if (!v.is_array() || v.size() > kMaxDims)
      fail(label, key + "." + field, "must be an array of numbers, got " + brief_json(v));
    std::vector<double> values;
    for (const json& e : v) {
      if (!e.is_number()) fail(label, key + "." + field, "must hold numbers, got " + brief_json(v));
      values.push_back(e.get<double>());
    }
    (is_scale ? out.scale : out.translation) = values;
  }
}

class ZarrVolumeSource final : public VolumeSource {
 public:
  ZarrVolumeSource(const fs::path& array_dir, const ZarrArrayMeta& meta, const VolumeInfo& info, std::string name)
      : dir_(array_dir), meta_(meta), info_(info), name_(std::move(name)), label_("zarr " + array_dir.string()) {
    const std::size_t n = meta_.shape.size();
    for (int a = 0; a < 3; ++a) chunk_[a] = meta_.chunks[n - 1 - a];
    chunk_bytes_ = meta_.chunk_points() * std::int64_t(voxel_size(meta_.type));
  }

  const VolumeInfo& info() const override { return info_; }
  void read(const GridBox& box, std::span<std::byte> dst) const override;
  ValueRange default_window() const override { return window_.get(*this); }
  std::string describe() const override {
    return name_ + " " + dims_string(info_.dims) + " " + std::string(to_string(info_.type));
  }

 private:
  using Chunk = std::shared_ptr<const std::vector<std::byte>>;
  Chunk chunk(const Index3& c) const;  // nullptr: missing, read as fill_value
  Chunk decode(const fs::path& file) const;
  fs::path chunk_file(const Index3& c) const;

  fs::path dir_;
  ZarrArrayMeta meta_;
  VolumeInfo info_;
  std::string name_;
  std::string label_;
  Index3 chunk_{};  // chunk extent along x, y, z
  std::int64_t chunk_bytes_ = 0;
  CachedValueRange window_;

  // The decoded-chunk LRU, front = most recent; the mutex guards only the list and the map,
  // decoding runs outside it (two threads may then decode one chunk: harmless).
  mutable std::mutex cache_mutex_;
  struct KeyHash {
    std::size_t operator()(const Index3& c) const {
      return std::hash<std::int64_t>()(c[0]) ^ (std::hash<std::int64_t>()(c[1]) * 31) ^
             (std::hash<std::int64_t>()(c[2]) * 1000003);
    }
  };
  mutable std::list<std::pair<Index3, Chunk>> lru_;
  mutable std::unordered_map<Index3, std::list<std::pair<Index3, Chunk>>::iterator, KeyHash> where_;
};

fs::path ZarrVolumeSource::chunk_file(const Index3& c) const {
  std::string key;
  const std::size_t n = meta_.shape.size();
  for (std::size_t a = 0; a < n; ++a) {
    if (a) key += meta_.separator;
    key += std::to_string(a + 3 >= n ? c[n - 1 - a] : 0);  // leading axes have one chunk
  }
  return dir_ / key;
}

ZarrVolumeSource::Chunk ZarrVolumeSource::chunk(const Index3& c) const {
  const Index3& id = c;
  {
    const std::lock_guard<std::mutex> lock(cache_mutex_);
    if (auto it = where_.find(id); it != where_.end()) {
      lru_.splice(lru_.begin(), lru_, it->second);
      return it->second->second;
    }
  }
  const fs::path file = chunk_file(c);
  Chunk data = decode(file);
  if (!data) return nullptr;
  const std::lock_guard<std::mutex> lock(cache_mutex_);
  if (where_.count(id)) return data;
  lru_.emplace_front(id, data);
  where_[id] = lru_.begin();
  while (std::int64_t(lru_.size()) * chunk_bytes_ > kChunkCacheBytes && lru_.size() > 1) {
    where_.erase(lru_.back().first);
    lru_.pop_back();
  }
  return data;
}

ZarrVolumeSource::Chunk ZarrVolumeSource::decode(const fs::path& file) const {
  const std::string label = file_label(file) + " (chunk " + file.filename().string() + ")";
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return nullptr;  // never written: all fill_value (Zarr v2)
    throw Error(label + ": cannot open: " + std::strerror(errno));
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) throw Error(label + ": not a regular file");
  const std::int64_t expected = chunk_bytes_;
  // No codec here makes data much larger than it was (zlib's, zstd's and blosc's bounds are a
  // few bytes per KiB plus a header): a larger file cannot be a chunk of this array.
  const std::int64_t max_stored =
      meta_.compressor == ZarrArrayMeta::Compressor::None ? expected : expected + expected / 64 + 65536;
  if (st.st_size > max_stored || (meta_.compressor == ZarrArrayMeta::Compressor::None && st.st_size != expected))
    throw Error(label + ": " + std::to_string(st.st_size) + " bytes stored for a chunk of " + std::to_string(expected) +
                " bytes" +
                (meta_.compressor == ZarrArrayMeta::Compressor::None ? " (uncompressed: they must be equal)"
                                                                     : " (more than its compressor can produce)"));
  std::vector<std::byte> stored(static_cast<std::size_t>(st.st_size));
  for (std::size_t done = 0; done < stored.size();) {
    const ssize_t n = ::pread(fd, stored.data() + done, stored.size() - done, off_t(done));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw Error(label + ": read failed: " + std::strerror(errno));
    if (n == 0) throw Error(label + ": truncated: file shrank while read");
    done += std::size_t(n);
  }
  auto out = std::make_shared<std::vector<std::byte>>();
  const auto short_by = [&](std::int64_t got) {
    throw Error(label + ": decodes to " + std::to_string(got) + " bytes, a chunk is " + std::to_string(expected) +
                " (truncated or not this array's chunk)");
  };
  switch (meta_.compressor) {
    case ZarrArrayMeta::Compressor::None:
      *out = std::move(stored);
      break;
    case ZarrArrayMeta::Compressor::Zlib:
    case ZarrArrayMeta::Compressor::Gzip: {
      // Deflate expands at most 1032:1: a shorter stream cannot fill the chunk (checked before
      // the chunk's buffer is allocated).
      if (expected / 1032 > std::int64_t(stored.size()) + 64)
        throw Error(label + ": " + std::to_string(stored.size()) + " bytes of deflate decode to at most " +
                    std::to_string((std::int64_t(stored.size()) + 64) * 1032) + ", a chunk is " +
                    std::to_string(expected) + " (truncated)");
      out->resize(std::size_t(expected));
      z_stream z{};
      // 15 + 32: a zlib or a gzip header, whichever the stream has (numcodecs writes each).
      if (inflateInit2(&z, 15 + 32) != Z_OK) throw Error(label + ": zlib: cannot start inflating");
      z.next_in = reinterpret_cast<Bytef*>(stored.data());
      z.avail_in = uInt(stored.size());
      z.next_out = reinterpret_cast<Bytef*>(out->data());
      z.avail_out = uInt(out->size());
      const int rc = inflate(&z, Z_FINISH);
      const std::int64_t got = std::int64_t(z.total_out);
      const std::string msg = z.msg ? z.msg : "";
      inflateEnd(&z);
      if (rc == Z_BUF_ERROR && z.avail_out == 0)
        throw Error(label + ": decodes to more than a chunk's " + std::to_string(expected) + " bytes");
      if (rc == Z_BUF_ERROR) short_by(got);
      if (rc != Z_STREAM_END) throw Error(label + ": corrupt zlib/gzip stream" + (msg.empty() ? "" : ": " + msg));
      if (got != expected) short_by(got);
      break;
    }
    case ZarrArrayMeta::Compressor::Zstd: {
      // The frame's declared size (numcodecs writes it) must be the chunk's before allocating.
      const unsigned long long declared = ZSTD_getFrameContentSize(stored.data(), stored.size());
      if (declared == ZSTD_CONTENTSIZE_ERROR) throw Error(label + ": corrupt zstd stream (no zstd frame header)");
      if (declared != ZSTD_CONTENTSIZE_UNKNOWN && declared != static_cast<unsigned long long>(expected))
        throw Error(label + ": zstd frame declares " + std::to_string(declared) + " bytes, a chunk is " +
                    std::to_string(expected) + " (not this array's chunk)");
      if (declared != ZSTD_CONTENTSIZE_UNKNOWN) {
        out->resize(std::size_t(expected));
        const std::size_t got = ZSTD_decompress(out->data(), out->size(), stored.data(), stored.size());
        if (ZSTD_isError(got)) throw Error(label + ": corrupt zstd stream: " + ZSTD_getErrorName(got));
        if (std::int64_t(got) != expected) short_by(std::int64_t(got));
        break;
      }
      // A streamed frame without its size: the buffer grows with what the stream produces, so
      // a few bytes cannot make it allocate a whole (large) chunk up front.
      const std::unique_ptr<ZSTD_DStream, std::size_t (*)(ZSTD_DStream*)> stream(ZSTD_createDStream(),
                                                                                 ZSTD_freeDStream);
      ZSTD_inBuffer in{stored.data(), stored.size(), 0};
      std::size_t produced = 0;
      for (;;) {
        if (produced == out->size()) {
          if (std::int64_t(produced) == expected) break;
          out->resize(
              std::size_t(std::min<std::int64_t>(expected, std::max<std::int64_t>(65536, 2 * std::int64_t(produced)))));
        }
        ZSTD_outBuffer o{out->data(), out->size(), produced};
        const std::size_t rc = ZSTD_decompressStream(stream.get(), &o, &in);
        if (ZSTD_isError(rc)) throw Error(label + ": corrupt zstd stream: " + ZSTD_getErrorName(rc));
        produced = o.pos;
        if (rc == 0 && in.pos == in.size) break;  // the frame is complete
        if (o.pos < o.size && in.pos == in.size) throw Error(label + ": corrupt zstd stream: truncated frame");
      }
      if (in.pos != in.size)
        throw Error(label + ": decodes to more than a chunk's " + std::to_string(expected) + " bytes");
      if (std::int64_t(produced) != expected) short_by(std::int64_t(produced));
      break;
    }
    case ZarrArrayMeta::Compressor::Blosc: {
      std::size_t nbytes = 0;
      if (blosc_cbuffer_validate(stored.data(), stored.size(), &nbytes) != 0)
        throw Error(label + ": corrupt blosc stream (its header does not match its " + std::to_string(stored.size()) +
                    " bytes)");
      if (std::int64_t(nbytes) != expected) short_by(std::int64_t(nbytes));
      out->resize(std::size_t(expected));
      // The _ctx form keeps no global state: safe from the agents' brick threads at once.
      const int got = blosc_decompress_ctx(stored.data(), out->data(), out->size(), 1);
      if (got < 0) throw Error(label + ": corrupt blosc stream (error " + std::to_string(got) + ")");
      if (got != expected) short_by(got);
      break;
    }
  }
  if (std::int64_t(out->size()) != expected) short_by(std::int64_t(out->size()));
  if (meta_.endian != std::endian::native) byte_swap(*out, voxel_size(meta_.type));
  return out;
}

void ZarrVolumeSource::read(const GridBox& box, std::span<std::byte> dst) const {
  const auto vs = static_cast<std::int64_t>(voxel_size(info_.type));
  if (box.empty() || dst.size() != static_cast<std::size_t>(box.count() * vs))
    throw Error(label_ + ": read buffer does not match the box");
  for (int a = 0; a < 3; ++a)
    if (box.lo[a] < 0 || box.hi[a] > info_.dims[a]) throw Error(label_ + ": read box outside the volume");
  const std::int64_t ex = box.extent(0), ey = box.extent(1);
  Index3 c{};
  for (c[2] = box.lo[2] / chunk_[2]; c[2] * chunk_[2] < box.hi[2]; ++c[2])
    for (c[1] = box.lo[1] / chunk_[1]; c[1] * chunk_[1] < box.hi[1]; ++c[1])
      for (c[0] = box.lo[0] / chunk_[0]; c[0] * chunk_[0] < box.hi[0]; ++c[0]) {
        const Chunk data = chunk(c);
        Index3 lo{}, hi{};
        for (int a = 0; a < 3; ++a) {
          lo[a] = std::max(box.lo[a], c[a] * chunk_[a]);
          hi[a] = std::min(box.hi[a], (c[a] + 1) * chunk_[a]);
        }
        const std::int64_t run = (hi[0] - lo[0]) * vs;
        for (std::int64_t z = lo[2]; z < hi[2]; ++z)
          for (std::int64_t y = lo[1]; y < hi[1]; ++y) {
            std::byte* out = dst.data() + (((z - box.lo[2]) * ey + (y - box.lo[1])) * ex + (lo[0] - box.lo[0])) * vs;
            if (data) {
              // A chunk is stored whole (edge chunks padded), C order: x fastest within it.
              const std::int64_t at = (((z - c[2] * chunk_[2]) * chunk_[1] + (y - c[1] * chunk_[1])) * chunk_[0] +
                                       (lo[0] - c[0] * chunk_[0])) *
                                      vs;
              std::memcpy(out, data->data() + at, std::size_t(run));
            } else {
              for (std::int64_t i = 0; i < run; i += vs) std::memcpy(out + i, meta_.fill.data(), std::size_t(vs));
            }
          }
      }
}

json read_json(const fs::path& p) { return parse_json_input(read_small_file(p, kMaxJsonBytes), file_label(p)); }

}  // namespace

std::unique_ptr<VolumeSource> open_zarr_volume(const VolumeSpec& spec) {
  const fs::path root = spec.path;
  std::error_code ec;
  if (!fs::is_directory(root, ec)) throw Error("zarr " + root.string() + ": not a folder (a Zarr directory store)");
  fs::path array_dir = root;
  Placement level, group;
  std::string name = root.filename().string();
  std::vector<std::string> axis_names;
  if (!fs::exists(root / ".zarray", ec)) {
    const fs::path attrs = root / ".zattrs";
    if (!fs::exists(attrs, ec))
      throw Error("zarr " + root.string() + ": neither a Zarr array (no .zarray) nor an OME-Zarr group (no .zattrs)");
    const std::string label = file_label(attrs);
    const json doc = read_json(attrs);
    if (!doc.is_object() || !doc.contains("multiscales") || !doc["multiscales"].is_array() ||
        doc["multiscales"].empty() || !doc["multiscales"][0].is_object())
      fail(label, "multiscales", "missing or empty: not an OME-Zarr image (and there is no .zarray here)");
    const json& ms = doc["multiscales"][0];
    if (!ms.contains("datasets") || !ms["datasets"].is_array() || ms["datasets"].empty())
      fail(label, "multiscales[0].datasets", "missing or empty");
    const json& datasets = ms["datasets"];
    if (spec.level >= std::int64_t(datasets.size()))
      throw Error(label + ": level " + std::to_string(spec.level) + " asked for, the multiscale has " +
                  std::to_string(datasets.size()) + " (0 .. " + std::to_string(datasets.size() - 1) + ")");
    const json& ds = datasets[std::size_t(spec.level)];
    if (!ds.is_object() || !ds.contains("path") || !ds["path"].is_string())
      fail(label, "multiscales[0].datasets[" + std::to_string(spec.level) + "].path", "missing or not a string");
    const std::string path = ds["path"].get<std::string>();
    // The level is a folder inside the group: no absolute path, no way out of it.
    const fs::path rel = fs::path(path).lexically_normal();
    if (path.empty() || rel.is_absolute() || (!rel.empty() && *rel.begin() == ".."))
      fail(label, "multiscales[0].datasets[" + std::to_string(spec.level) + "].path",
           "\"" + path + "\" is not a folder inside the group");
    array_dir = root / rel;
    name += "/" + path;
    if (ms.contains("axes") && ms["axes"].is_array())
      for (const json& a : ms["axes"])
        axis_names.push_back(a.is_object() && a.contains("name") && a["name"].is_string() ? a["name"].get<std::string>()
                             : a.is_string()                                              ? a.get<std::string>()
                                                                                          : "?");
    if (ds.contains("coordinateTransformations"))
      read_transforms(ds["coordinateTransformations"], label,
                      "multiscales[0].datasets[" + std::to_string(spec.level) + "].coordinateTransformations", level);
    if (ms.contains("coordinateTransformations"))
      read_transforms(ms["coordinateTransformations"], label, "multiscales[0].coordinateTransformations", group);
  } else if (spec.level != 0) {
    throw Error("zarr " + root.string() + ": level " + std::to_string(spec.level) +
                " asked for, but this is a single array (.zarray), not a multiscale group");
  }
  const fs::path zarray = array_dir / ".zarray";
  if (!fs::exists(zarray, ec)) throw Error(file_label(zarray) + ": no such file (the level's array metadata)");
  const ZarrArrayMeta meta = parse_zarray(read_small_file(zarray, kMaxJsonBytes), file_label(zarray));
  const std::size_t n = meta.shape.size();
  const std::string label = file_label(zarray);
  for (std::size_t a = 0; a + 3 < n; ++a)
    if (meta.shape[a] != 1)
      fail(label, "shape",
           "axis " + std::to_string(a) + " (" + (a < axis_names.size() ? axis_names[a] : "?") + ") has " +
               std::to_string(meta.shape[a]) + " entries: only the last 3 axes (z, y, x) may be longer than 1");
  if (!axis_names.empty()) {
    if (axis_names.size() != n)
      throw Error(label + ": " + std::to_string(n) + " axes, but the group's multiscales axes name " +
                  std::to_string(axis_names.size()));
    if (axis_names[n - 3] != "z" || axis_names[n - 2] != "y" || axis_names[n - 1] != "x")
      throw Error(label + ": the last 3 axes are (" + axis_names[n - 3] + ", " + axis_names[n - 2] + ", " +
                  axis_names[n - 1] + "); brickcast reads them as (z, y, x)");
  }
  VolumeInfo info;
  for (int a = 0; a < 3; ++a) info.dims[a] = meta.shape[n - 1 - a];
  info.type = meta.type;
  const auto apply = [&](const Placement& p, const std::string& what) {
    if (p.scale && p.scale->size() != n)
      throw Error(label + ": " + what + " scale has " + std::to_string(p.scale->size()) + " values for " +
                  std::to_string(n) + " axes");
    if (p.translation && p.translation->size() != n)
      throw Error(label + ": " + what + " translation has " + std::to_string(p.translation->size()) + " values for " +
                  std::to_string(n) + " axes");
    for (int a = 0; a < 3; ++a) {
      const double s = p.scale ? (*p.scale)[n - 1 - a] : 1.0;
      const double t = p.translation ? (*p.translation)[n - 1 - a] : 0.0;
      info.spacing[a] *= s;
      info.origin[a] = info.origin[a] * s + t;
    }
  };
  apply(level, "the level's");
  apply(group, "the multiscale's");
  apply_overrides(info, spec);
  validate_info(info, "zarr " + array_dir.string());
  return std::make_unique<ZarrVolumeSource>(array_dir, meta, info, name);
}

}  // namespace bc
