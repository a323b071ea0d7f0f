// host/io/loopback.h: the one rule for "reaches only this machine", for HTTP hosts and ZeroMQ
// endpoints alike.
#include "host/io/loopback.h"

#include <gtest/gtest.h>

TEST(Loopback, HostsOf127Slash8TheIpv6LoopbackAndLocalhostAreLoopback) {
  for (const char* h : {"localhost", "127.0.0.1", "127.1.2.3", "::1", "[::1]"})
    EXPECT_TRUE(bc::is_loopback_host(h)) << h;
}

TEST(Loopback, OtherAddressesAndNamesThatOnlyLookLikeLoopbackAreNot) {
  for (const char* h : {"0.0.0.0", "::", "10.0.0.1", "128.0.0.1", "127.example.org", "localhost.example.org", "", "::2",
                        "[::1", "example.org"})
    EXPECT_FALSE(bc::is_loopback_host(h)) << h;
}

TEST(Loopback, EndpointsAreLoopbackByTransportOrByTheirTcpHost) {
  for (const char* e :
       {"ipc:///tmp/m.sock", "inproc://x", "tcp://127.0.0.1:5555", "tcp://localhost:5555", "tcp://[::1]:5555"})
    EXPECT_TRUE(bc::is_loopback_endpoint(e)) << e;
  for (const char* e : {"tcp://0.0.0.0:5555", "tcp://*:5555", "tcp://10.1.1.1:5555", "tcp://127.example.org:5555",
                        "tcp://127.0.0.1", "udp://127.0.0.1:5555", "pgm://127.0.0.1:5555"})
    EXPECT_FALSE(bc::is_loopback_endpoint(e)) << e;
}
