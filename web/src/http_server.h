// The HTTP server core shared by the dashboard's server (live_server.cpp) and the topology
// editor's (editor_server.cpp) (internal header): one server thread running an io_context, the
// acceptor, and the session that reads requests in turn and writes their answers.
#pragma once

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <future>
#include <list>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "http_common.h"

namespace wingman::web::detail {

using Request = http::request<http::string_body>;

/// Request header bytes an HTTP session reads at most; more: 431 "request headers over 8 KiB".
constexpr std::uint32_t kHeaderLimit = 8192;

/// What one HTTP session accepts and how it names itself.
struct HttpLimits {
  std::size_t body_limit = 1024;  ///< request body bytes; more: 413 with body_limit_text
  std::string body_limit_text;      ///< the 413's text, without the newline
  std::chrono::milliseconds request_timeout{10000};  ///< to receive one request, to write one answer
  std::string server;                                ///< the Server header of the error answers
};

/// One HTTP connection: requests read in turn (within the limits) and handed to on_request,
/// whose answer (write) keeps the connection open for the next one unless it says close. A
/// request over the header or body limit, or malformed, is answered 431, 413 or 400 and the
/// connection closed; end of stream, a timeout or a reset ends the session. Server thread only.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(boost::asio::ip::tcp::socket&& socket, HttpLimits limits);
  virtual ~HttpSession() = default;
  HttpSession(const HttpSession&) = delete;
  HttpSession& operator=(const HttpSession&) = delete;

  /// Reads the first request.
  void start() { read(); }
  /// Closes the socket (its operations end at once); nothing once the stream is taken.
  void close();
  /// True once take_stream() gave the connection away (e.g. to a WebSocket session).
  bool taken() const { return taken_; }

 protected:
  /// A request read: answer it with write() or reply_error(), or take the stream.
  virtual void on_request(Request&& req) = 0;
  /// Called by reply_error() before it answers (the live server counts these).
  virtual void on_refused() {}

  /// Answers `why` (plus a newline, text/plain, HTTP/1.1) with status `st` and closes.
  void reply_error(boost::beast::http::status st, const std::string& why);
  /// Writes `res` within the request timeout, then reads the next request or, when `res` does
  /// not keep the connection alive (or the write failed), shuts the connection down.
  void write(std::shared_ptr<Response> res);
  /// The connection, moved out: the session does nothing with it afterwards.
  boost::beast::tcp_stream take_stream();

 private:
  void read();
  void on_read(boost::beast::error_code ec);
  void shutdown();

  HttpLimits limits_;
  boost::beast::tcp_stream stream_;
  boost::beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  bool taken_ = false;
};

/// The server side: an io_context of one thread with a work guard, the acceptor (bound by
/// listen(), accepting from start() until stop()), and the HTTP sessions to close on stop().
class HttpServer {
 public:
  /// Called on the server thread with each accepted connection: serve() it or close it.
  using OnAccept = std::function<void(boost::asio::ip::tcp::socket&&)>;

  HttpServer() = default;
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  /// Binds and listens on address:port (0: any free port); returns the port bound. Throws as
  /// detail::listen.
  std::uint16_t listen(const std::string& address, std::uint16_t port);
  /// Starts the server thread and accepts connections, each handed to `on_accept`. A failed
  /// accept (e.g. out of file descriptors) is retried after 100 ms; a handler that throws is
  /// caught and the thread runs on.
  void start(OnAccept on_accept);
  /// On the server thread: closes the acceptor, runs `on_stop` (to close other sessions),
  /// closes every session serve() started, and lets the thread end; waits 2 s at most for
  /// that, then stops the io_context. Joins the thread.
  void stop(const std::function<void()>& on_stop = {});
  /// Tracks `session` (to close it on stop()) and starts it. Server thread only.
  void serve(const std::shared_ptr<HttpSession>& session);

  boost::asio::io_context& ioc() { return ioc_; }
  /// The port listen() bound (0 before it).
  std::uint16_t port() const { return port_; }

 private:
  void accept();

  boost::asio::io_context ioc_{1};
  std::optional<boost::asio::executor_work_guard<boost::asio::io_context::executor_type>> work_;
  boost::asio::ip::tcp::acceptor acceptor_{ioc_};
  boost::asio::steady_timer accept_retry_{ioc_};
  std::thread thread_;
  std::future<void> ended_;
  std::uint16_t port_ = 0;
  OnAccept on_accept_;
  std::list<std::weak_ptr<HttpSession>> sessions_;
};

}  // namespace wingman::web::detail
