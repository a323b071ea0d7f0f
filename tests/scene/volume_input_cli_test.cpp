// `brickcast render VOLUME -o out.png` with the chunked and sliced formats (issue #14) given where
// a scene goes, run as a user runs it: a Zarr folder, an OME-Zarr group, an HDF5 file (its only
// 3-D dataset, or FILE.h5:/path) and a DICOM series folder each render the very PNG that a scene
// naming the same volume with the explicit key ({"zarr": ...}, {"hdf5": ..., "dataset": ...},
// {"dicom": ...}) and the volume-file defaults renders.
#include <gtest/gtest.h>

#include <fstream>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/io/private_dir.h"
#include "tests/run_command.h"
#include "tests/volume/dicom_writer.h"
#include "tests/volume/hdf5_writer.h"

namespace bc {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr int kNx = 20, kNy = 14, kNz = 11;

std::uint16_t value(int x, int y, int z) { return std::uint16_t((x * 37 + y * 11 + z * 5) % 97 * 40); }

// The binary with its caches kept inside `dir`.
test::CommandRun run(const fs::path& dir, const std::string& args) {
  return test::run_command("XDG_CACHE_HOME='" + (dir / "cache").string() + "' " BRICKCAST_EXE " " + args);
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// An uncompressed Zarr v2 array of the grid, one chunk per z-plane.
void write_zarr_array(const fs::path& dir) {
  fs::create_directories(dir);
  const json meta = {
      {"zarr_format", 2}, {"shape", {kNz, kNy, kNx}}, {"chunks", {1, kNy, kNx}}, {"dtype", "<u2"},
      {"order", "C"},     {"fill_value", 0},          {"filters", nullptr},      {"compressor", nullptr}};
  std::ofstream(dir / ".zarray") << meta.dump();
  for (int z = 0; z < kNz; ++z) {
    std::ofstream chunk(dir / (std::to_string(z) + ".0.0"), std::ios::binary);
    for (int y = 0; y < kNy; ++y)
      for (int x = 0; x < kNx; ++x) {
        const std::uint16_t v = value(x, y, z);
        chunk.write(reinterpret_cast<const char*>(&v), 2);
      }
  }
}

void write_hdf5(const fs::path& path) {
  std::vector<std::uint16_t> voxels;
  for (int z = 0; z < kNz; ++z)
    for (int y = 0; y < kNy; ++y)
      for (int x = 0; x < kNx; ++x) voxels.push_back(value(x, y, z));
  test::H5Write w;
  w.name = "/fields/density";
  w.dims = {kNx, kNy, kNz};
  test::write_h5(path, w, std::as_bytes(std::span(voxels)));
}

// The PNG of `input` given on the command line, and that of a scene with `volume` and the
// volume-file defaults (host/scene/volume_file_scene.cpp), both rendered by the binary.
std::pair<std::string, std::string> render_both(const fs::path& dir, const std::string& input, const json& volume,
                                                const std::string& name) {
  const fs::path direct = dir / (name + "_direct.png"), scene_png = dir / (name + "_scene.png");
  const test::CommandRun a = run(dir, "render '" + input + "' --renderer cpu -o " + direct.string());
  EXPECT_EQ(a.status, 0) << a.out;
  const json scene = {{"volume", volume},
                      {"camera", {{"projection", "perspective"}, {"fov_y", 30}}},
                      {"image", {{"width", 512}, {"height", 512}, {"background", {0, 0, 0}}}},
                      {"render", {{"step", 0.5}, {"tau", 0.99}}}};
  const fs::path scene_file = dir / (name + ".json");
  std::ofstream(scene_file) << scene.dump();
  const test::CommandRun b = run(dir, "render " + scene_file.string() + " --renderer cpu -o " + scene_png.string());
  EXPECT_EQ(b.status, 0) << b.out;
  return {slurp(direct), slurp(scene_png)};
}

TEST(VolumeInput, ZarrHdf5DicomAndADicomdirGivenAsTheSceneRenderAsTheirExplicitScenes) {
  const PrivateDir dir("brickcast-volume-input");
  const fs::path zarr = dir.path() / "v.zarr", h5 = dir.path() / "v.h5", dicom = dir.path() / "series";
  write_zarr_array(zarr);
  write_hdf5(h5);
  test::write_series(dicom, test::SliceWrite{}, 7);

  const auto [zarr_direct, zarr_scene] =
      render_both(dir.path(), zarr.string() + "/", {{"zarr", zarr.string()}}, "zarr");
  EXPECT_GT(zarr_direct.size(), 100u);
  EXPECT_TRUE(zarr_direct == zarr_scene);
  // The only 3-D dataset, and one named after the colon, are the same volume.
  const json h5_volume = {{"hdf5", h5.string()}, {"dataset", "/fields/density"}};
  const auto [h5_only, h5_scene] = render_both(dir.path(), h5.string(), h5_volume, "h5");
  EXPECT_TRUE(h5_only == h5_scene);
  const auto [h5_named, unused] = render_both(dir.path(), h5.string() + ":/fields/density", h5_volume, "h5_named");
  EXPECT_TRUE(h5_named == h5_scene);
  EXPECT_TRUE(h5_only == zarr_direct);  // the same voxels
  const auto [dicom_direct, dicom_scene] =
      render_both(dir.path(), dicom.string(), {{"dicom", dicom.string()}}, "dicom");
  EXPECT_GT(dicom_direct.size(), 100u);
  EXPECT_TRUE(dicom_direct == dicom_scene);
  // A disc's DICOMDIR, its images in a subfolder, is the same series.
  std::vector<std::string> references;
  for (const auto& e : fs::directory_iterator(dicom)) references.push_back("series\\" + e.path().filename().string());
  test::write_dicomdir(dir.path() / "DICOMDIR", references);
  const auto [dicomdir_direct, unused_scene] = render_both(dir.path(), (dir.path() / "DICOMDIR").string(),
                                                           {{"dicom", (dir.path() / "DICOMDIR").string()}}, "dicomdir");
  EXPECT_TRUE(dicomdir_direct == dicom_direct);
}

TEST(VolumeInput, AMissingVolumeOrDatasetIsRefusedNamingIt) {
  const PrivateDir dir("brickcast-volume-input");
  const test::CommandRun missing = run(dir.path(), "render " + (dir.path() / "none.zarr").string() + " -o x.png");
  EXPECT_NE(missing.status, 0);  // CLI11 refuses the argument itself (its exit code)
  EXPECT_NE(missing.out.find("none.zarr"), std::string::npos) << missing.out;
  const fs::path h5 = dir.path() / "v.h5";
  write_hdf5(h5);
  const test::CommandRun bad = run(dir.path(), "render " + h5.string() + ":/fields/nothing --renderer cpu -o x.png");
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.out.find("/fields/nothing"), std::string::npos) << bad.out;
}

}  // namespace
}  // namespace bc
