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

namespace bc {

namespace {

std::filesystem::path temporary_beside(const std::filesystem::path& file) {
  return file.parent_path() / ("." + file.filename().string() + ".partial");
}

void commit(const std::filesystem::path& tmp, const std::filesystem::path& file) {
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw Error(file.string() + ": cannot write: " + ec.message());
  }
}

double to_srgb(double c) { return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055; }

}  // namespace

void write_png(const std::filesystem::path& file, const Image& image, const std::array<double, 3>& background, bool srgb) {
  std::vector<unsigned char> rgb(static_cast<std::size_t>(image.width) * image.height * 3);
  for (std::size_t i = 0, n = std::size_t(image.width) * image.height; i < n; ++i) {
    const float* p = image.rgba.data() + 4 * i;
    for (int c = 0; c < 3; ++c) {
      double v = p[c] + (1.0 - p[3]) * background[c];
      v = std::clamp(srgb ? to_srgb(std::clamp(v, 0.0, 1.0)) : v, 0.0, 1.0);
      rgb[3 * i + c] = static_cast<unsigned char>(std::lround(v * 255.0));
    }
  }
  const auto tmp = temporary_beside(file);
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(tmp.c_str(), "wb"), &std::fclose);
  if (!f) throw Error(file.string() + ": cannot open for writing");
  std::unique_ptr<spng_ctx, void (*)(spng_ctx*)> ctx(spng_ctx_new(SPNG_CTX_ENCODER), &spng_ctx_free);
  spng_ihdr ihdr{};
  ihdr.width = static_cast<std::uint32_t>(image.width);
  ihdr.height = static_cast<std::uint32_t>(image.height);
  ihdr.bit_depth = 8;
  ihdr.color_type = SPNG_COLOR_TYPE_TRUECOLOR;
  int err = spng_set_png_file(ctx.get(), f.get());
  if (!err) err = spng_set_ihdr(ctx.get(), &ihdr);
  if (!err) err = spng_encode_image(ctx.get(), rgb.data(), rgb.size(), SPNG_FMT_PNG, SPNG_ENCODE_FINALIZE);
  const bool closed = std::fclose(f.release()) == 0;
  if (err || !closed) {
    std::filesystem::remove(tmp);
    throw Error(file.string() + ": PNG encoding failed: " + (err ? spng_strerror(err) : "write error"));
  }
  commit(tmp, file);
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
