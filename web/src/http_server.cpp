#include "http_server.h"

namespace wingman::web::detail {

namespace beast = boost::beast;
namespace net = boost::asio;
using tcp = net::ip::tcp;

HttpSession::HttpSession(tcp::socket&& socket, HttpLimits limits)
    : limits_(std::move(limits)), stream_(std::move(socket)) {}

void HttpSession::close() {
  if (taken_) return;  // the stream belongs to whoever took it
  beast::error_code ec;
  stream_.socket().close(ec);
}

beast::tcp_stream HttpSession::take_stream() {
  taken_ = true;
  return std::move(stream_);
}

void HttpSession::read() {
  parser_.emplace();
  parser_->header_limit(kHeaderLimit);
  parser_->body_limit(limits_.body_limit);
  stream_.expires_after(limits_.request_timeout);
  http::async_read(
      stream_, buffer_, *parser_,
      [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
}

void HttpSession::on_read(beast::error_code ec) {
  if (ec == http::error::end_of_stream || ec == beast::error::timeout) return shutdown();
  if (ec == http::error::header_limit)
    return reply_error(http::status::request_header_fields_too_large, "request headers over 8 KiB");
  if (ec == http::error::body_limit)
    return reply_error(http::status::payload_too_large, limits_.body_limit_text);
  if (ec && ec.category() == http::make_error_code(http::error::bad_target).category())
    return reply_error(http::status::bad_request, "malformed HTTP request: " + ec.message());
  if (ec) return shutdown();  // reset, closed: nothing to answer
  on_request(parser_->release());
}

void HttpSession::reply_error(http::status st, const std::string& why) {
  on_refused();
  write(make_response(st, "text/plain; charset=utf-8", why + "\n", 11, false, limits_.server));
}

void HttpSession::write(std::shared_ptr<Response> res) {
  const bool close_after = !res->keep_alive();
  stream_.expires_after(limits_.request_timeout);
  http::async_write(
      stream_, *res,
      [self = shared_from_this(), res, close_after](beast::error_code ec, std::size_t) {
        if (ec || close_after) return self->shutdown();
        self->read();
      });
}

void HttpSession::shutdown() {
  beast::error_code ec;
  stream_.socket().shutdown(tcp::socket::shutdown_both, ec);
  stream_.close();
}

std::uint16_t HttpServer::listen(const std::string& address, std::uint16_t port) {
  port_ = detail::listen(acceptor_, address, port);
  return port_;
}

void HttpServer::start(OnAccept on_accept) {
  on_accept_ = std::move(on_accept);
  work_.emplace(ioc_.get_executor());
  accept();
  std::promise<void> done;
  ended_ = done.get_future();
  thread_ = std::thread([this, done = std::move(done)]() mutable {
    for (;;) {
      try {
        ioc_.run();
        break;
      } catch (...) {  // a handler threw (should not happen): keep serving the others
      }
    }
    done.set_value();
  });
}

void HttpServer::stop(const std::function<void()>& on_stop) {
  net::post(ioc_, [this, &on_stop] {
    beast::error_code ec;
    acceptor_.close(ec);
    accept_retry_.cancel();
    if (on_stop) on_stop();
    for (auto& w : sessions_)
      if (auto p = w.lock()) p->close();
    sessions_.clear();
    work_.reset();
  });
  // Every operation ends at once with its socket closed; a stuck one is abandoned.
  if (ended_.wait_for(std::chrono::seconds(2)) != std::future_status::ready) ioc_.stop();
  thread_.join();
}

void HttpServer::serve(const std::shared_ptr<HttpSession>& session) {
  sessions_.remove_if([](const std::weak_ptr<HttpSession>& w) { return w.expired(); });
  sessions_.push_back(session);
  session->start();
}

void HttpServer::accept() {
  acceptor_.async_accept(ioc_, [this](beast::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted) return;
    if (ec) {  // e.g. out of file descriptors: try again shortly instead of spinning
      accept_retry_.expires_after(std::chrono::milliseconds(100));
      accept_retry_.async_wait([this](beast::error_code e) {
        if (!e) accept();
      });
      return;
    }
    on_accept_(std::move(socket));
    accept();
  });
}

}  // namespace wingman::web::detail
