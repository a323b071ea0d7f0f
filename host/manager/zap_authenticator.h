#pragma once
// ZeroMQ's ZAP handler (RFC 27) for CURVE: accepts a connecting agent only when its public key
// is in the allow-list. Runs on its own thread for the lifetime of the object.
#include <atomic>
#include <mutex>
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

  // Handshakes refused: keys not in the allow-list, and banned ones.
  int refused() const { return refused_.load(); }
  // Refuses this key from now on (an agent that misbehaved), whatever routing id it comes back with.
  void ban(const std::string& z85_key);

 private:
  void run();

  zmq::socket_t socket_;
  std::set<std::string> allowed_;
  std::mutex mutex_;  // guards banned_: ban() is called from the manager's thread
  std::set<std::string> banned_;
  std::atomic<bool> stop_{false};
  std::atomic<int> refused_{0};
  std::jthread thread_;
};

// Reads an allow-list file: one Z85 public key per line, optionally followed by white space and
// a '#' comment; a line whose first word is not a 40-character key and starts with '#' is a
// comment. Z85 keys may themselves hold '#', so a '#' inside the key is part of it. Throws bc::Error.
std::vector<std::string> read_allowed_keys(const std::string& file);

}  // namespace bc
