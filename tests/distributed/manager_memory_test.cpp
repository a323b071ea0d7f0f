// The manager never holds the volume and agents hold only their bricks (issue #5). In Shared mode
// the manager reads the header only and asks an agent for the window and brick ranges; agents
// read compressed files from a decoded raw copy. A gzip-compressed volume is decoded whole by
// any process that opens it, so a process that held its voxels would grow by at least the
// volume's size: manager and agent run as processes of their own and their peak RSS is bounded.
#include <gtest/gtest.h>

#include <zlib.h>

#include <cstdio>
#include <fstream>
#include <vector>

#include "host/image_io/image_writers.h"
#include "tests/distributed/distributed_fixture.h"
#include "tests/frame/child_process.h"

namespace bc {
namespace {

constexpr int kN = 320;  // float32 320^3: 131 MB decoded, a few hundred kB compressed

// An attached-data gzip NRRD whose value grows with z and has a ridge on the x = y diagonal.
std::filesystem::path write_compressed_volume(const std::filesystem::path& dir) {
  const auto path = dir / "big.nrrd";
  {
    std::ofstream h(path, std::ios::binary);
    h << "NRRD0004\ntype: float\ndimension: 3\nsizes: " << kN << " " << kN << " " << kN
      << "\nencoding: gzip\nendian: little\n\n";
  }
  gzFile gz = gzopen(path.c_str(), "ab1");
  EXPECT_NE(gz, nullptr);
  std::vector<float> slice(std::size_t(kN) * kN);
  for (int k = 0; k < kN; ++k) {
    for (int j = 0; j < kN; ++j)
      for (int i = 0; i < kN; ++i) slice[std::size_t(j) * kN + i] = float(k) + (i == j ? 40.0f : 0.0f);
    EXPECT_EQ(gzwrite(gz, slice.data(), unsigned(slice.size() * sizeof(float))), int(slice.size() * sizeof(float)));
  }
  gzclose(gz);
  return path;
}

class CompressedVolume : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::temp_path("manager_memory");
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    volume_file_ = write_compressed_volume(dir_);
    std::ofstream(scene_file()) << R"({
      "volume": {"file": ")" << volume_file_.string()
                                << R"("},
      "transfer_function": {"points": [[0, 0, 0, 0, 0], [0.5, 0.2, 0.4, 0.9, 0], [0.9, 1, 0.8, 0.3, 0.3], [1, 1, 1, 1, 0.6]]},
      "camera": {"projection": "orthographic", "eye": [700, -300, 500], "target": [160, 160, 160], "up": [0, 0, 1], "height": 600},
      "image": {"width": 48, "height": 40},
      "render": {"step": 2, "tau": 1, "brick_size": 64}
    })";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path scene_file() const { return dir_ / "scene.json"; }
  std::filesystem::path cache() const { return dir_ / "cache"; }

  struct Peaks {
    std::int64_t manager = 0, agent = 0;
  };
  // A manager process and one agent process (a 16 MiB brick cache), each on its own.
  Peaks render(const std::filesystem::path& exr, const std::string& data = "shared") const {
    const std::string endpoint = "ipc://" + (dir_ / "manager.sock").string();
    const std::vector<std::string> env{"XDG_CACHE_HOME=" + cache().string()};  // agents keep decoded copies there
    const pid_t manager = test::start_child({BRICKCAST_EXE, "manager", scene_file().string(), "--bind", endpoint, "-o",
                                             "", "--exr", exr.string(), "--wait-agents", "60", "--data", data},
                                            env);
    const pid_t agent = test::start_child(
        {BRICKCAST_EXE, "agent", "--connect", endpoint, "--device", "cpu", "--threads", "2", "--give-up", "60",
         "--brick-cache", "16", "--data-root", scene_file().parent_path().string()},
        env);
    Peaks p;
    p.manager = test::wait_child_peak(manager, "manager");
    p.agent = test::wait_child_peak(agent, "agent");
    return p;
  }

  static constexpr std::int64_t kVoxelBytes = std::int64_t(kN) * kN * kN * 4;
  std::filesystem::path dir_, volume_file_;
};

TEST_F(CompressedVolume, TheSharedModeManagerNeverLoadsItsVoxels) {
  const auto exr = dir_ / "out.exr";
  const Peaks p = render(exr);
  std::printf("manager peak RSS %.1f MB, volume %.1f MB decoded\n", p.manager / 1e6, kVoxelBytes / 1e6);
  EXPECT_LT(p.manager, kVoxelBytes / 2);

  // The window and ranges the agent surveyed give the in-process image exactly.
  Scene scene = load_scene(scene_file().string(), {});
  const auto volume = open_volume(scene.volume);
  EXPECT_LE(max_abs_difference(read_exr(exr), test::in_process_image(scene, *volume)), 1e-6);
}

TEST_F(CompressedVolume, AnAgentHoldsOnlyItsBricksOnceItHasADecodedCopy) {
  // The first run decodes the file (the agent's peak holds the whole volume once) and keeps a
  // raw copy; the second reads bricks from it, holding at most its 16 MiB brick cache.
  const Peaks first = render(dir_ / "first.exr");
  const Peaks second = render(dir_ / "second.exr");
  std::printf("agent peak RSS %.1f MB decoding, %.1f MB from the decoded copy; volume %.1f MB\n", first.agent / 1e6,
              second.agent / 1e6, kVoxelBytes / 1e6);
  EXPECT_GT(first.agent, kVoxelBytes) << "the first run must decode the whole volume";
  EXPECT_LT(second.agent, kVoxelBytes / 2);
  EXPECT_EQ(max_abs_difference(read_exr(dir_ / "first.exr"), read_exr(dir_ / "second.exr")), 0.0);
}

TEST_F(CompressedVolume, AnInlineModeManagerShipsBricksFromTheDecodedCopy) {
  // Inline mode must read voxels: a compressed file is decoded once into the raw copy, and from
  // then on the manager holds one brick at a time.
  const Peaks first = render(dir_ / "first.exr", "inline");
  const Peaks second = render(dir_ / "second.exr", "inline");
  std::printf("inline manager peak RSS %.1f MB decoding, %.1f MB from the decoded copy\n", first.manager / 1e6,
              second.manager / 1e6);
  EXPECT_GT(first.manager, kVoxelBytes);
  EXPECT_LT(second.manager, kVoxelBytes / 2);
  Scene scene = load_scene(scene_file().string(), {});
  const auto volume = open_volume(scene.volume);
  EXPECT_LE(max_abs_difference(read_exr(dir_ / "second.exr"), test::in_process_image(scene, *volume)), 1e-6);
}

}  // namespace
}  // namespace bc
