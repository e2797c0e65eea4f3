// The HTTP side of the server: a listening port whose connections read HTTP requests
// and answer them (GET and HEAD only, a 64 KiB body limit, a 30 s read timeout), or
// hand an upgrade the port's WebSocket policy accepts to a new WsSession; and static
// file serving for the dashboard. What a port serves is an HttpEndpoint. io thread.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "heed/core/status.hpp"
#include "server_stats.hpp"
#include "ws_session.hpp"

namespace boost::asio {
class io_context;
}

namespace heed::web {

struct HttpReply {
  unsigned status = 200;
  std::string content_type = "text/plain; charset=utf-8";
  std::string body;
};

// What one port serves.
class HttpEndpoint {
 public:
  virtual ~HttpEndpoint() = default;
  // The answer to a GET (or HEAD: the same headers, no body) of `target`.
  virtual HttpReply get(std::string_view target) const = 0;
  // Who may open a WebSocket here, and the session that serves an accepted one (the
  // HTTP layer starts it).
  virtual const WsAcceptPolicy& websocket_policy() const = 0;
  virtual std::shared_ptr<WsSession> make_session() = 0;
};

// A file under `static_root`, or under `vendor_root` for /vendor/<path> when <path> is
// in one of the npm packages the dashboard uses (three, uplot); 404 otherwise.
// Targets that escape their root ("..", "\", NUL) are not found.
[[nodiscard]] HttpReply static_file(const std::filesystem::path& static_root,
                                    const std::filesystem::path& vendor_root, std::string_view target);

class HttpListener {
 public:
  HttpListener(boost::asio::io_context& ioc, HttpEndpoint& endpoint, SharedStats& stats);
  ~HttpListener();
  HttpListener(const HttpListener&) = delete;
  HttpListener& operator=(const HttpListener&) = delete;

  // Binds address:port (0: any free port) and listens; the error names `what`.
  Status open(const std::string& address, int port, std::string_view what);
  int port() const;  // the bound port, after open()
  void start();      // accepts connections until close()
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace heed::web
