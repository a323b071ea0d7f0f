#pragma once
// Decodes a PNG file for the tests with libspng: byte-equal files prove nothing when both are
// empty or broken, so the tests check that what they compare is a PNG of the right size.
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <vector>

#include <spng.h>

namespace bc::test {

struct DecodedPng {
  std::uint32_t width = 0, height = 0;
  std::vector<unsigned char> rgb;  // 8-bit RGB, row 0 first
};

// Empty when the file is missing, empty or not a valid PNG.
inline std::optional<DecodedPng> decode_png(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
  if (bytes.empty()) return std::nullopt;
  spng_ctx* ctx = spng_ctx_new(0);
  if (!ctx) return std::nullopt;
  std::optional<DecodedPng> out;
  spng_ihdr ihdr{};
  std::size_t size = 0;
  if (spng_set_png_buffer(ctx, bytes.data(), bytes.size()) == 0 && spng_get_ihdr(ctx, &ihdr) == 0 &&
      spng_decoded_image_size(ctx, SPNG_FMT_RGB8, &size) == 0) {
    DecodedPng png{ihdr.width, ihdr.height, std::vector<unsigned char>(size)};
    if (spng_decode_image(ctx, png.rgb.data(), png.rgb.size(), SPNG_FMT_RGB8, 0) == 0) out = std::move(png);
  }
  spng_ctx_free(ctx);
  return out;
}

}  // namespace bc::test
