#include "host/volume/compressed_size.h"

#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>

#include <fstream>
#include <memory>
#include <vector>

#include "host/error.h"

namespace bc {

namespace {

using GzFile = std::unique_ptr<gzFile_s, int (*)(gzFile)>;

GzFile open_gz(const std::filesystem::path& path, std::int64_t offset = 0) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0 || ::lseek(fd, offset, SEEK_SET) != offset) {
    if (fd >= 0) ::close(fd);
    throw Error("file " + path.string() + ": cannot open");
  }
  GzFile file(gzdopen(fd, "rb"), gzclose);  // gzclose closes fd
  if (!file) {
    ::close(fd);
    throw Error("file " + path.string() + ": cannot open");
  }
  return file;
}

}  // namespace

std::string gzip_prefix(const std::filesystem::path& path, std::size_t max) {
  const GzFile file = open_gz(path);
  std::string s(max, '\0');
  const int n = gzread(file.get(), s.data(), static_cast<unsigned>(max));
  s.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
  return s;
}

std::int64_t gzip_decoded_size(const std::filesystem::path& path, std::int64_t offset, std::int64_t limit,
                               bool& intact) {
  const GzFile file = open_gz(path, offset);
  std::vector<char> chunk(1 << 20);
  std::int64_t total = 0;
  intact = true;
  while (total <= limit) {
    const int n = gzread(file.get(), chunk.data(), static_cast<unsigned>(chunk.size()));
    if (n < 0) {
      intact = false;
      break;
    }
    if (n == 0) {
      // gzread reports a stream cut short as a clean end; gzerror tells them apart.
      int err = Z_OK;
      gzerror(file.get(), &err);
      intact = err == Z_OK;
      break;
    }
    total += n;
  }
  return total;
}

std::int64_t zlib_decoded_size(const std::filesystem::path& path, std::int64_t offset, std::int64_t limit,
                               bool& intact) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("file " + path.string() + ": cannot open");
  in.seekg(offset);
  z_stream zs{};
  if (inflateInit(&zs) != Z_OK) throw Error("file " + path.string() + ": zlib initialisation failed");
  const std::unique_ptr<z_stream, int (*)(z_stream*)> guard(&zs, inflateEnd);
  std::vector<char> input(1 << 16), output(1 << 20);
  std::int64_t total = 0;
  int rc = Z_OK;
  while (rc != Z_STREAM_END && total <= limit) {
    in.read(input.data(), static_cast<std::streamsize>(input.size()));
    const auto got = in.gcount();
    if (got <= 0) break;
    zs.next_in = reinterpret_cast<Bytef*>(input.data());
    zs.avail_in = static_cast<uInt>(got);
    while (zs.avail_in > 0 && rc != Z_STREAM_END) {
      zs.next_out = reinterpret_cast<Bytef*>(output.data());
      zs.avail_out = static_cast<uInt>(output.size());
      rc = inflate(&zs, Z_NO_FLUSH);
      if (rc != Z_OK && rc != Z_STREAM_END && rc != Z_BUF_ERROR) {
        intact = false;
        return total;
      }
      total += static_cast<std::int64_t>(output.size() - zs.avail_out);
    }
  }
  intact = rc == Z_STREAM_END || total > limit;
  return total;
}

}  // namespace bc
