#pragma once
// Little-endian field packing for the fixed message headers (docs/protocol.md). The reader
// checks every length before it reads, so a short or long frame is an error, never a crash.
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace bc::wire {

static_assert(std::endian::native == std::endian::little, "brickcast's wire format assumes a little-endian host");

class Writer {
 public:
  template <typename T>
  requires std::is_arithmetic_v<T> Writer& put(T v) {
    const auto* p = reinterpret_cast<const std::byte*>(&v);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
    return *this;
  }
  std::vector<std::byte> take() { return std::move(bytes_); }
  std::size_t size() const { return bytes_.size(); }

 private:
  std::vector<std::byte> bytes_;
};

class Reader {
 public:
  Reader(const void* data, std::size_t size) : p_(static_cast<const std::byte*>(data)), n_(size) {}

  template <typename T>
  requires std::is_arithmetic_v<T>
  bool get(T& v) {
    if (n_ - pos_ < sizeof(T) || pos_ > n_) return false;
    std::memcpy(&v, p_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  bool at_end() const { return pos_ == n_; }

 private:
  const std::byte* p_;
  std::size_t n_;
  std::size_t pos_ = 0;
};

}  // namespace bc::wire
