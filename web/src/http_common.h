// HTTP plumbing shared by the dashboard's server (live_server.cpp) and the topology editor's
// (editor_server.cpp) (internal header): listening, and the responses both send.
#pragma once

#include <boost/asio.hpp>
#include <boost/beast/http.hpp>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

namespace wingman::web::detail {

namespace http = boost::beast::http;
using Response = http::response<http::string_body>;

/// "[ADDR:]PORT" ("8080", "0.0.0.0:8080", "[::1]:8080", "localhost:8080") into `address` (left
/// as it is without an ADDR) and `port`. Throws std::invalid_argument naming `what` and `text`.
void parse_listen(const std::string& text, const std::string& what, std::string& address,
                  std::uint16_t& port);

/// Opens, binds and listens `acceptor` on address:port (0: any free port); returns the port
/// bound. Throws std::invalid_argument for an address that is not an IP literal and
/// std::runtime_error naming address:port and the cause when it cannot listen.
std::uint16_t listen(boost::asio::ip::tcp::acceptor& acceptor, const std::string& address,
                     std::uint16_t port);

/// "http://ADDR:PORT/" (an IPv6 address in brackets).
std::string url(const std::string& address, std::uint16_t port);

/// A response with `body`, its type, no caching, no sniffing, and the server's name.
std::shared_ptr<Response> make_response(http::status st, std::string_view type, std::string body,
                                        unsigned version, bool keep_alive, std::string_view server);

}  // namespace wingman::web::detail
