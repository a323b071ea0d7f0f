// `brickcast serve` as a user runs it: the binary, a volume file with no scene, real agents, a
// real socket, stopped by SIGTERM.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <utility>  // before Boost: asio's awaitable.hpp uses std::exchange unincluded

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>

namespace bc {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;

struct ServeProcess {
  pid_t pid = -1;
  FILE* out = nullptr;
  std::string url;

  explicit ServeProcess(const std::vector<std::string>& args) {
    int fds[2];
    if (::pipe(fds) != 0) return;
    pid = ::fork();
    if (pid == 0) {
      ::dup2(fds[1], STDOUT_FILENO);
      ::close(fds[0]);
      std::vector<char*> argv{const_cast<char*>(BRICKCAST_EXE), const_cast<char*>("serve")};
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(BRICKCAST_EXE, argv.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    out = ::fdopen(fds[0], "r");
    char line[4096];
    while (url.empty() && std::fgets(line, sizeof line, out)) {
      const std::string l(line);
      if (const auto at = l.find("serving http://"); at != std::string::npos)
        url = l.substr(at + 8, l.find_last_not_of("\r\n") - at - 7);
    }
  }
  ~ServeProcess() {
    if (pid > 0 && ::kill(pid, 0) == 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
    if (out) std::fclose(out);
  }
  // SIGTERM, then the exit status (-1: it did not exit within 20 s).
  int stop() {
    ::kill(pid, SIGTERM);
    for (int i = 0; i < 200; ++i) {
      int status = 0;
      if (::waitpid(pid, &status, WNOHANG) == pid) {
        pid = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      ::usleep(100000);
    }
    return -1;
  }
};

std::string get_body(const std::string& url, const std::string& path) {
  // url: http://127.0.0.1:PORT/
  const auto host = url.substr(7, url.find('/', 7) - 7);
  const auto colon = host.rfind(':');
  net::io_context ioc;
  net::ip::tcp::socket s(ioc);
  s.connect(
      {net::ip::make_address(host.substr(0, colon)), static_cast<unsigned short>(std::stoi(host.substr(colon + 1)))});
  http::request<http::empty_body> req{http::verb::get, path, 11};
  req.set(http::field::host, host);
  http::write(s, req);
  beast::flat_buffer b;
  http::response<http::string_body> res;
  http::read(s, b, res);
  return res.body();
}

TEST(ServeCommand, AVolumeFileAloneIsShownWholeFromACornerAndSigtermStopsEverything) {
  const auto dir = std::filesystem::temp_directory_path() / "brickcast_serve_command_test";
  std::filesystem::create_directories(dir);
  {
    std::ofstream raw(dir / "cube.raw", std::ios::binary);
    for (int i = 0; i < 20 * 12 * 9; ++i) raw.put(static_cast<char>(i % 251));
    std::ofstream mhd(dir / "cube.mhd");
    mhd << "ObjectType = Image\nNDims = 3\nDimSize = 20 12 9\nElementSpacing = 1 2 3\nElementType = MET_UCHAR\n"
           "BinaryDataByteOrderMSB = False\nElementDataFile = cube.raw\n";
  }
  ServeProcess serve({(dir / "cube.mhd").string(), "--bind", "127.0.0.1:0", "--agents", "local:1"});
  ASSERT_FALSE(serve.url.empty()) << "no URL printed";
  const nlohmann::json scene = nlohmann::json::parse(get_body(serve.url, "/scene.json"));
  // The centre of the volume's bounds: (19 * 1, 11 * 2, 8 * 3) / 2.
  EXPECT_DOUBLE_EQ(scene["camera"]["target"][0], 9.5);
  EXPECT_DOUBLE_EQ(scene["camera"]["target"][1], 11);
  EXPECT_DOUBLE_EQ(scene["camera"]["target"][2], 12);
  EXPECT_EQ(scene["camera"]["projection"], "perspective");
  EXPECT_EQ(scene["volume"]["file"], (dir / "cube.mhd").string());
  EXPECT_NE(get_body(serve.url, "/").find("<html"), std::string::npos);
  EXPECT_EQ(serve.stop(), 0);
}

TEST(ServeCommand, ABindOffLoopbackPrintsATokenInTheUrl) {
  ServeProcess serve(
      {std::string(BRICKCAST_SOURCE_DIR) + "/scenes/default.json", "--bind", "0.0.0.0:0", "--agents", "none"});
  ASSERT_FALSE(serve.url.empty());
  EXPECT_NE(serve.url.find("/?token="), std::string::npos) << serve.url;
  EXPECT_EQ(serve.url.size() - serve.url.find("token=") - 6, 32u);
  EXPECT_EQ(serve.stop(), 0);
}

}  // namespace
}  // namespace bc
