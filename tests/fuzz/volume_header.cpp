// Volume files as open_volume() and read_volume_info() see them (host/volume): NIfTI-1 (.nii,
// .nii.gz), NRRD (.nrrd, attached; .nhdr, detached), MetaImage (.mha, attached; .mhd,
// detached) and the scene's raw volumes. Input: one byte choosing the kind, then the file; for
// a detached header, whatever follows the line "@@DATA@@" is the data file "data.raw" beside it.
// For raw: dims (3 x u32), type and endian byte, header_bytes (u64), then the file.
// A source that opens must read a corner box and a default window without trouble. Refusals
// must be bc::Error; allocations are bounded by libFuzzer's -malloc_limit_mb (tools/fuzz.sh),
// so a header that sizes a buffer far beyond its file is a finding.
#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string_view>
#include <vector>

#include "host/error.h"
#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"
#include "host/volume/voxel_type.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

constexpr std::array<const char*, 7> kNames = {"v.nii", "v.nii.gz", "v.nrrd", "v.nhdr", "v.mhd", "v.mha", "v.raw"};
constexpr std::string_view kDataMark = "\n@@DATA@@\n";

template <typename T>
T take(std::span<const std::uint8_t>& s) {
  T v{};
  const std::size_t n = std::min(sizeof(T), s.size());
  std::memcpy(&v, s.data(), n);
  s = s.subspan(n);
  return v;
}

// BRICKCAST_FUZZ_VERBOSE=1 prints each refusal (to see which check an input reaches).
void refused(const bc::Error& e) {
  static const bool verbose = std::getenv("BRICKCAST_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "refused: %s\n", e.what());
}

void exercise(const bc::VolumeSpec& spec) {
  try {
    const bc::VolumeInfo header = bc::read_volume_info(spec);
    (void)header;
  } catch (const bc::Error& e) {
    refused(e);
  }
  try {
    const auto source = bc::open_volume(spec);
    const bc::VolumeInfo& info = source->info();
    const bc::GridBox corner{{0, 0, 0}, {2, 2, 2}};  // every axis has >= 2 points (contract §1)
    std::vector<std::byte> voxels(static_cast<std::size_t>(corner.count()) * bc::voxel_size(info.type));
    source->read(corner, voxels);
    (void)source->default_window();
  } catch (const bc::Error& e) {
    refused(e);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::size_t kind = data[0] % kNames.size();
  std::span<const std::uint8_t> rest(data + 1, size - 1);
  const std::filesystem::path& dir = bc::fuzz::scratch_dir();
  std::error_code ec;
  std::filesystem::remove(dir / "data.raw", ec);  // no data file left over from another input

  bc::VolumeSpec spec;
  spec.path = dir / kNames[kind];
  if (kind == 6) {
    spec.kind = bc::VolumeSpec::Kind::Raw;
    // The ranges the scene parser allows: dims in [2, 2^31], header_bytes in [0, 2^40].
    for (auto& d : spec.dims) d = std::int64_t{take<std::uint32_t>(rest)} % ((std::int64_t{1} << 31) + 1);
    const auto flags = take<std::uint8_t>(rest);
    spec.type = static_cast<bc::VoxelType>(flags % 4);
    spec.endian = flags & 4 ? std::endian::big : std::endian::little;
    spec.header_bytes = static_cast<std::int64_t>(take<std::uint64_t>(rest) % ((std::uint64_t{1} << 40) + 1));
  } else {
    spec.kind = bc::VolumeSpec::Kind::File;
    const std::string_view text(reinterpret_cast<const char*>(rest.data()), rest.size());
    if (const auto mark = text.find(kDataMark); mark != std::string_view::npos && (kind == 3 || kind == 4)) {
      bc::fuzz::write_file(dir / "data.raw", rest.subspan(mark + kDataMark.size()));
      rest = rest.first(mark + 1);
    }
  }
  bc::fuzz::write_file(spec.path, rest);
  exercise(spec);
  return 0;
}
