// Boost.Beast implementation of the HTTP side (http_static.hpp).
#include "http_static.hpp"

#include <chrono>
#include <fstream>
#include <sstream>

#include "ws_upgrade.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/beast/core/bind_handler.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket/rfc6455.hpp>

namespace heed::web {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

std::string_view mime_type(const std::filesystem::path& path) {
  const auto ext = path.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".png") return "image/png";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".md") return "text/markdown; charset=utf-8";
  if (ext == ".map") return "application/json";
  return "application/octet-stream";
}

// Maps a request target to a file under root, refusing anything that escapes it.
std::optional<std::filesystem::path> resolve(const std::filesystem::path& root, std::string_view target) {
  if (root.empty()) return std::nullopt;
  const auto query = target.find_first_of("?#");
  if (query != std::string_view::npos) target = target.substr(0, query);
  if (target.empty() || target.front() != '/') return std::nullopt;
  if (target.find("..") != std::string_view::npos || target.find('\\') != std::string_view::npos ||
      target.find('\0') != std::string_view::npos)
    return std::nullopt;
  std::filesystem::path path = root / std::filesystem::path(std::string(target.substr(1)));
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) path /= "index.html";
  if (!std::filesystem::is_regular_file(path, ec)) return std::nullopt;
  return path;
}

std::optional<std::string> read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream out;
  out << in.rdbuf();
  return std::move(out).str();
}

}  // namespace

HttpReply static_file(const std::filesystem::path& static_root, const std::filesystem::path& vendor_root,
                      std::string_view target) {
  std::optional<std::filesystem::path> path;
  static constexpr std::string_view vendor = "/vendor/";
  if (target.starts_with(vendor)) {
    // Only the packages the dashboard uses, not all of node_modules.
    const auto rest = target.substr(vendor.size());
    if (rest.starts_with("three/build/") || rest.starts_with("three/examples/jsm/") ||
        rest.starts_with("uplot/dist/"))
      path = resolve(vendor_root, target.substr(vendor.size() - 1));
  } else {
    path = resolve(static_root, target);
  }
  if (!path) return {404, "text/plain; charset=utf-8", "not found\n"};
  auto body = read_file(*path);
  if (!body) return {404, "text/plain; charset=utf-8", "not readable\n"};
  return {200, std::string(mime_type(*path)), std::move(*body)};
}

namespace {

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket socket, HttpEndpoint& endpoint, SharedStats& stats, int port)
      : stream_(std::move(socket)), endpoint_(endpoint), stats_(stats), port_(port) {}

  void run() { do_read(); }

 private:
  void do_read() {
    parser_.emplace();
    parser_->body_limit(64 * 1024);
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(stream_, buffer_, *parser_,
                     beast::bind_front_handler(&HttpSession::on_read, shared_from_this()));
  }

  void on_read(beast::error_code ec, std::size_t) {
    if (ec == http::error::end_of_stream) {
      stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
      return;
    }
    if (ec) return;
    auto request = parser_->release();
    if (beast::websocket::is_upgrade(request)) {
      upgrade(std::move(request));
      return;
    }
    respond(handle(request));
  }

  void upgrade(http::request<http::string_body> request) {
    const auto field = [&request](http::field f) {
      const auto value = request[f];
      return std::string_view(value.data(), value.size());
    };
    const std::string_view target(request.target().data(), request.target().size());
    const auto acceptance = check_upgrade(endpoint_.websocket_policy(), port_, target, field(http::field::origin),
                                          field(http::field::sec_websocket_protocol));
    if (!acceptance.accepted) {
      stats_.add(&ServerStats::refused_upgrades);
      auto res = response(request, {403, "text/plain; charset=utf-8", acceptance.refusal + "\n"});
      res.keep_alive(false);
      respond(std::move(res));
      return;
    }
    stream_.expires_never();
    endpoint_.make_session()->start({stream_.release_socket(), std::move(request)}, acceptance.subprotocol);
  }

  static http::response<http::string_body> response(const http::request<http::string_body>& req, HttpReply reply) {
    http::response<http::string_body> res{static_cast<http::status>(reply.status), req.version()};
    res.set(http::field::server, "heed-web");
    res.set(http::field::content_type, reply.content_type);
    res.set(http::field::cache_control, "no-store");
    res.keep_alive(req.keep_alive());
    res.body() = std::move(reply.body);
    res.prepare_payload();
    return res;
  }

  http::response<http::string_body> handle(const http::request<http::string_body>& req) {
    if (req.method() != http::verb::get && req.method() != http::verb::head)
      return response(req, {405, "text/plain; charset=utf-8", "only GET and HEAD\n"});
    auto res = response(req, endpoint_.get(std::string_view(req.target().data(), req.target().size())));
    // HEAD: the headers of the GET (Content-Length included), no body.
    if (req.method() == http::verb::head) res.body().clear();
    return res;
  }

  void respond(http::response<http::string_body> res) {
    response_ = std::make_shared<http::response<http::string_body>>(std::move(res));
    http::async_write(stream_, *response_, beast::bind_front_handler(&HttpSession::on_write, shared_from_this()));
  }

  void on_write(beast::error_code ec, std::size_t) {
    if (ec) return;
    if (!response_->keep_alive()) {
      stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
      return;
    }
    response_.reset();
    do_read();
  }

  beast::tcp_stream stream_;
  HttpEndpoint& endpoint_;
  SharedStats& stats_;
  int port_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<http::response<http::string_body>> response_;
};

}  // namespace

struct HttpListener::Impl {
  Impl(net::io_context& ioc, HttpEndpoint& e, SharedStats& s) : acceptor(ioc), endpoint(e), stats(s) {}

  void accept() {
    acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
      if (ec) return;  // closed
      std::make_shared<HttpSession>(std::move(socket), endpoint, stats, port)->run();
      accept();
    });
  }

  tcp::acceptor acceptor;
  HttpEndpoint& endpoint;
  SharedStats& stats;
  int port = -1;
};

HttpListener::HttpListener(net::io_context& ioc, HttpEndpoint& endpoint, SharedStats& stats)
    : impl_(std::make_unique<Impl>(ioc, endpoint, stats)) {}

HttpListener::~HttpListener() = default;

Status HttpListener::open(const std::string& address, int port, std::string_view what) {
  beast::error_code ec;
  const auto ip = net::ip::make_address(address, ec);
  if (ec) return Error{std::string(what) + ": \"" + address + "\" is not an IP address"};
  auto& acceptor = impl_->acceptor;
  const tcp::endpoint endpoint(ip, static_cast<unsigned short>(port));
  if (acceptor.open(endpoint.protocol(), ec); ec) return Error{std::string(what) + ": " + ec.message()};
  acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (acceptor.bind(endpoint, ec); ec)
    return Error{std::string(what) + " " + address + ":" + std::to_string(port) + ": " + ec.message()};
  if (acceptor.listen(net::socket_base::max_listen_connections, ec); ec)
    return Error{std::string(what) + ": " + ec.message()};
  impl_->port = acceptor.local_endpoint().port();
  return {};
}

int HttpListener::port() const { return impl_->port; }

void HttpListener::start() { impl_->accept(); }

void HttpListener::close() {
  beast::error_code ec;
  impl_->acceptor.close(ec);
}

}  // namespace heed::web
