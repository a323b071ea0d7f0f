#include "host/image_io/image_writers.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

#include <tinyexr.h>

#include "host/error.h"
#include "host/image_io/png_stream_writer.h"
#include "host/io/atomic_file.h"

namespace bc {

namespace {

}  // namespace

void write_png(const std::filesystem::path& file, const Image& image, const std::array<double, 3>& background, bool srgb) {
  PngStreamWriter png(file, image.width, image.height, background, srgb);
  png.write_rows(image);
  png.finish();
}

void write_exr(const std::filesystem::path& file, const Image& image) {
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
  // Encoded in memory, then written through AtomicFile: tinyexr's own file writer checks no
  // close or flush, so a full disk would leave a truncated EXR.
  unsigned char* bytes = nullptr;
  const char* err = nullptr;
  const std::size_t size = SaveEXRImageToMemory(&exr, &header, &bytes, &err);
  const std::unique_ptr<unsigned char, void (*)(void*)> owned(bytes, &std::free);
  if (size == 0) {
    const std::string message = err ? err : "unknown error";
    FreeEXRErrorMessage(err);
    throw Error(file.string() + ": EXR encoding failed: " + message);
  }
  write_file_atomically(file, std::string_view(reinterpret_cast<const char*>(bytes), size));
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
