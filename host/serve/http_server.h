#pragma once
// The viewer's HTTP and WebSocket server (Boost.Beast, docs/viewer.md "HTTP"): the embedded page,
// the frame on screen as PNG and EXR, the scene JSON, and one WebSocket per page carrying
// ViewSession's messages. Runs on its own thread; every page shares the one session.
#include <memory>
#include <string>

#include <nlohmann/json_fwd.hpp>

namespace bc {

class ViewSession;

struct HttpServerOptions {
  std::string host = "127.0.0.1";
  unsigned short port = 8080;  // 0: any free port
  std::string token;           // empty: no token asked (loopback only, or --insecure)
};

class ViewServer {
 public:
  // Binds now: throws bc::Error naming the address when it cannot.
  ViewServer(ViewSession& session, HttpServerOptions options);
  ~ViewServer();  // stops serving and closes every page's socket
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  unsigned short port() const;
  // To every connected page (any thread): a text message, then the binary one when `binary`.
  void broadcast(const nlohmann::json& message, const std::string* binary);
  int pages() const;  // WebSockets open now

  class Impl;  // public: the connection classes of the .cpp reach it

 private:
  std::unique_ptr<Impl> impl_;
};

// "http://HOST:PORT/" with "?token=T" when there is one; a wildcard host is shown as this
// machine's name.
std::string viewer_url(const HttpServerOptions& options, unsigned short port);

}  // namespace bc
