#include "host/manager/zap_authenticator.h"

#include <fstream>
#include <sstream>

#include <spdlog/spdlog.h>
#include <zmq_addon.hpp>

#include "host/error.h"
#include "host/protocol/zmq_transport.h"

namespace bc {

ZapAuthenticator::ZapAuthenticator(zmq::context_t& context, const std::vector<std::string>& allowed)
    : socket_(context, zmq::socket_type::rep), allowed_(allowed.begin(), allowed.end()) {
  socket_.set(zmq::sockopt::linger, 0);
  socket_.bind("inproc://zeromq.zap.01");  // must exist before the first CURVE handshake
  thread_ = std::jthread([this] { run(); });
}

ZapAuthenticator::~ZapAuthenticator() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void ZapAuthenticator::run() {
  while (!stop_) {
    zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
    protocol::poll(&item, 1, std::chrono::milliseconds(100));
    if (!(item.revents & ZMQ_POLLIN)) continue;
    std::vector<zmq::message_t> req;
    if (!zmq::recv_multipart(socket_, std::back_inserter(req))) continue;
    // version, request id, domain, address, identity, mechanism, credentials...
    std::string status = "400", text = "refused";
    std::string user;
    if (req.size() >= 7 && req[5].to_string() == "CURVE" && req[6].size() == 32) {
      char z85[41] = {};
      zmq_z85_encode(z85, static_cast<const std::uint8_t*>(req[6].data()), 32);
      bool banned;
      {
        std::lock_guard lock(mutex_);
        banned = banned_.count(z85) > 0;
      }
      if (banned) {
        ++refused_;
        spdlog::warn("manager: refused banned agent key {}", z85);
      } else if (allowed_.count(z85)) {
        status = "200", text = "OK", user = z85;
      } else {
        ++refused_;
        spdlog::warn("manager: refused an agent whose key {} is not in the allow-list", z85);
      }
    }
    std::vector<zmq::message_t> rep;
    rep.emplace_back(std::string("1.0"));
    rep.emplace_back(req.size() > 1 ? req[1].to_string() : std::string());
    rep.emplace_back(status);
    rep.emplace_back(text);
    rep.emplace_back(user);
    rep.emplace_back();
    zmq::send_multipart(socket_, rep);
  }
}

void ZapAuthenticator::ban(const std::string& z85_key) {
  std::lock_guard lock(mutex_);
  banned_.insert(z85_key);
}

std::vector<std::string> read_allowed_keys(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw Error(file + ": cannot open the allow-list of agent keys");
  std::vector<std::string> keys;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    std::istringstream words(line);
    std::string key, rest;
    if (!(words >> key)) continue;  // blank
    std::getline(words, rest);
    const auto tail = rest.find_first_not_of(" \t\r");
    const bool rest_is_comment = tail == std::string::npos || rest[tail] == '#';
    std::uint8_t decoded[32];
    const bool is_key = key.size() == 40 && zmq_z85_decode(decoded, key.c_str()) != nullptr;
    if (is_key && rest_is_comment) {
      keys.push_back(key);
      continue;
    }
    if (key[0] == '#') continue;  // a comment line
    throw Error(file + ":" + std::to_string(n) +
                ": not a Z85 public key (40 characters): " + protocol::printable(line, 80));
  }
  return keys;
}

}  // namespace bc
