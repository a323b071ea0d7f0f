#pragma once
// Every file brickcast writes (images, stats, caches, keys) appears complete or not at all: it is
// written to a fresh temporary beside its final name (created O_EXCL | O_NOFOLLOW, so a planted
// link or a second writer is never followed or shared), flushed, fsynced and closed with every
// error checked, then renamed into place. A failure on any step, a full disk or a file-size
// limit included, removes the temporary and throws bc::Error naming the file.
#include <sys/types.h>

#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <string_view>

namespace bc {

class AtomicFile {
 public:
  // `mode`: the permissions the file is created with (before the umask).
  explicit AtomicFile(std::filesystem::path target, mode_t mode = 0644);
  ~AtomicFile();  // removes the temporary unless committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, std::size_t size);
  void write(std::string_view text) { write(text.data(), text.size()); }
  // A stdio stream over the temporary, for libraries that write through FILE* (libspng).
  std::FILE* stream();
  // Flush, fsync, close and rename; the file is in place when this returns.
  void commit();

  const std::filesystem::path& target() const { return target_; }
  const std::filesystem::path& temporary() const { return temp_; }

 private:
  [[noreturn]] void fail(const char* what, int error);

  std::filesystem::path target_, temp_;
  int fd_ = -1;
  std::FILE* stream_ = nullptr;
  bool committed_ = false;
};

// The whole content at once.
void write_file_atomically(const std::filesystem::path& target, std::string_view content, mode_t mode = 0644);

// The prefix every temporary starts with: `.NAME.` beside NAME (tests look for leftovers).
bool is_atomic_temporary(const std::filesystem::path& file);

}  // namespace bc
