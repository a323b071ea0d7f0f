#include "tests/fuzz/fuzz_support.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

namespace bc::fuzz {

const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/brickcast-fuzz-XXXXXX";
    if (!::mkdtemp(pattern.data())) {
      std::perror("brickcast fuzz: mkdtemp");
      std::abort();
    }
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratch_dir(), ec);
    });
    return std::filesystem::path(pattern);
  }();
  return dir;
}

void write_file(const std::filesystem::path& path, std::span<const std::uint8_t> bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) {
    std::fprintf(stderr, "brickcast fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
}

void write_file(const std::filesystem::path& path, std::string_view text) {
  write_file(path, std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

std::vector<std::span<const std::uint8_t>> split_frames(std::span<const std::uint8_t> data, std::size_t max_frames) {
  std::vector<std::span<const std::uint8_t>> frames;
  std::size_t pos = 0;
  while (frames.size() < max_frames && (frames.empty() || pos < data.size())) {
    if (data.size() - pos < 2) {
      frames.push_back(data.subspan(pos));  // no room for a length: the rest is one frame
      break;
    }
    const std::size_t n = data[pos] | (std::size_t(data[pos + 1]) << 8);
    pos += 2;
    const std::size_t take = std::min(n, data.size() - pos);
    frames.push_back(data.subspan(pos, take));
    pos += take;
  }
  return frames;
}

}  // namespace bc::fuzz
