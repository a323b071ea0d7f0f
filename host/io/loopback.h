#pragma once
// Whether an address reaches only this machine: one rule for the viewer's HTTP bind and the
// manager's ZeroMQ endpoints (without CURVE, or a token, both refuse anything else).
#include <string_view>

namespace bc {

// "localhost", an IPv4 literal 127.x.y.z or the IPv6 literal ::1 (bracketed or not). A name
// that only starts like an address ("127.example.org") is not loopback.
bool is_loopback_host(std::string_view host);

// A ZeroMQ endpoint: ipc:// and inproc:// are local; tcp://HOST:PORT is when HOST is.
bool is_loopback_endpoint(std::string_view endpoint);

}  // namespace bc
