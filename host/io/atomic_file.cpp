#include "host/io/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <random>
#include <string>

#include "host/error.h"

namespace bc {

namespace {

constexpr std::string_view kSuffix = ".partial";

std::filesystem::path temporary_for(const std::filesystem::path& target, std::uint64_t nonce) {
  std::string name = ".";
  name += target.filename().string();
  name += '.';
  name += std::to_string(nonce);
  name += kSuffix;
  return target.parent_path() / name;
}

}  // namespace

AtomicFile::AtomicFile(std::filesystem::path target, mode_t mode) : target_(std::move(target)) {
  if (target_.filename().empty()) throw Error(target_.string() + ": not a file name");
  std::random_device rd;
  std::mt19937_64 rng((std::uint64_t(rd()) << 32) ^ rd() ^ std::uint64_t(::getpid()));
  for (int tries = 0; tries < 16; ++tries) {
    temp_ = temporary_for(target_, rng());
    fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, mode);
    if (fd_ >= 0) return;
    if (errno != EEXIST) break;
  }
  const int e = errno;
  temp_.clear();
  throw Error(target_.string() + ": cannot create a file beside it: " + std::strerror(e));
}

AtomicFile::~AtomicFile() {
  if (stream_)
    std::fclose(stream_);
  else if (fd_ >= 0)
    ::close(fd_);
  if (!committed_ && !temp_.empty()) ::unlink(temp_.c_str());
}

void AtomicFile::fail(const char* what, int error) {
  if (stream_)
    std::fclose(stream_);
  else if (fd_ >= 0)
    ::close(fd_);
  stream_ = nullptr;
  fd_ = -1;
  ::unlink(temp_.c_str());
  temp_.clear();
  throw Error(target_.string() + ": " + what + ": " + std::strerror(error));
}

void AtomicFile::write(const void* data, std::size_t size) {
  if (stream_) {
    if (std::fwrite(data, 1, size, stream_) != size) fail("cannot write", errno ? errno : EIO);
    return;
  }
  const auto* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd_, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("cannot write", n < 0 ? errno : ENOSPC);
    p += n;
    size -= std::size_t(n);
  }
}

std::FILE* AtomicFile::stream() {
  if (!stream_) {
    stream_ = ::fdopen(fd_, "wb");
    if (!stream_) fail("cannot open for writing", errno);
  }
  return stream_;
}

void AtomicFile::commit() {
  if (committed_) return;
  if (stream_ && std::fflush(stream_) != 0) fail("cannot write", errno);
  if (::fsync(fd_) != 0 && errno != EINVAL) fail("cannot write", errno);
  const int closed = stream_ ? std::fclose(stream_) : ::close(fd_);
  stream_ = nullptr;
  fd_ = -1;
  if (closed != 0) fail("cannot write", errno);
  if (::rename(temp_.c_str(), target_.c_str()) != 0) fail("cannot write", errno);
  committed_ = true;
}

void write_file_atomically(const std::filesystem::path& target, std::string_view content, mode_t mode) {
  AtomicFile f(target, mode);
  f.write(content);
  f.commit();
}

bool is_atomic_temporary(const std::filesystem::path& file) {
  const std::string name = file.filename().string();
  return name.size() > kSuffix.size() + 1 && name[0] == '.' && name.ends_with(kSuffix);
}

}  // namespace bc
