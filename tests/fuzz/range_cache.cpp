// The brick range cache (host/volume/brick_ranges.cpp): brick_ranges() reading
// NAME.brickcast-ranges-bN.json beside a volume. Input: the cache file's text, in which the
// string "@STAMP@" (quotes included) stands for the stamp of the fixture volume, a 5x5x5 uint8
// raw file (8 bricks of 2): the stamp (size, time, inode...) differs from run to run, so the
// harness takes it from a cache brick_ranges() writes itself, and seeds get past the stamp
// check to the ranges. A cache is only a cache: whatever it holds, brick_ranges() must give one
// range per brick and throw nothing.
#include <array>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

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
  std::string stamp;  // JSON of the fixture's stamp

  Fixture() {
    spec.kind = bc::VolumeSpec::Kind::Raw;
    spec.path = bc::fuzz::scratch_dir() / "vol.raw";
    spec.dims = {5, 5, 5};
    spec.type = bc::VoxelType::UInt8;
    std::array<std::uint8_t, 125> voxels{};
    for (std::size_t i = 0; i < voxels.size(); ++i) voxels[i] = static_cast<std::uint8_t>(i * 7);
    bc::fuzz::write_file(spec.path, voxels);
    volume = bc::open_volume(spec);
    cache = spec.path.parent_path() / "vol.raw.brickcast-ranges-b2.json";
    (void)bc::brick_ranges(spec, *volume, grid);  // no cache yet: computes and writes one
    std::ifstream in(cache);
    const auto doc = nlohmann::json::parse(in, nullptr, false);
    if (doc.is_discarded() || !doc.is_object() || !doc.contains("stamp")) {
      std::fprintf(stderr, "range_cache fuzz: brick_ranges wrote no cache with a stamp at %s\n", cache.c_str());
      std::abort();
    }
    stamp = doc["stamp"].dump();
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Fixture f;
  std::string text(reinterpret_cast<const char*>(data), size);
  static constexpr std::string_view kToken = "\"@STAMP@\"";
  for (std::size_t at = 0; (at = text.find(kToken, at)) != std::string::npos; at += f.stamp.size())
    text.replace(at, kToken.size(), f.stamp);
  bc::fuzz::write_file(f.cache, text);
  try {
    const auto ranges = bc::brick_ranges(f.spec, *f.volume, f.grid);
    if (ranges.size() != static_cast<std::size_t>(f.grid.brick_count())) {
      std::fprintf(stderr, "range cache: %zu ranges for %lld bricks\n", ranges.size(),
                   static_cast<long long>(f.grid.brick_count()));
      std::abort();
    }
  } catch (const std::exception& e) {
    // A damaged cache must be a miss (recomputed), never an error.
    std::fprintf(stderr, "range cache: brick_ranges threw on a cache file: %s\n", e.what());
    std::abort();
  }
  return 0;
}
