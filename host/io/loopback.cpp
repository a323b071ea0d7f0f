#include "host/io/loopback.h"

#include <arpa/inet.h>

#include <cstring>
#include <string>

namespace bc {

bool is_loopback_host(std::string_view host) {
  if (host == "localhost") return true;
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  const std::string h(host);
  in_addr v4{};
  if (::inet_pton(AF_INET, h.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  in6_addr v6{};
  if (::inet_pton(AF_INET6, h.c_str(), &v6) == 1) return std::memcmp(&v6, &in6addr_loopback, sizeof v6) == 0;
  return false;
}

bool is_loopback_endpoint(std::string_view e) {
  if (e.starts_with("ipc://") || e.starts_with("inproc://")) return true;
  if (!e.starts_with("tcp://")) return false;
  const std::string_view address = e.substr(6);
  const auto colon = address.rfind(':');
  if (colon == std::string_view::npos) return false;
  return is_loopback_host(address.substr(0, colon));
}

}  // namespace bc
