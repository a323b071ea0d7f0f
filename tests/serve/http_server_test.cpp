#include <gtest/gtest.h>

#include <utility>  // before Boost: asio's awaitable.hpp uses std::exchange unincluded

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include "host/serve/http_server.h"
#include "tests/serve/serve_fixture.h"

namespace bc {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using nlohmann::json;

struct Served {
  test::LiveSession live;
  ViewServer server;
  explicit Served(std::string token = {})
      : live(test::viewer_scene(), 1), server(*live.session, HttpServerOptions{"127.0.0.1", 0, std::move(token)}) {
    live.session->set_listener([this](const json& m, const std::string* png) {
      live.heard.add(m);
      server.broadcast(m, png);
    });
  }
  std::string host() const { return "127.0.0.1:" + std::to_string(server.port()); }
};

http::response<http::string_body> get(unsigned short port, const std::string& target, const std::string& host,
                                      http::verb verb = http::verb::get) {
  net::io_context ioc;
  tcp::socket s(ioc);
  s.connect({net::ip::make_address("127.0.0.1"), port});
  http::request<http::string_body> req{verb, target, 11};
  req.set(http::field::host, host);
  req.prepare_payload();
  http::write(s, req);
  beast::flat_buffer b;
  http::response<http::string_body> res;
  http::read(s, b, res);
  return res;
}

std::string read_text(websocket::stream<tcp::socket>& ws) {
  beast::flat_buffer b;
  ws.read(b);
  return beast::buffers_to_string(b.data());
}

// The next text message of `type`, skipping frames, progress and their PNGs.
json read_type(websocket::stream<tcp::socket>& ws, const std::string& type) {
  for (int i = 0; i < 1000; ++i) {
    beast::flat_buffer b;
    ws.read(b);
    if (!ws.got_text()) continue;
    const json m = json::parse(beast::buffers_to_string(b.data()));
    if (m["type"] == type) return m;
  }
  return {};
}

TEST(ViewServer, ServesTheEmbeddedPageAndRefusesWhatItDoesNotServe) {
  Served s;
  const auto page = get(s.server.port(), "/", s.host());
  EXPECT_EQ(page.result(), http::status::ok);
  EXPECT_NE(page.body().find("<html"), std::string::npos);
  EXPECT_EQ(page[http::field::content_type], "text/html; charset=utf-8");
  EXPECT_EQ(get(s.server.port(), "/viewer.js", s.host()).result(), http::status::ok);
  EXPECT_EQ(get(s.server.port(), "/etc/passwd", s.host()).result(), http::status::not_found);
  EXPECT_EQ(get(s.server.port(), "/../CMakeLists.txt", s.host()).result(), http::status::not_found);
  EXPECT_EQ(get(s.server.port(), "/", s.host(), http::verb::post).result(), http::status::method_not_allowed);
  const auto scene = get(s.server.port(), "/scene.json", s.host());
  EXPECT_EQ(scene.result(), http::status::ok);
  EXPECT_EQ(json::parse(scene.body()), s.live.session->scene_document());
}

TEST(ViewServer, OnLoopbackARequestNamingAnotherHostIsRefused) {
  Served s;
  EXPECT_EQ(get(s.server.port(), "/", "attacker.example:80").result(), http::status::forbidden);
  EXPECT_EQ(get(s.server.port(), "/", "localhost:" + std::to_string(s.server.port())).result(), http::status::ok);
}

TEST(ViewServer, WithATokenEveryRequestWithoutItGets403) {
  Served s("0123456789abcdef0123456789abcdef");
  EXPECT_EQ(get(s.server.port(), "/", s.host()).result(), http::status::forbidden);
  EXPECT_EQ(get(s.server.port(), "/?token=0123456789abcdef0123456789abcdee", s.host()).result(),
            http::status::forbidden);
  EXPECT_EQ(get(s.server.port(), "/scene.json", s.host()).result(), http::status::forbidden);
  EXPECT_EQ(get(s.server.port(), "/?token=0123456789abcdef0123456789abcdef", s.host()).result(), http::status::ok);
  EXPECT_EQ(get(s.server.port(), "/viewer.js", s.host()).result(), http::status::ok);  // holds nothing secret
}

TEST(ViewServer, APageGetsHelloThenAnswersAndEveryPageHearsAnAcceptedChange) {
  Served s;
  net::io_context ioc;
  websocket::stream<tcp::socket> a(ioc), b(ioc);
  for (auto* ws : {&a, &b}) {
    ws->next_layer().connect({net::ip::make_address("127.0.0.1"), s.server.port()});
    ws->handshake(s.host(), "/ws");
  }
  const json hello = json::parse(read_text(a));
  EXPECT_EQ(hello["type"], "hello");
  EXPECT_EQ(hello["histogram"]["counts"].size(), 256u);
  EXPECT_EQ(json::parse(read_text(b))["type"], "hello");
  a.write(net::buffer(std::string("{\"type\":\"edit\",\"id\":5,\"set\":{\"render\":{\"step\":0}}}")));
  const json refused = read_type(a, "error");
  EXPECT_EQ(refused["id"], 5);
  EXPECT_NE(refused["message"].get<std::string>().find("render.step"), std::string::npos);
  a.write(net::buffer(json{{"type", "edit"}, {"id", 6}, {"set", s.live.orbit(20)}}.dump()));
  const json ack = read_type(a, "ack");
  EXPECT_EQ(ack["id"], 6);
  const json heard = read_type(b, "scene");  // the other tab shares the view
  EXPECT_EQ(heard["version"], ack["version"]);
  json frame = read_type(b, "frame");
  while (frame.is_object() && frame["version"] != ack["version"]) frame = read_type(b, "frame");
  EXPECT_EQ(frame["version"], ack["version"]);
}

TEST(ViewServer, AWebSocketFromAnotherOriginIsRefused) {
  Served s;
  net::io_context ioc;
  websocket::stream<tcp::socket> ws(ioc);
  ws.next_layer().connect({net::ip::make_address("127.0.0.1"), s.server.port()});
  ws.set_option(websocket::stream_base::decorator(
      [](websocket::request_type& r) { r.set(http::field::origin, "http://attacker.example"); }));
  EXPECT_THROW(ws.handshake(s.host(), "/ws"), beast::system_error);
}

TEST(ViewServer, AnOversizedMessageClosesOnlyThatPage) {
  Served s;
  net::io_context ioc;
  websocket::stream<tcp::socket> ws(ioc);
  ws.next_layer().connect({net::ip::make_address("127.0.0.1"), s.server.port()});
  ws.handshake(s.host(), "/ws");
  read_text(ws);
  ws.write(net::buffer(std::string(3 << 20, ' ')));
  beast::flat_buffer b;
  beast::error_code ec;
  for (int i = 0; i < 1000 && !ec; ++i) ws.read(b, ec);
  EXPECT_TRUE(ec);  // closed by the server
  EXPECT_EQ(get(s.server.port(), "/", s.host()).result(), http::status::ok);
}

}  // namespace
}  // namespace bc
