#pragma once
// ZeroMQ's ZAP handler (RFC 27) for CURVE: accepts a connecting agent only when its public key
// is in the allow-list. Runs on its own thread for the lifetime of the object.
#include <atomic>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <zmq.hpp>

namespace bc {

class ZapAuthenticator {
 public:
  // allowed: Z85-encoded public keys (40 characters each).
  ZapAuthenticator(zmq::context_t& context, const std::vector<std::string>& allowed);
  ~ZapAuthenticator();
  ZapAuthenticator(const ZapAuthenticator&) = delete;
  ZapAuthenticator& operator=(const ZapAuthenticator&) = delete;

  int refused() const { return refused_.load(); }

 private:
  void run();

  zmq::socket_t socket_;
  std::set<std::string> allowed_;
  std::atomic<bool> stop_{false};
  std::atomic<int> refused_{0};
  std::jthread thread_;
};

// Reads an allow-list file: one Z85 public key per line ('#' starts a comment). Throws bc::Error.
std::vector<std::string> read_allowed_keys(const std::string& file);

}  // namespace bc
