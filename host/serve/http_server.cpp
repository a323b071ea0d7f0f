#include "host/serve/http_server.h"

#include <unistd.h>

#include <atomic>
#include <deque>
#include <mutex>
#include <thread>
#include <utility>  // before Boost: asio's awaitable.hpp uses std::exchange unincluded
#include <vector>

#include <spdlog/spdlog.h>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "host/error.h"
#include "host/image_io/image_writers.h"
#include "host/io/loopback.h"
#include "host/serve/page_messages.h"
#include "host/serve/view_session.h"
#include "host/serve/web_assets.h"

namespace bc {

namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

constexpr std::size_t kMaxQueued = 64;  // messages waiting for a slow page before it is dropped

// Compares without an early exit, so the token cannot be found by timing.
bool same_secret(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

std::string query_value(std::string_view query, std::string_view key) {
  while (!query.empty()) {
    const auto amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    const auto eq = pair.find('=');
    if (pair.substr(0, eq) == key && eq != std::string_view::npos) return std::string(pair.substr(eq + 1));
    if (amp == std::string_view::npos) break;
    query.remove_prefix(amp + 1);
  }
  return {};
}

// Host names a page on loopback may use: a DNS-rebinding page naming its own host is refused.
bool loopback_host_header(std::string_view host) {
  std::string_view name = host;
  if (!name.empty() && name.front() == '[') {
    const auto close = name.find(']');
    name = name.substr(1, close == std::string_view::npos ? std::string_view::npos : close - 1);
  } else if (const auto colon = name.rfind(':'); colon != std::string_view::npos) {
    name = name.substr(0, colon);
  }
  return name == "localhost" || name == "::1" || name.substr(0, 4) == "127.";
}

}  // namespace

std::string viewer_url(const HttpServerOptions& o, unsigned short port) {
  std::string host = o.host;
  if (host == "0.0.0.0" || host == "::" || host.empty()) {
    char name[256] = {};
    host = ::gethostname(name, sizeof name - 1) == 0 ? name : "localhost";
  }
  if (host.find(':') != std::string::npos) host = "[" + host + "]";
  return "http://" + host + ":" + std::to_string(port) + "/" + (o.token.empty() ? "" : "?token=" + o.token);
}

class WebSocketPage;

class ViewServer::Impl {
 public:
  Impl(ViewSession& session, HttpServerOptions o) : session_(session), o_(std::move(o)), acceptor_(ioc_) {
    beast::error_code ec;
    const auto address = net::ip::make_address(o_.host == "localhost" ? "127.0.0.1" : o_.host, ec);
    if (ec) throw Error("--bind " + o_.host + ": not an IP address (" + ec.message() + ")");
    const tcp::endpoint ep(address, o_.port);
    acceptor_.open(ep.protocol(), ec);
    if (!ec) acceptor_.set_option(net::socket_base::reuse_address(true), ec);
    if (!ec) acceptor_.bind(ep, ec);
    if (!ec) acceptor_.listen(net::socket_base::max_listen_connections, ec);
    if (ec) throw Error("--bind " + o_.host + ":" + std::to_string(o_.port) + ": " + ec.message());
    port_ = acceptor_.local_endpoint().port();
  }

  void start() {
    accept();
    thread_ = std::thread([this] { ioc_.run(); });
  }

  void stop() {
    net::post(ioc_, [this] {
      beast::error_code ec;
      acceptor_.close(ec);
      close_pages();
    });
    // The pages' sockets close in a moment; a page that does not answer is cut off with the loop.
    for (int i = 0; i < 50 && pages() > 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ioc_.stop();
    if (thread_.joinable()) thread_.join();
  }

  void broadcast(const nlohmann::json& message, const std::string* binary);
  void close_pages();
  int pages() const {
    std::lock_guard lock(pages_mutex_);
    return static_cast<int>(pages_.size());
  }
  void add_page(const std::shared_ptr<WebSocketPage>& p) {
    std::lock_guard lock(pages_mutex_);
    pages_.push_back(p);
  }
  void remove_page(const WebSocketPage* p) {
    std::lock_guard lock(pages_mutex_);
    std::erase_if(pages_, [&](const std::weak_ptr<WebSocketPage>& w) {
      const auto s = w.lock();
      return !s || s.get() == p;
    });
  }

  ViewSession& session_;
  HttpServerOptions o_;
  net::io_context ioc_{1};
  tcp::acceptor acceptor_;
  unsigned short port_ = 0;

 private:
  void accept();

  mutable std::mutex pages_mutex_;
  std::vector<std::weak_ptr<WebSocketPage>> pages_;
  std::thread thread_;
};

// One page's WebSocket: page messages go to the session, the session's go out in order.
class WebSocketPage : public std::enable_shared_from_this<WebSocketPage> {
 public:
  WebSocketPage(tcp::socket socket, ViewServer::Impl* server) : ws_(std::move(socket)), server_(server) {}

