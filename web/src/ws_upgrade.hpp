// WsSession::Upgrade: what the HTTP layer hands a WebSocket session it accepted (the
// TCP socket and the upgrade request). Beast types, so only the two units that touch
// the socket include it (http_static.cpp, ws_session.cpp).
#pragma once

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp needs std::exchange

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>

#include "ws_session.hpp"

namespace heed::web {

struct WsSession::Upgrade {
  boost::asio::ip::tcp::socket socket;
  boost::beast::http::request<boost::beast::http::string_body> request;
};

}  // namespace heed::web
