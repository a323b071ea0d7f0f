#include "host/image_io/image_writers.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

#include <spng.h>
#include <tinyexr.h>

#include "host/error.h"
#include "host/image_io/png_stream_writer.h"
#include "host/io/atomic_file.h"

namespace bc {

void write_png(const std::filesystem::path& file, const Image& image, const std::array<double, 3>& background,
               bool srgb) {
  PngStreamWriter png(file, image.width, image.height, background, srgb);
  png.write_rows(image);
  png.finish();
}

std::string encode_png(const Image& image, const std::array<double, 3>& background, bool srgb, bool fast) {
  const std::unique_ptr<spng_ctx, void (*)(spng_ctx*)> ctx(spng_ctx_new(SPNG_CTX_ENCODER), &spng_ctx_free);
  if (!ctx) throw Error("PNG encoding failed: cannot create an encoder");
  std::vector<unsigned char> rgb(std::size_t(image.width) * image.height * 3);
  for (int y = 0; y < image.height; ++y)
    final_rgb_row(image.pixel(0, y), image.width, background, srgb, rgb.data() + std::size_t(y) * image.width * 3);
  spng_ihdr ihdr{};
  ihdr.width = static_cast<std::uint32_t>(image.width);
  ihdr.height = static_cast<std::uint32_t>(image.height);
  ihdr.bit_depth = 8;
  ihdr.color_type = SPNG_COLOR_TYPE_TRUECOLOR;
  int err = spng_set_option(ctx.get(), SPNG_ENCODE_TO_BUFFER, 1);
  if (!err && fast) err = spng_set_option(ctx.get(), SPNG_IMG_COMPRESSION_LEVEL, 1);
  if (!err) err = spng_set_ihdr(ctx.get(), &ihdr);
  if (!err) err = spng_encode_image(ctx.get(), rgb.data(), rgb.size(), SPNG_FMT_PNG, SPNG_ENCODE_FINALIZE);
  if (err) throw Error(std::string("PNG encoding failed: ") + spng_strerror(err));
  std::size_t size = 0;
  const std::unique_ptr<void, void (*)(void*)> bytes(spng_get_png_buffer(ctx.get(), &size, &err), &std::free);
  if (!bytes) throw Error(std::string("PNG encoding failed: ") + spng_strerror(err));
  return std::string(static_cast<const char*>(bytes.get()), size);
}

void write_exr(const std::filesystem::path& file, const Image& image) {
  // Encoded in memory, then written through AtomicFile: tinyexr's own file writer checks no
  // close or flush, so a full disk would leave a truncated EXR.
  std::string bytes;
  try {
    bytes = encode_exr(image);
  } catch (const Error& e) {
    throw Error(file.string() + ": " + e.what());
  }
  write_file_atomically(file, bytes);
}

std::string encode_exr(const Image& image) {
  const std::size_t n = std::size_t(image.width) * image.height;
  // tinyexr wants planar channels; EXR viewers expect them in A, B, G, R name order.
  std::vector<float> planes[4];
  for (auto& p : planes) p.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 4; ++c) planes[c][i] = image.rgba[4 * i + c];
  float* channels[4] = {planes[3].data(), planes[2].data(), planes[1].data(), planes[0].data()};
  EXRHeader header;
  InitEXRHeader(&header);
  EXRImage exr;
  InitEXRImage(&exr);
  exr.num_channels = 4;
  exr.images = reinterpret_cast<unsigned char**>(channels);
  exr.width = image.width;
  exr.height = image.height;
  EXRChannelInfo info[4] = {};
  const char* names[4] = {"A", "B", "G", "R"};
  int types[4], requested[4];
  for (int c = 0; c < 4; ++c) {
    std::snprintf(info[c].name, sizeof info[c].name, "%s", names[c]);
    types[c] = TINYEXR_PIXELTYPE_FLOAT;
    requested[c] = TINYEXR_PIXELTYPE_FLOAT;
  }
  header.num_channels = 4;
  header.channels = info;
  header.pixel_types = types;
  header.requested_pixel_types = requested;
  header.compression_type = TINYEXR_COMPRESSIONTYPE_ZIP;
  unsigned char* bytes = nullptr;
  const char* err = nullptr;
  const std::size_t size = SaveEXRImageToMemory(&exr, &header, &bytes, &err);
  const std::unique_ptr<unsigned char, void (*)(void*)> owned(bytes, &std::free);
  if (size == 0) {
    const std::string message = err ? err : "unknown error";
    FreeEXRErrorMessage(err);
    throw Error("EXR encoding failed: " + message);
  }
  return std::string(reinterpret_cast<const char*>(bytes), size);
}

Image read_exr(const std::filesystem::path& file) {
  float* rgba = nullptr;
  int w = 0, h = 0;
  const char* err = nullptr;
  if (LoadEXR(&rgba, &w, &h, file.c_str(), &err) != TINYEXR_SUCCESS) {
    const std::string message = err ? err : "unknown error";
    FreeEXRErrorMessage(err);
    throw Error(file.string() + ": EXR read failed: " + message);
  }
  Image image(w, h);
  std::copy(rgba, rgba + std::size_t(w) * h * 4, image.rgba.begin());
  std::free(rgba);
  return image;
}

}  // namespace bc
