#pragma once
// Integrity checks for compressed volumes: ITK's NIfTI and MetaImage readers accept truncated
// compressed data silently (the missing voxels come back as garbage), so we count the
// decompressed bytes first, without keeping them.
#include <cstdint>
#include <filesystem>
#include <string>

namespace bc {

// Decompresses `path` from byte `offset` on (gzip, concatenated members allowed) without keeping the output and
// returns how many bytes it holds, stopping early once more than `limit` bytes are seen.
// A stream that ends early or is corrupt returns the bytes decoded before the damage and sets
// `intact` to false.
std::int64_t gzip_decoded_size(const std::filesystem::path& path, std::int64_t offset, std::int64_t limit,
                               bool& intact);

// The same for a zlib stream (MetaImage CompressedData) starting `offset` bytes into `path`.
std::int64_t zlib_decoded_size(const std::filesystem::path& path, std::int64_t offset, std::int64_t limit,
                               bool& intact);

// The first `max` decompressed bytes (fewer if the stream is shorter).
std::string gzip_prefix(const std::filesystem::path& path, std::size_t max);

}  // namespace bc
