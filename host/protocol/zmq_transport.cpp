#include "host/protocol/zmq_transport.h"

#include <zmq_addon.hpp>

namespace bc::protocol {

void send(zmq::socket_t& socket, const Message& message, std::vector<zmq::message_t> payload,
          const std::string& routing_id) {
  const auto header = encode(message);
  const bool more_after_header = !payload.empty();
  if (!routing_id.empty()) socket.send(zmq::buffer(routing_id), zmq::send_flags::sndmore);
  socket.send(zmq::buffer(header.data(), header.size()),
              more_after_header ? zmq::send_flags::sndmore : zmq::send_flags::none);
  for (std::size_t i = 0; i < payload.size(); ++i)
    socket.send(payload[i], i + 1 < payload.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
}

Received receive(zmq::socket_t& socket, bool router) {
  std::vector<zmq::message_t> frames;
  Received r;
  if (!zmq::recv_multipart(socket, std::back_inserter(frames), zmq::recv_flags::dontwait)) {
    r.error = "nothing to read";
    return r;
  }
  std::size_t first = 0;
  if (router) {
    r.routing_id = frames.front().to_string();
    first = 1;
  }
  if (frames.size() <= first) {
    r.error = "empty message";
    return r;
  }
  Decoded d = decode(frames[first].data(), frames[first].size());
  if (!d.message) {
    r.error = d.error;
    return r;
  }
  const std::size_t expected = payload_frames(*d.message), got = frames.size() - first - 1;
  if (got != expected) {
    r.error = std::string(type_name(*d.message)) + " with " + std::to_string(got) + " payload frames (expected " +
              std::to_string(expected) + ")";
    return r;
  }
  Envelope e{r.routing_id, std::move(*d.message), {}};
  for (std::size_t i = first + 1; i < frames.size(); ++i) e.payload.push_back(std::move(frames[i]));
  r.envelope = std::move(e);
  return r;
}

}  // namespace bc::protocol
