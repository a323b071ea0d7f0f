#include "host/protocol/curve_keys.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <zmq.h>

#include "host/error.h"
#include "host/io/atomic_file.h"

namespace bc {

CurveKeys generate_key_pair() {
  char pub[41] = {}, sec[41] = {};
  if (zmq_curve_keypair(pub, sec) != 0) throw Error("keygen: this libzmq has no CURVE support");
  return {pub, sec};
}

void write_key_files(const std::string& name, const CurveKeys& keys, bool force) {
  const std::string key = name + ".key", pub = name + ".pub";
  for (const std::string& f : {key, pub}) {
    std::error_code ec;
    if (!force && std::filesystem::symlink_status(f, ec).type() != std::filesystem::file_type::not_found)
      throw Error(f + ": exists; brickcast keygen will not overwrite a key (--force replaces it)");
  }
  // The secret goes only into a file created 0600 (O_EXCL, never a link), renamed into place.
  write_file_atomically(key, "public " + keys.public_key + "\nsecret " + keys.secret_key + "\n", 0600);
  write_file_atomically(pub, keys.public_key + "\n", 0644);
}

namespace {
std::string checked(const std::string& file, const std::string& key, const char* what) {
  if (key.size() != 40) throw Error(file + ": " + what + " key is not 40 Z85 characters");
  return key;
}
}  // namespace

CurveKeys read_key_pair(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw Error(file + ": cannot open key file");
  CurveKeys k;
  std::string word, value;
  while (in >> word >> value) {
    if (word == "public")
      k.public_key = value;
    else if (word == "secret")
      k.secret_key = value;
  }
  if (k.public_key.empty() || k.secret_key.empty()) throw Error(file + ": not a key pair written by brickcast keygen");
  checked(file, k.public_key, "public");
  checked(file, k.secret_key, "secret");
  return k;
}

std::string read_public_key(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw Error(file + ": cannot open key file");
  std::string first, second;
  in >> first;
  if (first == "public") in >> second;
  return checked(file, first == "public" ? second : first, "public");
}

}  // namespace bc