  void accept(http::request<http::string_body> req) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.read_message_max(kMaxPageMessageBytes);
    ws_.async_accept(req, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return;
      self->server_->add_page(self);
      self->send_text(self->server_->session_.hello().dump());
      if (const auto shown = self->server_->session_.shown()) {
        self->send_text(shown->message.dump());
        self->send(std::make_shared<const std::string>(shown->png), true);
      }
      self->read();
    });
  }

  // On the server's thread.
  void send_text(std::string text) { send(std::make_shared<const std::string>(std::move(text)), false); }
  void send(std::shared_ptr<const std::string> data, bool binary) {
    if (closed_) return;
    if (queue_.size() >= kMaxQueued) {
      spdlog::warn("serve: a page reads too slowly ({} messages waiting); closing it", queue_.size());
      close();
      return;
    }
    queue_.push_back({std::move(data), binary});
    if (queue_.size() == 1) write();
  }
  void close() {
    if (closed_) return;
    closed_ = true;
    if (queue_.empty()) close_now();  // else after the write in progress: one write at a time
  }

 private:
  struct Out {
    std::shared_ptr<const std::string> data;
    bool binary;
  };

  void close_now() {
    ws_.async_close(websocket::close_code::going_away,
                    [self = shared_from_this()](beast::error_code) { self->server_->remove_page(self.get()); });
  }

  void read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->server_->remove_page(self.get());
      nlohmann::json answer;
      if (!self->ws_.got_text()) {
        answer = {{"type", "error"}, {"id", nullptr}, {"message", "page message: binary messages are not accepted"}};
      } else {
        const auto data = self->buffer_.data();
        answer = self->server_->session_.receive(std::string_view(static_cast<const char*>(data.data()), data.size()));
      }
      self->buffer_.consume(self->buffer_.size());
      self->send_text(answer.dump());
      self->read();
    });
  }

  void write() {
    ws_.text(!queue_.front().binary);
    ws_.binary(queue_.front().binary);
    ws_.async_write(net::buffer(*queue_.front().data), [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {
        self->closed_ = true;
        return self->server_->remove_page(self.get());
      }
      self->queue_.pop_front();
      if (self->closed_) {
        self->queue_.clear();
        return self->close_now();
      }
      if (!self->queue_.empty()) self->write();
    });
  }

  websocket::stream<beast::tcp_stream> ws_;
  ViewServer::Impl* server_;
  beast::flat_buffer buffer_;
  std::deque<Out> queue_;
  bool closed_ = false;
};

// One HTTP connection: requests in turn until it closes or becomes a WebSocket.
class HttpConnection : public std::enable_shared_from_this<HttpConnection> {
 public:
  HttpConnection(tcp::socket socket, ViewServer::Impl* server) : stream_(std::move(socket)), server_(server) {}

