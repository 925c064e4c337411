#include "http_common.h"

#include <stdexcept>

namespace wingman::web::detail {

namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {
std::uint16_t parse_port(const std::string& p, const std::string& what, const std::string& text) {
  if (p.empty() || p.size() > 5 || p.find_first_not_of("0123456789") != std::string::npos ||
      std::stoul(p) > 65535)
    throw std::invalid_argument(what + " " + text +
                                ": the port must be a number 0..65535 "
                                "(0: any free port), as [ADDR:]PORT");
  return static_cast<std::uint16_t>(std::stoul(p));
}
}  // namespace

void parse_listen(const std::string& text, const std::string& what, std::string& address,
                  std::uint16_t& port_out) {
  std::string addr, port = text;
  if (!text.empty() && text.front() == '[') {
    const auto close = text.find(']');
    if (close == std::string::npos || close + 1 >= text.size() || text[close + 1] != ':')
      throw std::invalid_argument(what + " " + text + ": expected [IPV6]:PORT");
    addr = text.substr(1, close - 1);
    port = text.substr(close + 2);
  } else if (const auto colon = text.find(':'); colon != std::string::npos) {
    if (text.find(':', colon + 1) != std::string::npos)
      throw std::invalid_argument(what + " " + text + ": write an IPv6 address as [ADDR]:PORT");
    addr = text.substr(0, colon);
    port = text.substr(colon + 1);
    if (addr.empty()) throw std::invalid_argument(what + " " + text + ": empty address before ':'");
  }
  port_out = parse_port(port, what, text);
  if (!addr.empty()) {
    if (addr == "localhost") addr = "127.0.0.1";
    boost::system::error_code ec;
    net::ip::make_address(addr, ec);
    if (ec)
      throw std::invalid_argument(what + " " + text + ": '" + addr +
                                  "' is not an IP address (e.g. 127.0.0.1, 0.0.0.0, [::1])");
    address = addr;
  }
}

std::uint16_t listen(tcp::acceptor& acceptor, const std::string& address, std::uint16_t port) {
  boost::system::error_code ec;
  const auto ip = net::ip::make_address(address, ec);
  if (ec) throw std::invalid_argument("--http: '" + address + "' is not an IP address");
  const tcp::endpoint ep(ip, port);
  const std::string where = address + ":" + std::to_string(port);
  if (acceptor.open(ep.protocol(), ec) ||
      acceptor.set_option(net::socket_base::reuse_address(true), ec) || acceptor.bind(ep, ec) ||
      acceptor.listen(net::socket_base::max_listen_connections, ec))
    throw std::runtime_error("cannot listen on " + where + ": " + ec.message());
  return acceptor.local_endpoint().port();
}

std::string url(const std::string& address, std::uint16_t port) {
  const bool v6 = address.find(':') != std::string::npos;
  return "http://" + (v6 ? "[" + address + "]" : address) + ":" + std::to_string(port) + "/";
}

std::shared_ptr<Response> make_response(http::status st, std::string_view type, std::string body,
                                        unsigned version, bool keep_alive,
                                        std::string_view server) {
  auto res = std::make_shared<Response>(st, version);
  res->set(http::field::server, std::string(server));
  res->set(http::field::content_type, std::string(type));
  res->set(http::field::cache_control, "no-store");
  res->set("X-Content-Type-Options", "nosniff");
  res->keep_alive(keep_alive);
  res->body() = std::move(body);
  res->prepare_payload();
  return res;
}

}  // namespace wingman::web::detail
