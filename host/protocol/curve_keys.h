#pragma once
// CURVE key files written by `brickcast keygen NAME`: NAME.key (the pair, mode 0600) and
// NAME.pub (the public key alone, for allow-lists and for agents to name their manager).
#include <string>

namespace bc {

struct CurveKeys {
  std::string public_key;  // Z85, 40 characters
  std::string secret_key;
};

CurveKeys generate_key_pair();
// Refuses to replace an existing NAME.key or NAME.pub unless `force`.
void write_key_files(const std::string& name, const CurveKeys& keys, bool force = false);
CurveKeys read_key_pair(const std::string& file);      // NAME.key
std::string read_public_key(const std::string& file);  // NAME.pub (or the public line of NAME.key)

}  // namespace bc
