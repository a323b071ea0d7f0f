// The brick range cache (host/volume/brick_ranges.cpp): brick_ranges() reading
// NAME.brickcast-ranges-bN.json beside a volume. Input: the cache file's text. The volume is a
// fixed 5x5x5 uint8 raw file (8 bricks of 2) whose size and time are fixed, so a seed's
// "stamp" matches it and the fuzzer gets past the stamp check to the ranges. A cache is only a
// cache: whatever it holds, brick_ranges() must give one range per brick and throw nothing.
#include <fcntl.h>
#include <sys/stat.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>

#include "host/volume/brick_grid.h"
#include "host/volume/brick_ranges.h"
#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

struct Fixture {
  bc::VolumeSpec spec;
  std::unique_ptr<bc::VolumeSource> volume;
  bc::BrickGrid grid{{5, 5, 5}, 2};
  std::filesystem::path cache;

  Fixture() {
    spec.kind = bc::VolumeSpec::Kind::Raw;
    spec.path = bc::fuzz::scratch_dir() / "vol.raw";
    spec.dims = {5, 5, 5};
    spec.type = bc::VoxelType::UInt8;
    std::array<std::uint8_t, 125> voxels{};
    for (std::size_t i = 0; i < voxels.size(); ++i) voxels[i] = static_cast<std::uint8_t>(i * 7);
    bc::fuzz::write_file(spec.path, voxels);
    // 2023-11-14 22:13:20 UTC exactly: make_seeds.py writes the stamp this gives.
    const struct timespec times[2] = {{1700000000, 0}, {1700000000, 0}};
    if (::utimensat(AT_FDCWD, spec.path.c_str(), times, 0) != 0) {
      std::perror("range_cache fuzz: utimensat");
      std::abort();
    }
    volume = bc::open_volume(spec);
    cache = spec.path.parent_path() / "vol.raw.brickcast-ranges-b2.json";
    if (std::getenv("BRICKCAST_FUZZ_PRINT_STAMP"))
      std::printf("stamp: size %ju mtime %lld\n", std::uintmax_t(std::filesystem::file_size(spec.path)),
                  static_cast<long long>(std::filesystem::last_write_time(spec.path).time_since_epoch().count()));
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Fixture f;
  bc::fuzz::write_file(f.cache, std::span(data, size));
  try {
    const auto ranges = bc::brick_ranges(f.spec, *f.volume, f.grid);
    if (ranges.size() != static_cast<std::size_t>(f.grid.brick_count())) {
      std::fprintf(stderr, "range cache: %zu ranges for %lld bricks\n", ranges.size(), static_cast<long long>(f.grid.brick_count()));
      std::abort();
    }
  } catch (const std::exception& e) {
    // A damaged cache must be a miss (recomputed), never an error.
    std::fprintf(stderr, "range cache: brick_ranges threw on a cache file: %s\n", e.what());
    std::abort();
  }
  return 0;
}
