#pragma once
// Sending and receiving protocol messages on ZeroMQ sockets (cppzmq). A message is one
// multipart message: [routing id, on a ROUTER] header, payload frames. Receiving reads the
// whole multipart message and checks the frame count against the header, so a sender can never
// make us read past what it sent.
#include <optional>
#include <string>
#include <vector>

#include <zmq.hpp>

#include "host/protocol/messages.h"

namespace bc::protocol {

struct Envelope {
  std::string routing_id;  // ROUTER side: which peer; empty on a DEALER
  Message message;
  std::vector<zmq::message_t> payload;
};

struct Received {
  std::optional<Envelope> envelope;
  std::string routing_id;  // known even when the message was refused
  std::string error;       // why it was refused
};

void send(zmq::socket_t& socket, const Message& message, std::vector<zmq::message_t> payload = {},
          const std::string& routing_id = {});

// Reads one multipart message (non-blocking: call after poll says the socket is readable).
// `router`: the first frame is the peer's routing id.
Received receive(zmq::socket_t& socket, bool router);

}  // namespace bc::protocol
