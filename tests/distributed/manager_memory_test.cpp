// The manager never holds the volume (issue #5): in Shared mode it reads the header only and
// asks an agent for the window and brick ranges. A gzip-compressed volume would be decoded whole
// by any process that opened it, so a manager that read its voxels would grow by at least the
// volume's size; the test runs the manager as its own process and bounds its peak RSS.
#include <gtest/gtest.h>

#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <zlib.h>

#include <cstdio>
#include <fstream>
#include <vector>

#include "host/image_io/image_writers.h"
#include "tests/distributed/distributed_fixture.h"

extern char** environ;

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

pid_t spawn(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ), 0);
  return pid;
}

TEST(ManagerMemory, SharedModeManagerNeverLoadsTheVoxelsOfACompressedVolume) {
  const std::filesystem::path dir = test::temp_path("manager_memory");
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto volume_file = write_compressed_volume(dir);
  const std::int64_t voxel_bytes = std::int64_t(kN) * kN * kN * 4;
  const auto scene_file = dir / "scene.json";
  std::ofstream(scene_file) << R"({
    "volume": {"file": ")" << volume_file.string() << R"("},
    "transfer_function": {"points": [[0, 0, 0, 0, 0], [0.5, 0.2, 0.4, 0.9, 0], [0.9, 1, 0.8, 0.3, 0.3], [1, 1, 1, 1, 0.6]]},
    "camera": {"projection": "orthographic", "eye": [700, -300, 500], "target": [160, 160, 160], "up": [0, 0, 1], "height": 600},
    "image": {"width": 48, "height": 40},
    "render": {"step": 2, "tau": 1, "brick_size": 64}
  })";
  const std::string endpoint = "ipc://" + (dir / "manager.sock").string();
  const auto exr = dir / "out.exr";
  const pid_t manager = spawn({BRICKCAST_EXE, "manager", scene_file.string(), "--bind", endpoint, "-o", "",
                               "--exr", exr.string(), "--wait-agents", "60"});
  const pid_t agent = spawn({BRICKCAST_EXE, "agent", "--connect", endpoint, "--device", "cpu", "--threads", "2", "--give-up", "60"});
  int status = 0;
  rusage usage{};
  ASSERT_EQ(wait4(manager, &status, 0, &usage), manager);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "manager status " << status;
  int agent_status = 0;
  waitpid(agent, &agent_status, 0);
  const std::int64_t peak = std::int64_t(usage.ru_maxrss) * 1024;  // ru_maxrss is in KiB
  std::printf("manager peak RSS %.1f MB, volume %.1f MB decoded\n", peak / 1e6, voxel_bytes / 1e6);
  EXPECT_LT(peak, voxel_bytes / 2);

  // The window and ranges the agent surveyed give the in-process image exactly.
  Scene scene = load_scene(scene_file.string(), {});
  const auto volume = open_volume(scene.volume);
  EXPECT_LE(max_abs_difference(read_exr(exr), test::in_process_image(scene, *volume)), 1e-6);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace bc
