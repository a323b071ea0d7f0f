#pragma once
// Sending and receiving protocol messages on ZeroMQ sockets (cppzmq). A message is one
// multipart message: [routing id, on a ROUTER] header, payload frames. Receiving reads the
// whole multipart message and checks the frame count against the header, so a sender can never
// make us read past what it sent.
#include <chrono>
#include <optional>
#include <string>
#include <string_view>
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
  std::string user_id;     // ROUTER with CURVE: the peer's public key (Z85), from the ZAP handler
  std::string error;       // why it was refused
};

void send(zmq::socket_t& socket, const Message& message, std::vector<zmq::message_t> payload = {},
          const std::string& routing_id = {});

// The most frames a protocol message has: a header and at most two payload frames (a job's
// alpha and voxels); one more is allowed as slack for future types.
constexpr std::size_t kMaxFrames = 4;

// zmq_poll, and whether a socket holds a message (ZMQ_EVENTS), with a signal's EINTR taken as
// "nothing yet" rather than an exception out of the event loop: any process with a signal
// handler (libFuzzer's, a user's) sees it, and so may one resumed after SIGSTOP.
int poll(zmq::pollitem_t* items, std::size_t count, std::chrono::milliseconds wait);
bool has_message(zmq::socket_t& socket);

// Reads one multipart message (non-blocking: call after poll says the socket is readable).
// `router`: the first frame is the peer's routing id.
Received receive(zmq::socket_t& socket, bool router);

// A string from a peer (a device name, an error text) made safe for logs and terminals: bytes
// outside printable ASCII become '?', and at most `max_bytes` are kept.
std::string printable(std::string_view text, std::size_t max_bytes = 512);

}  // namespace bc::protocol
