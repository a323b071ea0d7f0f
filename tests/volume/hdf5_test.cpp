// HDF5 volumes: files written here through the HDF5 C API (as h5py and simulation codes write
// them: C order, shape (z, y, x)), read back box by box through open_volume.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <array>
#include <atomic>
#include <thread>

#include "hdf5_writer.h"
#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"
#include "test_files.h"

namespace bc {
namespace {

using test::Bytes;
namespace fs = std::filesystem;

using test::H5Write;

// Writes `w` with test::make_voxels' values and returns them, x fastest.
Bytes write_h5(const fs::path& path, const H5Write& w, bool append = false) {
  const Bytes voxels = test::make_voxels(w.dims, w.type);
  test::write_h5(path, w, voxels, append);
  return voxels;
}

VolumeSpec h5_spec(const fs::path& path, const std::string& dataset = "/volume") {
  VolumeSpec s;
  s.kind = VolumeSpec::Kind::Hdf5;
  s.path = path;
  s.dataset = dataset;
  return s;
}

std::string h5_error(const VolumeSpec& spec) {
  return test::error_of([&] { open_volume(spec); });
}

TEST(Hdf5, ContiguousDatasetsOfEachTypeReadEveryVoxelXFastest) {
  test::TempDir dir;
  for (VoxelType t : {VoxelType::UInt8, VoxelType::UInt16, VoxelType::Int16, VoxelType::Float32}) {
    H5Write w;
    w.type = t;
    const Bytes voxels = write_h5(dir / "v.h5", w);
    const auto v = open_volume(h5_spec(dir / "v.h5"));
    EXPECT_EQ(v->info().dims, (Index3{5, 4, 3}));
    EXPECT_EQ(v->info().type, t);
    EXPECT_EQ(v->info().spacing, glm::dvec3(1.0));
    EXPECT_TRUE(test::read_all(*v) == voxels) << to_string(t);
  }
}

TEST(Hdf5, GzipChunkedBigEndianBoxesAcrossChunkEdgesMatchTheGrid) {
  test::TempDir dir;
  H5Write w;
  w.dims = {13, 11, 9};
  w.type = VoxelType::Int16;
  w.big_endian = true;
  w.chunk = std::array<std::uint64_t, 3>{4, 4, 4};
  w.gzip = 6;
  const Bytes voxels = write_h5(dir / "c.h5", w);
  const auto v = open_volume(h5_spec(dir / "c.h5"));
  EXPECT_TRUE(test::read_all(*v) == voxels);
  for (const GridBox& box : {GridBox{{3, 3, 3}, {5, 5, 5}}, GridBox{{0, 7, 2}, {13, 11, 9}},
                             GridBox{{4, 4, 4}, {8, 8, 8}}, GridBox{{11, 0, 0}, {13, 2, 9}}})
    EXPECT_TRUE(test::read_box(*v, box) == test::cut(voxels, w.dims, box, 2));
}

TEST(Hdf5, SpacingComesFromTheSpacingAttributeInZYXOrder) {
  test::TempDir dir;
  H5Write w;
  w.spacing_zyx = std::array<double, 3>{3.0, 2.0, 0.5};
  write_h5(dir / "s.h5", w);
  EXPECT_EQ(open_volume(h5_spec(dir / "s.h5"))->info().spacing, glm::dvec3(0.5, 2.0, 3.0));
  w.spacing_name = "element_size_um";
  write_h5(dir / "u.h5", w);
  EXPECT_EQ(open_volume(h5_spec(dir / "u.h5"))->info().spacing, glm::dvec3(0.5, 2.0, 3.0));
  VolumeSpec over = h5_spec(dir / "s.h5");
  over.spacing = glm::dvec3(1, 1, 4);  // the scene's spacing wins
  EXPECT_EQ(read_volume_info(over).spacing, glm::dvec3(1, 1, 4));
}

TEST(Hdf5, WithoutADatasetTheOnly3DOneIsReadAndSeveralAreNamed) {
  test::TempDir dir;
  H5Write w;
  w.name = "/fields/density";
  write_h5(dir / "one.h5", w);
  EXPECT_EQ(read_volume_info(h5_spec(dir / "one.h5", "")).dims, (Index3{5, 4, 3}));
  w.name = "/fields/pressure";
  write_h5(dir / "one.h5", w, true);
  const std::string e = h5_error(h5_spec(dir / "one.h5", ""));
  EXPECT_NE(e.find("2 3-D datasets (/fields/density, /fields/pressure): name one with \"dataset\""), std::string::npos)
      << e;
  EXPECT_EQ(read_volume_info(h5_spec(dir / "one.h5", "/fields/pressure")).dims, (Index3{5, 4, 3}));
}

TEST(Hdf5, BadFilesAndPathsAreRefusedNamingFileAndDataset) {
  test::TempDir dir;
  H5Write w;
  w.name = "/g/volume";
  write_h5(dir / "v.h5", w);
  const std::string file = "file " + (dir / "v.h5").string();
  EXPECT_EQ(h5_error(h5_spec(dir / "v.h5", "/g/nothing")),
            file + ": dataset /g/nothing: no such path (/g/nothing does not exist)");
  EXPECT_EQ(h5_error(h5_spec(dir / "v.h5", "/x/y")), file + ": dataset /x/y: no such path (/x does not exist)");
  EXPECT_EQ(h5_error(h5_spec(dir / "v.h5", "/g")), file + ": dataset /g: is a group, not a 3-D dataset");

  // A 2-D dataset and an int32 one.
  const hid_t f = H5Fopen((dir / "v.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  const hsize_t plane[2] = {4, 4}, cube[3] = {2, 2, 2};
  const hid_t s2 = H5Screate_simple(2, plane, nullptr), s3 = H5Screate_simple(3, cube, nullptr);
  H5Dclose(H5Dcreate2(f, "/flat", H5T_STD_U8LE, s2, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  H5Dclose(H5Dcreate2(f, "/wide", H5T_STD_I32LE, s3, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  H5Dclose(H5Dcreate2(f, "/double", H5T_IEEE_F64LE, s3, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  H5Sclose(s2);
  H5Sclose(s3);
  H5Fclose(f);
  EXPECT_EQ(h5_error(h5_spec(dir / "v.h5", "/flat")), file + ": dataset /flat: is 2-D, not a 3-D dataset");
  EXPECT_EQ(h5_error(h5_spec(dir / "v.h5", "/wide")),
            file + ": dataset /wide: voxel type int32 is not supported (one of: uint8, uint16, int16, float32)");
  EXPECT_NE(h5_error(h5_spec(dir / "v.h5", "/double")).find("voxel type float64 is not supported"), std::string::npos);

  test::write_file(dir / "not.h5", test::as_bytes(std::string(4096, 'x')));
  EXPECT_EQ(h5_error(h5_spec(dir / "not.h5")),
            "file " + (dir / "not.h5").string() + ": not an HDF5 file (no HDF5 signature)");
  EXPECT_EQ(h5_error(h5_spec(dir / "missing.h5")), "file " + (dir / "missing.h5").string() + ": no such file");
}

TEST(Hdf5, ATruncatedFileIsRefusedOrFailsItsReadNamingTheFile) {
  test::TempDir dir;
  H5Write w;
  w.dims = {64, 64, 16};  // 128 KiB of voxels, contiguous: they lie at the file's end
  write_h5(dir / "t.h5", w);
  fs::resize_file(dir / "t.h5", fs::file_size(dir / "t.h5") - 1000);
  const std::string e = h5_error(h5_spec(dir / "t.h5"));
  EXPECT_EQ(e.rfind("file " + (dir / "t.h5").string() + ": ", 0), 0u) << e;
  EXPECT_NE(e, "") << "a truncated file must not open silently";

  H5Write c = w;
  c.chunk = std::array<std::uint64_t, 3>{4, 16, 16};
  c.gzip = 1;
  write_h5(dir / "tc.h5", c);
  fs::resize_file(dir / "tc.h5", fs::file_size(dir / "tc.h5") * 2 / 3);
  const std::string ec = test::error_of([&] {
    const auto v = open_volume(h5_spec(dir / "tc.h5"));
    test::read_all(*v);
  });
  EXPECT_EQ(ec.rfind("file " + (dir / "tc.h5").string() + ": ", 0), 0u) << ec;
}

TEST(Hdf5, ConcurrentBoxReadsFromManyThreadsAllMatch) {
  test::TempDir dir;
  H5Write w;
  w.dims = {40, 36, 32};
  w.chunk = std::array<std::uint64_t, 3>{8, 8, 8};
  w.gzip = 1;
  const Bytes voxels = write_h5(dir / "m.h5", w);
  const auto v = open_volume(h5_spec(dir / "m.h5"));
  std::vector<std::thread> threads;
  std::atomic<int> wrong{0};
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&, t] {
      for (int i = 0; i < 20; ++i) {
        const std::int64_t x = (t * 5 + i) % 30, y = (t * 3 + i * 7) % 26, z = (i * 11) % 22;
        const GridBox box{{x, y, z}, {x + 10, y + 10, z + 10}};
        if (!(test::read_box(*v, box) == test::cut(voxels, w.dims, box, 2))) ++wrong;
      }
    });
  for (auto& th : threads) th.join();
  EXPECT_EQ(wrong.load(), 0);
}

}  // namespace
}  // namespace bc
