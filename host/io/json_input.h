#pragma once
// JSON from outside (scene files, --set values, the manager's scene message, cache files) is
// parsed only after a scan that bounds its size and nesting: nlohmann-json builds and prints
// values recursively, so 200,000 nested brackets would overflow the stack.
#include <cstddef>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace bc {

constexpr int kMaxJsonDepth = 64;
constexpr std::size_t kMaxJsonBytes = std::size_t(64) << 20;

// Throws bc::Error naming `source` when `text` is deeper than kMaxJsonDepth, larger than
// kMaxJsonBytes or not valid JSON.
nlohmann::json parse_json_input(std::string_view text, const std::string& source);
// The same, or std::nullopt-like discarded value instead of throwing for malformed text
// (for caches, where a bad file is only a miss).
nlohmann::json parse_json_or_discarded(std::string_view text);
// Reads a whole file (at most kMaxJsonBytes) and parses it; throws bc::Error naming it.
nlohmann::json read_json_file(const std::string& file);

// A value for an error message: scalars as JSON, containers by kind and size, at most ~120
// characters, and never by recursion.
std::string brief_json(const nlohmann::json& value);

}  // namespace bc
