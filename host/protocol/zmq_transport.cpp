#include "host/protocol/zmq_transport.h"

#include <cerrno>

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
  Received r;
  std::vector<zmq::message_t> frames;
  // At most kMaxFrames are kept; the rest of a longer message is read and dropped frame by
  // frame, so a peer cannot make us hold an unbounded number of frames.
  const std::size_t limit = kMaxFrames + (router ? 1 : 0);
  std::size_t total = 0;
  for (bool more = true; more;) {
    zmq::message_t frame;
    if (!socket.recv(frame, total == 0 ? zmq::recv_flags::dontwait : zmq::recv_flags::none)) {
      if (total == 0) {
        r.error = "nothing to read";
        return r;
      }
      break;
    }
    more = frame.more();
    if (total == 0 && router) r.routing_id = frame.to_string();
    // The CURVE key the ZAP handler accepted (empty without CURVE): bans outlive routing ids.
    // ZeroMQ attaches it to the peer's own frames, not to the routing id a ROUTER adds.
    if (router && total == 1) {
      try {
        if (const char* user = frame.gets("User-Id")) r.user_id = user;
      } catch (const zmq::error_t&) {
      }
    }
    if (frames.size() < limit) frames.push_back(std::move(frame));
    ++total;
  }
  if (total > limit) {
    r.error = "a message of " + std::to_string(total - (router ? 1 : 0)) + " frames (at most " +
              std::to_string(kMaxFrames) + ")";
    return r;
  }
  std::size_t first = 0;
  if (router) first = 1;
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

int poll(zmq::pollitem_t* items, std::size_t count, std::chrono::milliseconds wait) {
  try {
    return zmq::poll(items, count, wait);
  } catch (const zmq::error_t& e) {
    if (e.num() != EINTR) throw;
    for (std::size_t i = 0; i < count; ++i) items[i].revents = 0;
    return 0;
  }
}

bool has_message(zmq::socket_t& socket) {
  try {
    return socket.get(zmq::sockopt::events) & ZMQ_POLLIN;
  } catch (const zmq::error_t& e) {
    if (e.num() != EINTR) throw;
    return false;
  }
}

std::string printable(std::string_view text, std::size_t max_bytes) {
  std::string out;
  for (const char ch : text.substr(0, max_bytes)) {
    const auto c = static_cast<unsigned char>(ch);
    out += (c >= 0x20 && c < 0x7f) ? ch : '?';
  }
  if (text.size() > max_bytes) out += "...";
  return out;
}

}  // namespace bc::protocol
