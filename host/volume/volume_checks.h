#pragma once
// Checks every source applies before trusting a header or a scene: contract §1 dims >= 2, finite
// positive spacing, and byte counts computed in 64 bits with overflow checks, so that no
// allocation or file offset is ever sized by an unchecked number.
#include <cstdint>
#include <string>

#include "host/volume/volume_info.h"
#include "host/volume/volume_spec.h"

namespace bc {

// The most a source may decode into memory (compressed files); beyond it the file is refused.
inline constexpr std::int64_t kMaxDecodedBytes = std::int64_t{16} << 30;

// a * b, or a bc::Error naming `what` if it overflows int64 (or either is negative).
std::int64_t checked_mul(std::int64_t a, std::int64_t b, const std::string& what);
std::int64_t checked_add(std::int64_t a, std::int64_t b, const std::string& what);

// Bytes of a dense dims[0] x dims[1] x dims[2] grid of `type`, overflow-checked.
std::int64_t grid_bytes(const Index3& dims, VoxelType type, const std::string& what);

// "301x370x316"
std::string dims_string(const Index3& dims);

// Throws unless every axis has >= 2 points (contract §1) and spacing is finite and > 0.
// `what` names the file or scene key at fault.
void validate_info(const VolumeInfo& info, const std::string& what);

// Applies the scene's spacing/origin overrides (they win over the file's header).
void apply_overrides(VolumeInfo& info, const VolumeSpec& spec);

}  // namespace bc
