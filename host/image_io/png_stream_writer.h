#pragma once
// A PNG written row by row (libspng's progressive encoding), so an image need never be in memory
// whole: the final image C + (1 - A) * background, 8-bit RGB, linear unless srgb (contract §5).
// Written through an AtomicFile (host/io/atomic_file.h) and renamed into place by finish();
// destroyed unfinished, it removes the temporary file and the target is untouched.
#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

#include "host/io/atomic_file.h"
#include "host/render/image.h"

struct spng_ctx;

namespace bc {

// contract §5: one row of the final image, C + (1 - A) * background as 8-bit RGB (linear unless
// srgb), from `width` premultiplied RGBA pixels. The one copy of the rule, for files and memory.
void final_rgb_row(const float* rgba, int width, const std::array<double, 3>& background, bool srgb,
                   unsigned char* rgb);

class PngStreamWriter {
 public:
  PngStreamWriter(const std::filesystem::path& file, int width, int height, const std::array<double, 3>& background,
                  bool srgb);
  ~PngStreamWriter();
  PngStreamWriter(const PngStreamWriter&) = delete;
  PngStreamWriter& operator=(const PngStreamWriter&) = delete;

  // The next rows of the image, top to bottom: `rows` is premultiplied RGBA of the image's width.
  void write_rows(const Image& rows);
  // After the last row: closes the file and renames it into place.
  void finish();
  int rows_written() const { return next_row_; }

 private:
  [[noreturn]] void fail(const std::string& why);

  std::filesystem::path file_;
  int width_, height_;
  std::array<double, 3> background_;
  bool srgb_;
  std::unique_ptr<AtomicFile> out_;
  std::unique_ptr<spng_ctx, void (*)(spng_ctx*)> ctx_;
  std::vector<unsigned char> row_;
  int next_row_ = 0;
};

}  // namespace bc
