// The cache folder's size cap (--cache-max, $BRICKCAST_CACHE_MAX): least recently used files go
// first, a hit counts as a use, and what was just written, or used in the last minute, stays.
#include <fcntl.h>
#include <sys/stat.h>

#include <cstdlib>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "host/error.h"
#include "host/volume/decoded_copy.h"
#include "host/volume/volume_cache.h"
#include "tests/volume/test_files.h"

namespace bc {
namespace {

namespace fs = std::filesystem;
using test::Bytes;

// Points $XDG_CACHE_HOME at a scratch folder and sets the limit, both restored afterwards.
class CacheLimit : public ::testing::Test {
 protected:
  void SetUp() override {
    save("XDG_CACHE_HOME", xdg_);
    save("BRICKCAST_CACHE_MAX", max_);
    ::setenv("XDG_CACHE_HOME", (tmp_ / "cache").c_str(), 1);
    cache_ = tmp_ / "cache" / "brickcast";
    fs::create_directories(cache_);
  }
  void TearDown() override {
    restore("XDG_CACHE_HOME", xdg_);
    restore("BRICKCAST_CACHE_MAX", max_);
  }
  static void save(const char* name, std::optional<std::string>& to) {
    if (const char* v = std::getenv(name)) to = v;
  }
  static void restore(const char* name, const std::optional<std::string>& from) {
    if (from)
      ::setenv(name, from->c_str(), 1);
    else
      ::unsetenv(name);
  }
  static void limit_kib(double kib) { ::setenv("BRICKCAST_CACHE_MAX", std::to_string(kib / (1 << 20)).c_str(), 1); }

  // A cache file of `kib` KiB last used `hours_ago`.
  fs::path file(const std::string& name, int kib, double hours_ago) const {
    const fs::path p = cache_ / name;
    test::write_file(p, Bytes(std::size_t(kib) << 10));
    age(p, hours_ago);
    return p;
  }
  static void age(const fs::path& p, double hours_ago) {
    timespec now{};
    ::clock_gettime(CLOCK_REALTIME, &now);
    const timespec t{now.tv_sec - std::time_t(hours_ago * 3600), 0};
    const timespec times[2] = {t, t};
    ASSERT_EQ(::utimensat(AT_FDCWD, p.c_str(), times, 0), 0);
  }
  static std::time_t modified(const fs::path& p) {
    struct stat st {};
    EXPECT_EQ(::stat(p.c_str(), &st), 0) << p;
    return st.st_mtim.tv_sec;
  }
  // A gzip NRRD of 32^3 uint8 (32 KiB decoded): opening it for bricks writes a decoded copy.
  fs::path gzip_volume(const std::string& name) const {
    const fs::path p = tmp_ / name;
    test::write_file(p, test::concat(test::as_bytes("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 32 32 32\n"
                                                    "encoding: gzip\n\n"),
                                     test::gzip(test::make_voxels({32, 32, 32}, VoxelType::UInt8))));
    return p;
  }

  test::TempDir tmp_;
  fs::path cache_;
  std::optional<std::string> xdg_, max_;
};

TEST_F(CacheLimit, TheLeastRecentlyUsedFilesGoFirstAndTheNewEntryStays) {
  const auto oldest = file("a.decoded.raw", 100, 3), older = file("b.decoded.raw", 100, 2),
             old = file("c.decoded.raw", 100, 1);
  const auto lock = file("a.decoded.raw.lock", 0, 5), written = file("n.decoded.raw", 100, 4),
             meta = file("n.decoded.raw.json", 1, 4);
  limit_kib(250);
  trim_cache(written);
  EXPECT_FALSE(fs::exists(oldest));
  EXPECT_FALSE(fs::exists(older));
  EXPECT_TRUE(fs::exists(old)) << "removed once the folder held no more than the limit";
  EXPECT_TRUE(fs::exists(written) && fs::exists(meta)) << "the entry just written stays, though it is the oldest";
  EXPECT_TRUE(fs::exists(lock));
}

TEST_F(CacheLimit, AFileUsedInTheLastMinuteAndTheNewEntryStayEvenOverTheLimit) {
  const auto recent = file("r.decoded.raw", 100, 0), written = file("n.decoded.raw", 100, 1);
  limit_kib(10);
  trim_cache(written);
  EXPECT_TRUE(fs::exists(recent));
  EXPECT_TRUE(fs::exists(written));
}

TEST_F(CacheLimit, ACacheHitMarksTheDecodedCopyUsed) {
  const auto volume = gzip_volume("v.nrrd");
  open_brick_source(test::file_spec(volume));
  const fs::path copy = cache_path_for(cache_, volume, ".decoded.raw");
  ASSERT_TRUE(fs::exists(copy));
  age(copy, 2);
  const std::time_t before = modified(copy);
  open_brick_source(test::file_spec(volume));
  EXPECT_GT(modified(copy), before + 3600);
}

TEST_F(CacheLimit, DecodingASecondVolumeRemovesTheFirstsCopyUnderASmallLimit) {
  const auto first = gzip_volume("first.nrrd"), second = gzip_volume("second.nrrd");
  limit_kib(48);
  open_brick_source(test::file_spec(first));
  const fs::path first_copy = cache_path_for(cache_, first, ".decoded.raw");
  ASSERT_TRUE(fs::exists(first_copy));
  age(first_copy, 2);
  age(fs::path(first_copy.string() + ".json"), 2);
  open_brick_source(test::file_spec(second));
  EXPECT_FALSE(fs::exists(first_copy));
  EXPECT_TRUE(fs::exists(cache_path_for(cache_, second, ".decoded.raw")));
  // The first volume still opens: its copy is made again.
  EXPECT_EQ(test::read_all(*open_brick_source(test::file_spec(first))),
            test::make_voxels({32, 32, 32}, VoxelType::UInt8));
}

TEST_F(CacheLimit, ALimitThatIsNotASizeIsRefusedByName) {
  ::setenv("BRICKCAST_CACHE_MAX", "lots", 1);
  try {
    cache_limit_bytes();
    FAIL() << "BRICKCAST_CACHE_MAX=lots was taken";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("BRICKCAST_CACHE_MAX=lots"), std::string::npos) << e.what();
  }
  ::setenv("BRICKCAST_CACHE_MAX", "-1", 1);
  EXPECT_THROW(cache_limit_bytes(), Error);
}

}  // namespace
}  // namespace bc
