#pragma once
// Image output (contract §5). Both writers write to a temporary file beside the target and rename
// it into place, so a failed write never leaves a partial file under the requested name.
#include <array>
#include <filesystem>
#include <string>

#include "host/render/image.h"

namespace bc {

// The final image C + (1 - A) * background, 8-bit RGB (libspng); linear unless srgb.
void write_png(const std::filesystem::path& file, const Image& image, const std::array<double, 3>& background,
               bool srgb = false);

// Premultiplied C, A before the background as 32-bit float R, G, B, A (tinyexr), first
// scanline = row 0.
void write_exr(const std::filesystem::path& file, const Image& image);

// The same two encodings in memory (the viewer serves them). `fast` trades PNG size for speed
// (zlib level 1): for frames shown once.
std::string encode_png(const Image& image, const std::array<double, 3>& background, bool srgb = false,
                       bool fast = false);
std::string encode_exr(const Image& image);

// Reads an EXR written by write_exr back (tests, tools).
Image read_exr(const std::filesystem::path& file);

}  // namespace bc
