#pragma once
// Shared by the libFuzzer harnesses: a scratch folder per process (for parsers that read files)
// and a split of one input into message frames.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>
#include <vector>

namespace bc::fuzz {

// A fresh folder under $TMPDIR (default /tmp), made on first use and removed at exit.
const std::filesystem::path& scratch_dir();

// Writes `bytes` to `path` (truncating), or aborts: a harness that cannot write its input
// would silently test nothing.
void write_file(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);
void write_file(const std::filesystem::path& path, std::string_view text);

// Frames as tools write them for seeds (tests/fuzz/make_seeds.py): each is a u16 little-endian
// length then that many bytes; the last one may be cut short by the end of the input. At most
// `max_frames` (the rest of the input is dropped), at least one (possibly empty).
std::vector<std::span<const std::uint8_t>> split_frames(std::span<const std::uint8_t> data, std::size_t max_frames);

}  // namespace bc::fuzz
