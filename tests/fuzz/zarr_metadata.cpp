// Zarr v2 metadata as open_volume() sees it (host/volume/zarr_volume_source.cpp): byte 0 bit 0
// clear: the rest is a `.zarray`; whatever follows a line "@@CHUNK@@" is the chunk file
// "0.0.0" beside it. Bit 0 set: the rest is an OME-Zarr group's `.zattrs`, over a fixed valid
// 4x4x4 uint8 array at "0" (and, after "@@CHUNK@@", its chunk 0.0.0 as stored bytes, zlib).
// A store that opens must read its 2x2x2 corner (only chunk 0.0.0: never a scan of a shape the
// input made up). Refusals must be bc::Error; allocations are bounded by -malloc_limit_mb, so
// metadata that sizes a buffer beyond what its chunk file holds is a finding.
#include <cstdio>
#include <cstdlib>
#include <string_view>
#include <vector>

#include "host/error.h"
#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"
#include "host/volume/zarr_volume_source.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

constexpr std::string_view kChunkMark = "\n@@CHUNK@@\n";
constexpr std::string_view kLevelArray =
    R"({"zarr_format": 2, "shape": [4, 4, 4], "chunks": [4, 4, 4], "dtype": "|u1", "order": "C",)"
    R"( "fill_value": 0, "filters": null, "compressor": {"id": "zlib", "level": 1}})";

void refused(const bc::Error& e) {
  static const bool verbose = std::getenv("BRICKCAST_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "refused: %s\n", e.what());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const bool group = data[0] & 1;
  std::span<const std::uint8_t> rest(data + 1, size - 1);
  const std::string_view text(reinterpret_cast<const char*>(rest.data()), rest.size());
  std::span<const std::uint8_t> chunk;
  bool has_chunk = false;
  if (const auto mark = text.find(kChunkMark); mark != std::string_view::npos) {
    chunk = rest.subspan(mark + kChunkMark.size());
    rest = rest.first(mark);
    has_chunk = true;
  }
  const std::filesystem::path store = bc::fuzz::scratch_dir() / "v.zarr";
  std::error_code ec;
  std::filesystem::remove_all(store, ec);  // nothing left over from another input
  std::filesystem::create_directories(store / "0", ec);
  const std::filesystem::path array = group ? store / "0" : store;
  if (group) {
    bc::fuzz::write_file(store / ".zattrs", rest);
    bc::fuzz::write_file(array / ".zarray", kLevelArray);
  } else {
    bc::fuzz::write_file(store / ".zarray", rest);
    try {
      (void)bc::parse_zarray(std::string_view(reinterpret_cast<const char*>(rest.data()), rest.size()), "fuzz");
    } catch (const bc::Error& e) {
      refused(e);
    }
  }
  if (has_chunk) bc::fuzz::write_file(array / "0.0.0", chunk);
  bc::VolumeSpec spec;
  spec.kind = bc::VolumeSpec::Kind::Zarr;
  spec.path = store;
  try {
    const auto source = bc::open_volume(spec);
    const bc::GridBox corner{{0, 0, 0}, {2, 2, 2}};  // every axis has >= 2 points (contract §1)
    std::vector<std::byte> voxels(static_cast<std::size_t>(corner.count()) * bc::voxel_size(source->info().type));
    source->read(corner, voxels);
  } catch (const bc::Error& e) {
    refused(e);
  }
  return 0;
}
