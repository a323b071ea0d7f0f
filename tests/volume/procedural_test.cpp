// Procedural sources (contract §9): exact values, brick access consistency, size independence.
#include <sys/resource.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "host/error.h"
#include "host/volume/brick_data.h"
#include "host/volume/brick_grid.h"
#include "host/volume/procedural_volume_source.h"
#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"
#include "test_files.h"

namespace bc {
namespace {

using test::Bytes;

VolumeSpec procedural(const std::string& name, Index3 dims, VoxelType type) {
  VolumeSpec spec;
  spec.kind = VolumeSpec::Kind::Procedural;
  spec.procedural = name;
  spec.dims = dims;
  spec.type = type;
  return spec;
}

// contract §9 written out again, independently of the implementation.
double spec_marschner_lobb(std::int64_t i, std::int64_t j, std::int64_t k, const Index3& n) {
  const double x = -1 + 2.0 * i / (n[0] - 1), y = -1 + 2.0 * j / (n[1] - 1), z = -1 + 2.0 * k / (n[2] - 1);
  const double pi = std::numbers::pi, r = std::sqrt(x * x + y * y);
  return (1 - std::sin(pi * z / 2) + 0.25 * (1 + std::cos(2 * pi * 6 * std::cos(pi * r / 2)))) / 2.5;
}

double stored_value(const Bytes& b, std::size_t index, VoxelType type) {
  switch (type) {
    case VoxelType::UInt8:
      return static_cast<double>(std::to_integer<std::uint8_t>(b[index]));
    case VoxelType::UInt16: {
      std::uint16_t v;
      std::memcpy(&v, &b[2 * index], 2);
      return v;
    }
    case VoxelType::Int16: {
      std::int16_t v;
      std::memcpy(&v, &b[2 * index], 2);
      return v;
    }
    case VoxelType::Float32: {
      float v;
      std::memcpy(&v, &b[4 * index], 4);
      return v;
    }
  }
  return 0;
}

double spec_stored(double f, VoxelType type) {
  switch (type) {
    case VoxelType::UInt8:
      return std::round(255 * f);
    case VoxelType::UInt16:
      return std::round(65535 * f);
    case VoxelType::Int16:
      return std::round(32767 * f);
    case VoxelType::Float32:
      return static_cast<float>(f);
  }
  return 0;
}

constexpr VoxelType kTypes[] = {VoxelType::UInt8, VoxelType::UInt16, VoxelType::Int16, VoxelType::Float32};

TEST(MarschnerLobb, EveryGridPointIsSpecSection9StoredForEachType) {
  const Index3 dims{41, 37, 29};
  for (VoxelType type : kTypes) {
    auto v = open_volume(procedural("marschner-lobb", dims, type));
    ASSERT_EQ(v->info().type, type);
    const Bytes all = test::read_all(*v);
    std::size_t index = 0;
    for (std::int64_t k = 0; k < dims[2]; ++k)
      for (std::int64_t j = 0; j < dims[1]; ++j)
        for (std::int64_t i = 0; i < dims[0]; ++i, ++index)
          ASSERT_EQ(stored_value(all, index, type), spec_stored(spec_marschner_lobb(i, j, k, dims), type))
              << to_string(type) << " at " << i << "," << j << "," << k;
  }
}

TEST(MarschnerLobb, SpansTheWholeStoredRange) {
  // z = -1 on the axis r = 0 gives f = 1; z = 1 where cos(12 pi cos(pi r / 2)) = -1 gives 0.
  const Index3 dims{65, 65, 65};
  auto v = open_volume(procedural("marschner-lobb", dims, VoxelType::UInt8));
  const Bytes all = test::read_all(*v);
  EXPECT_EQ(std::to_integer<int>(all[32 + 65 * 32]), 255);
  int lo = 255;
  for (std::size_t i = all.size() - 65 * 65; i < all.size(); ++i) lo = std::min(lo, std::to_integer<int>(all[i]));
  EXPECT_EQ(lo, 0);
}

TEST(ProceduralVolume, DefaultWindowIsTheStoredRangeOfTheUnitInterval) {
  const std::pair<VoxelType, double> expected[] = {
      {VoxelType::UInt8, 255}, {VoxelType::UInt16, 65535}, {VoxelType::Int16, 32767}, {VoxelType::Float32, 1}};
  for (const char* name : {"marschner-lobb", "shepp-logan"})
    for (auto [type, hi] : expected) {
      const ValueRange w = open_volume(procedural(name, {8, 8, 8}, type))->default_window();
      EXPECT_EQ(w.lo, 0.0) << name;
      EXPECT_EQ(w.hi, hi) << name << " " << to_string(type);
    }
}

TEST(ProceduralVolume, AnyBoxEqualsTheSameRegionOfALargerRead) {
  const Index3 dims{23, 19, 17};
  std::mt19937 rng(7);
  for (const char* name : {"marschner-lobb", "shepp-logan"})
    for (VoxelType type : kTypes) {
      auto v = open_volume(procedural(name, dims, type));
      const Bytes all = test::read_all(*v);
      for (int trial = 0; trial < 40; ++trial) {
        GridBox box;
        for (int a = 0; a < 3; ++a) {
          std::uniform_int_distribution<std::int64_t> lo(0, dims[a] - 1);
          box.lo[a] = lo(rng);
          std::uniform_int_distribution<std::int64_t> hi(box.lo[a] + 1, dims[a]);
          box.hi[a] = hi(rng);
        }
        ASSERT_EQ(test::read_box(*v, box), test::cut(all, dims, box, voxel_size(type))) << name;
      }
    }
}

TEST(ProceduralVolume, BricksWithGhostLayersMatchTheWholeVolume) {
  const Index3 dims{37, 53, 29};
  auto v = open_volume(procedural("shepp-logan", dims, VoxelType::UInt16));
  const Bytes all = test::read_all(*v);
  const BrickGrid grid(dims, 16);
  for (std::int64_t id = 0; id < grid.brick_count(); ++id) {
    const BrickData b = load_brick(*v, grid, grid.index(id), 1);
    ASSERT_EQ(b.voxels, test::cut(all, dims, b.points, 2)) << "brick " << id;
  }
}

TEST(ProceduralVolume, VolumeOfMoreThan2To32PointsReadsASmallBoxWithoutTheWhole) {
  const Index3 dims{4096, 4096, 512};
  auto v = open_volume(procedural("marschner-lobb", dims, VoxelType::UInt8));
  ASSERT_GT(v->info().point_count(), std::int64_t{1} << 32);
  const GridBox box{{4090, 4000, 500}, {4096, 4010, 512}};
  const Bytes got = test::read_box(*v, box);
  std::size_t index = 0;
  for (std::int64_t k = box.lo[2]; k < box.hi[2]; ++k)
    for (std::int64_t j = box.lo[1]; j < box.hi[1]; ++j)
      for (std::int64_t i = box.lo[0]; i < box.hi[0]; ++i, ++index)
        ASSERT_EQ(stored_value(got, index, VoxelType::UInt8), std::round(255 * spec_marschner_lobb(i, j, k, dims)));
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  EXPECT_LT(usage.ru_maxrss, 2L << 20) << "peak RSS (KiB) suggests the whole 8 GiB volume was allocated";
}

TEST(SheppLogan, HasBackgroundBrainAndSkullAtTheirStoredValues) {
  auto v = open_volume(procedural("shepp-logan", {65, 65, 65}, VoxelType::UInt8));
  const Bytes all = test::read_all(*v);
  auto at = [&](int i, int j, int k) {
    return std::to_integer<int>(all[static_cast<std::size_t>((k * 65 + j) * 65 + i)]);
  };
  EXPECT_EQ(at(0, 0, 0), 0);       // outside the head
  EXPECT_EQ(at(32, 32, 32), 51);   // brain: 1 - 0.8 = 0.2
  EXPECT_EQ(at(32, 61, 32), 255);  // skull at y = 0.906: inside ellipsoid 1, outside 2
  // (0, 0.344, -0.156) lies in ellipsoid 5 (+0.1) inside the brain; summed in table order.
  EXPECT_EQ(at(32, 43, 27), static_cast<int>(std::round(255 * (1.0 + -0.8 + 0.1))));
}

TEST(SheppLogan, IsMirrorSymmetricWhereItsEllipsoidsAre) {
  // Ellipsoids 3, 4, 8 and 10 are off-centre in x but lie within |z| <= 0.28; 5, 6 and 7 are
  // off-centre in z but lie at y > 0.05. Everything is rotated about z only.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int inside_head = 0;
  for (int n = 0; n < 20000; ++n) {
    const double x = u(rng), y = u(rng), z = u(rng);
    if (std::abs(z) > 0.3) {
      EXPECT_EQ(shepp_logan(x, y, z), shepp_logan(-x, y, z)) << x << " " << y << " " << z;
    }
    if (y < -0.2) {
      EXPECT_EQ(shepp_logan(x, y, z), shepp_logan(x, y, -z)) << x << " " << y << " " << z;
    }
    const double f = shepp_logan(x, y, z);
    EXPECT_GE(f, 0.0);
    EXPECT_LE(f, 1.0);
    inside_head += f > 0;
  }
  EXPECT_GT(inside_head, 1000);
  // ...and it is not symmetric in x where the ventricles (ellipsoids 3 and 4) are.
  int asymmetric = 0;
  for (double x = 0.05; x < 0.5; x += 0.01) asymmetric += shepp_logan(x, 0.2, 0.0) != shepp_logan(-x, 0.2, 0.0);
  EXPECT_GT(asymmetric, 0);
}

TEST(ProceduralVolume, SceneSpacingAndOriginOverrideTheDefaults) {
  VolumeSpec spec = procedural("marschner-lobb", {4, 5, 6}, VoxelType::Float32);
  EXPECT_EQ(open_volume(spec)->info().spacing, glm::dvec3(1, 1, 1));
  EXPECT_EQ(open_volume(spec)->info().origin, glm::dvec3(0, 0, 0));
  spec.spacing = glm::dvec3(0.5, 2, 3);
  spec.origin = glm::dvec3(-1, 4, 9);
  auto v = open_volume(spec);
  EXPECT_EQ(v->info().spacing, glm::dvec3(0.5, 2, 3));
  EXPECT_EQ(v->info().origin, glm::dvec3(-1, 4, 9));
  EXPECT_EQ(v->describe(), "marschner-lobb 4x5x6 float32");
}

TEST(ProceduralVolume, RefusesASize1AxisBadSpacingAndUnknownNames) {
  EXPECT_NE(test::error_of([] {
              open_volume(procedural("shepp-logan", {8, 1, 8}, VoxelType::UInt8));
            }).find("a size-1 axis has no cells"),
            std::string::npos);
  VolumeSpec spec = procedural("shepp-logan", {8, 8, 8}, VoxelType::UInt8);
  spec.spacing = glm::dvec3(1, 0, 1);
  EXPECT_NE(test::error_of([&] { open_volume(spec); }).find("spacing along y must be finite and > 0"),
            std::string::npos);
  spec.spacing = glm::dvec3(1, 1, std::nan(""));
  EXPECT_NE(test::error_of([&] { open_volume(spec); }).find("spacing along z"), std::string::npos);
  EXPECT_NE(test::error_of([] {
              open_volume(procedural("mandelbulb", {8, 8, 8}, VoxelType::UInt8));
            }).find("unknown source 'mandelbulb'"),
            std::string::npos);
}

}  // namespace
}  // namespace bc