  void read() {
    parser_.emplace();
    parser_->header_limit(16 * 1024);
    parser_->body_limit(64 * 1024);
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(stream_, buffer_, *parser_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {
        if (ec != http::error::end_of_stream && ec != beast::error::timeout && ec != net::error::operation_aborted)
          self->reply(http::status::bad_request, "text/plain", std::string("bad request: ") + ec.message(), false);
        return;
      }
      self->handle(self->parser_->release());
    });
  }

 private:
  void handle(http::request<http::string_body> req) {
    const std::string_view target(req.target().data(), req.target().size());
    const auto q = target.find('?');
    const std::string_view path = target.substr(0, q);
    const std::string_view query = q == std::string_view::npos ? std::string_view() : target.substr(q + 1);
    const HttpServerOptions& o = server_->o_;
    const std::string_view host(req[http::field::host].data(), req[http::field::host].size());
    if (o.token.empty() && is_loopback_host(o.host) && !loopback_host_header(host))
      return reply(http::status::forbidden, "text/plain", "forbidden: this viewer answers only to a loopback Host",
                   false);
    // The page's script and style hold nothing secret, and the page's own <script> and <link>
    // requests cannot carry its token: everything else needs it.
    const bool public_asset = path == "/viewer.js" || path == "/viewer.css";
    if (!o.token.empty() && !public_asset && !same_secret(query_value(query, "token"), o.token))
      return reply(http::status::forbidden, "text/plain",
                   "forbidden: this viewer needs its access token (the URL brickcast serve printed)", false);
    if (req.method() != http::verb::get && req.method() != http::verb::head)
      return reply(http::status::method_not_allowed, "text/plain", "only GET is served", req.keep_alive());
    if (path == "/ws") {
      // A page of another site may open a WebSocket to loopback: only our own origin is served.
      const std::string_view origin(req[http::field::origin].data(), req[http::field::origin].size());
      if (!origin.empty() && origin != "http://" + std::string(host))
        return reply(http::status::forbidden, "text/plain", "forbidden: WebSocket from another origin", false);
      if (!websocket::is_upgrade(req))
        return reply(http::status::bad_request, "text/plain", "expected a WebSocket upgrade", false);
      stream_.expires_never();
      std::make_shared<WebSocketPage>(stream_.release_socket(), server_)->accept(std::move(req));
      return;
    }
    const bool keep = req.keep_alive();
    if (const WebAsset* a = find_web_asset(path))
      return reply(http::status::ok, a->content_type, std::string(a->body), keep);
    if (path == "/scene.json")
      return reply(http::status::ok, "application/json", server_->session_.scene_document().dump(2) + "\n", keep,
                   "attachment; filename=\"scene.json\"");
    if (path == "/frame.png" || path == "/frame.exr") {
      const auto shown = server_->session_.shown();
      if (!shown) return reply(http::status::not_found, "text/plain", "no frame yet", keep);
      const std::string name =
          std::string("frame-") + std::to_string(shown->message.value("frame", 0)) + (shown->exact ? "" : "-coarse");
      if (path == "/frame.png")
        return reply(http::status::ok, "image/png", shown->png, keep, "attachment; filename=\"" + name + ".png\"");
      return reply(http::status::ok, "image/x-exr", encode_exr(shown->image), keep,
                   "attachment; filename=\"" + name + ".exr\"");
    }
    reply(http::status::not_found, "text/plain", "not found", keep);
  }

  void reply(http::status status, std::string_view type, std::string body, bool keep_alive,
             const std::string& disposition = {}) {
    auto res = std::make_shared<http::response<http::string_body>>(status, 11);
    res->set(http::field::server, "brickcast");
    res->set(http::field::content_type, std::string(type));
    res->set(http::field::cache_control, "no-store");
    res->set("X-Content-Type-Options", "nosniff");
    res->set("Content-Security-Policy",
             "default-src 'self'; img-src 'self' blob: data:; connect-src 'self'; frame-ancestors 'none'");
    if (!disposition.empty()) res->set(http::field::content_disposition, disposition);
    res->keep_alive(keep_alive);
    res->body() = std::move(body);
    res->prepare_payload();
    http::async_write(stream_, *res, [self = shared_from_this(), res](beast::error_code ec, std::size_t) {
      if (ec || !res->keep_alive()) {
        beast::error_code ignored;
        self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
        return;
      }
      self->read();
    });
  }

  beast::tcp_stream stream_;
  ViewServer::Impl* server_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
};

void ViewServer::Impl::accept() {
  acceptor_.async_accept(ioc_, [this](beast::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted || !acceptor_.is_open()) return;
    if (!ec) std::make_shared<HttpConnection>(std::move(socket), this)->read();
    accept();
  });
}

void ViewServer::Impl::broadcast(const nlohmann::json& message, const std::string* binary) {
  auto text = std::make_shared<const std::string>(message.dump());
  std::shared_ptr<const std::string> bin = binary ? std::make_shared<const std::string>(*binary) : nullptr;
  net::post(ioc_, [this, text, bin] {
    std::vector<std::shared_ptr<WebSocketPage>> pages;
    {
      std::lock_guard lock(pages_mutex_);
      for (auto& w : pages_)
        if (auto p = w.lock()) pages.push_back(p);
    }
    for (auto& p : pages) {
      p->send(text, false);
      if (bin) p->send(bin, true);
    }
  });
}

void ViewServer::Impl::close_pages() {
  std::vector<std::shared_ptr<WebSocketPage>> pages;
  {
    std::lock_guard lock(pages_mutex_);
    for (auto& w : pages_)
      if (auto p = w.lock()) pages.push_back(p);
    pages_.clear();
  }
  for (auto& p : pages) p->close();
}

ViewServer::ViewServer(ViewSession& session, HttpServerOptions options)
    : impl_(std::make_unique<Impl>(session, std::move(options))) {
  impl_->start();
}

ViewServer::~ViewServer() { impl_->stop(); }

unsigned short ViewServer::port() const { return impl_->port_; }
void ViewServer::broadcast(const nlohmann::json& message, const std::string* binary) {
  impl_->broadcast(message, binary);
}
int ViewServer::pages() const { return impl_->pages(); }

}  // namespace bc
