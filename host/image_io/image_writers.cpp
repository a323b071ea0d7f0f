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

namespace bc {

namespace {

std::filesystem::path temporary_beside(const std::filesystem::path& file) {
  std::string name = ".";  // appended: GCC 12 warns (-Wrestrict, a false positive) on "." + string
  name += file.filename().string();
  name += ".partial";
  return file.parent_path() / name;
}

void commit(const std::filesystem::path& tmp, const std::filesystem::path& file) {
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw Error(file.string() + ": cannot write: " + ec.message());
  }
}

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
  const auto tmp = temporary_beside(file);
  const char* err = nullptr;
  if (SaveEXRImageToFile(&exr, &header, tmp.c_str(), &err) != TINYEXR_SUCCESS) {
    const std::string message = err ? err : "unknown error";
    FreeEXRErrorMessage(err);
    std::filesystem::remove(tmp);
    throw Error(file.string() + ": EXR write failed: " + message);
  }
  commit(tmp, file);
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
