#include "host/image_io/png_stream_writer.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include <spng.h>

#include "host/error.h"

namespace bc {

namespace {
double to_srgb(double c) { return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055; }
}  // namespace

void final_rgb_row(const float* p, int width, const std::array<double, 3>& background, bool srgb, unsigned char* rgb) {
  for (int x = 0; x < width; ++x, p += 4)
    for (int c = 0; c < 3; ++c) {
      double v = p[c] + (1.0 - p[3]) * background[c];
      v = std::clamp(srgb ? to_srgb(std::clamp(v, 0.0, 1.0)) : v, 0.0, 1.0);
      rgb[std::size_t(3) * x + c] = static_cast<unsigned char>(std::lround(v * 255.0));
    }
}

PngStreamWriter::PngStreamWriter(const std::filesystem::path& file, int width, int height,
                                 const std::array<double, 3>& background, bool srgb)
    : file_(file),
      width_(width),
      height_(height),
      background_(background),
      srgb_(srgb),
      out_(std::make_unique<AtomicFile>(file)),
      ctx_(spng_ctx_new(SPNG_CTX_ENCODER), &spng_ctx_free),
      row_(std::size_t(width) * 3) {
  if (!ctx_) fail("cannot create a PNG encoder");
  spng_ihdr ihdr{};
  ihdr.width = static_cast<std::uint32_t>(width);
  ihdr.height = static_cast<std::uint32_t>(height);
  ihdr.bit_depth = 8;
  ihdr.color_type = SPNG_COLOR_TYPE_TRUECOLOR;
  int err = spng_set_png_file(ctx_.get(), out_->stream());
  if (!err) err = spng_set_ihdr(ctx_.get(), &ihdr);
  // Progressive: the rows come through spng_encode_row; the PNG is finalised after the last.
  if (!err)
    err = spng_encode_image(ctx_.get(), nullptr, 0, SPNG_FMT_PNG, SPNG_ENCODE_PROGRESSIVE | SPNG_ENCODE_FINALIZE);
  if (err) fail(spng_strerror(err));
}

PngStreamWriter::~PngStreamWriter() {
  ctx_.reset();  // before the file it writes to; an unfinished file is removed with out_
}

void PngStreamWriter::fail(const std::string& why) {
  // libspng reports a failed write as a broken encoder state: say what the disk said instead.
  const int error = errno;
  if (out_ && std::ferror(out_->stream())) throw Error(file_.string() + ": cannot write: " + std::strerror(error));
  throw Error(file_.string() + ": PNG encoding failed: " + why);
}

void PngStreamWriter::write_rows(const Image& rows) {
  if (rows.width != width_ || next_row_ + rows.height > height_) fail("rows do not fit the image");
  for (int y = 0; y < rows.height; ++y) {
    final_rgb_row(rows.pixel(0, y), width_, background_, srgb_, row_.data());
    const int err = spng_encode_row(ctx_.get(), row_.data(), row_.size());
    ++next_row_;
    // The last row ends the image: libspng answers SPNG_EOI.
    if (err && !(err == SPNG_EOI && next_row_ == height_)) fail(spng_strerror(err));
  }
}

void PngStreamWriter::finish() {
  if (next_row_ != height_) fail(std::to_string(next_row_) + " of " + std::to_string(height_) + " rows written");
  ctx_.reset();
  out_->commit();
}

}  // namespace bc
