#pragma once
// Real ZeroMQ sockets over inproc, so a harness can hand arbitrary multipart messages to
// bc::protocol::receive() exactly as a peer would send them: the manager's ROUTER (fed by a
// DEALER) and the agent's DEALER (fed by another DEALER).
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <vector>

#include <zmq.hpp>

#include "host/protocol/zmq_transport.h"

namespace bc::fuzz {

class InprocLink {
 public:
  InprocLink()
      : router_(context_, zmq::socket_type::router),
        to_router_(context_, zmq::socket_type::dealer),
        dealer_(context_, zmq::socket_type::dealer),
        to_dealer_(context_, zmq::socket_type::dealer) {
    for (zmq::socket_t* s : {&router_, &to_router_, &dealer_, &to_dealer_}) s->set(zmq::sockopt::linger, 0);
    to_router_.set(zmq::sockopt::routing_id, "agent-0");
    router_.bind("inproc://fuzz-router");
    to_router_.connect("inproc://fuzz-router");
    dealer_.bind("inproc://fuzz-dealer");
    to_dealer_.connect("inproc://fuzz-dealer");
  }

  // Sends `frames` (at least one) to the manager's side (`to_manager`) or the agent's, and
  // receives them there with the real receive().
  protocol::Received deliver(const std::vector<std::span<const std::uint8_t>>& frames, bool to_manager) {
    zmq::socket_t& from = to_manager ? to_router_ : to_dealer_;
    zmq::socket_t& to = to_manager ? router_ : dealer_;
    for (std::size_t i = 0; i < frames.size(); ++i)
      from.send(zmq::buffer(frames[i].data(), frames[i].size()),
                i + 1 < frames.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
    zmq::pollitem_t item{to.handle(), 0, ZMQ_POLLIN, 0};
    // inproc hands the message over at once; the timeout only guards against a lost one.
    // libFuzzer's SIGALRM may interrupt a wait (EINTR): protocol::poll and has_message take it.
    int ready = 0;
    for (int tries = 0; tries < 3 && ready != 1; ++tries)
      ready = protocol::poll(&item, 1, std::chrono::milliseconds(2000));
    if (ready != 1) {
      std::fprintf(stderr, "brickcast fuzz: inproc message not delivered\n");
      std::abort();
    }
    protocol::Received r = protocol::receive(to, to_manager);
    if (protocol::has_message(to)) {
      std::fprintf(stderr, "brickcast fuzz: receive() left frames of the message behind\n");
      std::abort();
    }
    return r;
  }

 private:
  zmq::context_t context_;
  zmq::socket_t router_, to_router_, dealer_, to_dealer_;
};

}  // namespace bc::fuzz
