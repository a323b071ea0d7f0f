// AtomicFile: a file appears whole or not at all, whatever goes wrong while it is written.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "host/error.h"
#include "host/io/atomic_file.h"

namespace bc {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("brickcast_io_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string read_all(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

int temporaries_in(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += is_atomic_temporary(e.path()) ? 1 : 0;
  return n;
}

TEST(AtomicFile, ACommittedFileHoldsItsContentAndNoTemporaryIsLeft) {
  const fs::path d = fresh_dir("commit");
  write_file_atomically(d / "out.json", "{\"a\": 1}\n");
  EXPECT_EQ(read_all(d / "out.json"), "{\"a\": 1}\n");
  EXPECT_EQ(temporaries_in(d), 0);
}

TEST(AtomicFile, AnUncommittedFileLeavesNeitherTargetNorTemporary) {
  const fs::path d = fresh_dir("abandon");
  {
    AtomicFile f(d / "out.png");
    f.write("half an image");
    EXPECT_TRUE(fs::exists(f.temporary()));
  }
  EXPECT_FALSE(fs::exists(d / "out.png"));
  EXPECT_EQ(temporaries_in(d), 0);
}

TEST(AtomicFile, AnOldFileStaysUntouchedUntilTheNewOneIsComplete) {
  const fs::path d = fresh_dir("replace");
  write_file_atomically(d / "out.txt", "old");
  {
    AtomicFile f(d / "out.txt");
    f.write("new but unfinished");
    EXPECT_EQ(read_all(d / "out.txt"), "old");
  }
  EXPECT_EQ(read_all(d / "out.txt"), "old");
}

TEST(AtomicFile, ALinkAtTheTargetIsReplacedNotWrittenThrough) {
  const fs::path d = fresh_dir("link");
  write_file_atomically(d / "victim", "precious");
  fs::create_symlink(d / "victim", d / "out");
  write_file_atomically(d / "out", "written");
  EXPECT_EQ(read_all(d / "victim"), "precious");
  EXPECT_FALSE(fs::is_symlink(d / "out"));
  EXPECT_EQ(read_all(d / "out"), "written");
}

TEST(AtomicFile, TheModeAsked0600IsTheFilesMode) {
  const fs::path d = fresh_dir("mode");
  write_file_atomically(d / "secret.key", "secret", 0600);
  struct stat st {};
  ASSERT_EQ(::stat((d / "secret.key").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
}

TEST(AtomicFile, AFileSizeLimitFailsTheWriteNamingTheFileAndLeavesNothing) {
  const fs::path d = fresh_dir("fsize");
  // In a child: the limit (and SIGXFSZ ignored, so write() answers EFBIG) must not touch this process.
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    const rlimit lim{8192, 8192};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    int code = 3;
    try {
      write_file_atomically(d / "big.exr", std::string(100000, 'x'));
      code = 1;  // written past the limit: wrong
    } catch (const Error& e) {
      code = std::string(e.what()).find("big.exr") != std::string::npos ? 0 : 2;
    }
    ::_exit(code);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "1: no error; 2: error without the file name";
  EXPECT_FALSE(fs::exists(d / "big.exr"));
  EXPECT_EQ(temporaries_in(d), 0);
}

TEST(AtomicFile, AFolderThatCannotBeWrittenIsAClearError) {
  try {
    write_file_atomically("/nonexistent-folder/out.png", "x");
    FAIL() << "wrote into a missing folder";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-folder/out.png"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bc
