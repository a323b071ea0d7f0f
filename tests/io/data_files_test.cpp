// host/io/data_files.h: the binary's shipped files are found from its own place (installed
// prefix or build tree), an override wins, and a missing file names every place looked in.
#include "host/io/data_files.h"

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "host/error.h"

namespace fs = std::filesystem;

namespace {

struct Folder {
  fs::path path = fs::temp_directory_path() / ("brickcast_data_files_test_" + std::to_string(::getpid()) + "_" +
                                               ::testing::UnitTest::GetInstance()->current_test_info()->name());
  Folder() { fs::create_directories(path); }
  ~Folder() { fs::remove_all(path); }
};

void touch(const fs::path& p) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << "x";
}

struct NoOverride {
  NoOverride() { ::unsetenv("BRICKCAST_DATA_DIR"); }
  ~NoOverride() { ::unsetenv("BRICKCAST_DATA_DIR"); }
};

}  // namespace

TEST(DataFiles, AnInstalledBinaryFindsShareBesideBin) {
  NoOverride env;
  Folder prefix;
  touch(prefix.path / "bin/brickcast");
  touch(prefix.path / "share/brickcast/slurm/brickcast-agent.sbatch");
  EXPECT_EQ(bc::data_file("slurm/brickcast-agent.sbatch", prefix.path / "bin/brickcast"),
            prefix.path / "share/brickcast/slurm/brickcast-agent.sbatch");
}

TEST(DataFiles, ABuildTreeBinaryFindsShareInItsOwnFolder) {
  NoOverride env;
  Folder build;
  touch(build.path / "brickcast");
  touch(build.path / "share/brickcast/plot_study.py");
  EXPECT_EQ(bc::data_file("plot_study.py", build.path / "brickcast"), build.path / "share/brickcast/plot_study.py");
}

TEST(DataFiles, AMovedPrefixStillFindsItsFiles) {
  NoOverride env;
  Folder root;
  touch(root.path / "a/bin/brickcast");
  touch(root.path / "a/share/brickcast/plot_simulation.py");
  fs::rename(root.path / "a", root.path / "b");
  EXPECT_EQ(bc::data_file("plot_simulation.py", root.path / "b/bin/brickcast"),
            root.path / "b/share/brickcast/plot_simulation.py");
}

TEST(DataFiles, TheEnvironmentOverrideWins) {
  Folder prefix, other;
  touch(prefix.path / "share/brickcast/plot_study.py");
  touch(other.path / "plot_study.py");
  ::setenv("BRICKCAST_DATA_DIR", other.path.c_str(), 1);
  const fs::path found = bc::data_file("plot_study.py", prefix.path / "bin/brickcast");
  ::unsetenv("BRICKCAST_DATA_DIR");
  EXPECT_EQ(found, other.path / "plot_study.py");
}

TEST(DataFiles, AMissingFileNamesEveryPlaceLookedIn) {
  NoOverride env;
  Folder prefix;
  touch(prefix.path / "bin/brickcast");
  try {
    bc::data_file("slurm/brickcast-agent.sbatch", prefix.path / "bin/brickcast");
    FAIL() << "no error";
  } catch (const bc::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find((prefix.path / "share/brickcast/slurm/brickcast-agent.sbatch").string()), std::string::npos) << m;
    EXPECT_NE(m.find((prefix.path / "bin/share/brickcast/slurm/brickcast-agent.sbatch").string()), std::string::npos)
        << m;
    EXPECT_NE(m.find("BRICKCAST_DATA_DIR"), std::string::npos) << m;
  }
}

TEST(DataFiles, TheRunningTestFindsItsOwnExecutable) {
  EXPECT_EQ(bc::this_executable().filename(), "brickcast_io_tests");
}
