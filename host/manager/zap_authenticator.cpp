#include "host/manager/zap_authenticator.h"

#include <fstream>

#include <spdlog/spdlog.h>
#include <zmq_addon.hpp>

#include "host/error.h"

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
    zmq::poll(&item, 1, std::chrono::milliseconds(100));
    if (!(item.revents & ZMQ_POLLIN)) continue;
    std::vector<zmq::message_t> req;
    if (!zmq::recv_multipart(socket_, std::back_inserter(req))) continue;
    // version, request id, domain, address, identity, mechanism, credentials...
    std::string status = "400", text = "refused";
    std::string user;
    if (req.size() >= 7 && req[5].to_string() == "CURVE" && req[6].size() == 32) {
      char z85[41] = {};
      zmq_z85_encode(z85, static_cast<const std::uint8_t*>(req[6].data()), 32);
      if (allowed_.count(z85)) {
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

std::vector<std::string> read_allowed_keys(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw Error(file + ": cannot open the allow-list of agent keys");
  std::vector<std::string> keys;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.front()))) line.erase(line.begin());
    if (line.empty()) continue;
    if (line.size() != 40) throw Error(file + ":" + std::to_string(n) + ": not a Z85 public key (40 characters)");
    keys.push_back(line);
  }
  return keys;
}

}  // namespace bc
