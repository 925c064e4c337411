// LiveServer's HTTP and WebSocket plumbing (Boost.Beast): accepting connections, answering
// requests, the WebSocket sessions of the dashboard and of Foxglove clients, handing each
// snapshot, event and history to them, and the public API. What they send is built in
// payloads.cpp.
#include "wingman/web/live_server.h"

#include <algorithm>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>

#include "assets.h"
#include "http_common.h"
#include "http_server.h"
#include "live_server_impl.h"

namespace wingman::web {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using json = nlohmann::json;

namespace {

constexpr std::size_t kBodyLimit = 1024;        ///< request body bytes; more: 413
constexpr std::size_t kWsMessageMax = 64 << 10;  ///< one client WebSocket message [bytes]
constexpr double kClientBurst = 1000;           ///< client messages in a burst at most
constexpr double kClientRate = 200;             ///< client messages per second, sustained
constexpr const char* kFoxglove = "foxglove.websocket.v1";
constexpr const char* kServer = "wingman-monitor";

/// True when the comma-separated header value lists `token`.
bool lists(std::string_view header, std::string_view token) {
  while (!header.empty()) {
    const auto comma = header.find(',');
    std::string_view item = header.substr(0, comma);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
    if (item == token) return true;
    if (comma == std::string_view::npos) break;
    header.remove_prefix(comma + 1);
  }
  return false;
}

}  // namespace

Options parse_listen(const std::string& text, const std::string& what, Options base) {
  detail::parse_listen(text, what, base.address, base.port);
  return base;
}

/// One WebSocket client: the dashboard's stream (/ws) or a Foxglove client.
class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(LiveServer::Impl& srv, beast::tcp_stream&& stream, bool foxglove)
      : srv_(srv), ws_(std::move(stream)), foxglove_(foxglove) {}
  ~WsSession() {
    srv_.add_in_flight(-static_cast<std::int64_t>(queue_.size()));
    --srv_.counters.open;
  }

  void start(http::request<http::string_body> req) {
    beast::get_lowest_layer(ws_).expires_never();
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.read_message_max(kWsMessageMax);
    const bool fg = foxglove_;
    ws_.set_option(websocket::stream_base::decorator([fg](websocket::response_type& r) {
      r.set(http::field::server, kServer);
      if (fg) r.set(http::field::sec_websocket_protocol, kFoxglove);
    }));
    ws_.async_accept(req, [self = shared_from_this()](beast::error_code ec) { self->on_accept(ec); });
  }

  bool foxglove() const { return foxglove_; }
  bool closed() const { return closed_; }

  /// Queues one message; over the queue bound the client is disconnected.
  void send(std::shared_ptr<const std::string> data, bool binary) {
    if (closed_) return;
    if (queued_bytes_ + data->size() > srv_.o.max_queue_bytes) {
      ++srv_.counters.dropped;
      return close();
    }
    queued_bytes_ += data->size();
    queue_.push_back({std::move(data), binary});
    srv_.add_in_flight(1);
    if (!writing_) write_next();
  }

  /// Foxglove: the subscription to channel `c` (index into channel_latest), if any.
  std::optional<std::uint32_t> subscription(std::size_t c) const {
    if (c < sub_of_channel_.size() && sub_of_channel_[c] >= 0)
      return static_cast<std::uint32_t>(sub_of_channel_[c]);
    return std::nullopt;
  }

  /// Foxglove Message Data: opcode 0x01, subscription id (u32 LE), timestamp (u64 LE) [ns],
  /// then the message (JSON).
  void send_message(std::uint32_t sub, std::int64_t ns, const std::string& payload) {
    auto frame = std::make_shared<std::string>();
    frame->reserve(13 + payload.size());
    frame->push_back('\x01');
    for (int b = 0; b < 4; ++b) frame->push_back(static_cast<char>((sub >> (8 * b)) & 0xff));
    const auto t = static_cast<std::uint64_t>(std::max<std::int64_t>(ns, 0));
    for (int b = 0; b < 8; ++b) frame->push_back(static_cast<char>((t >> (8 * b)) & 0xff));
    frame->append(payload);
    send(std::move(frame), true);
  }

  void close() {
    if (closed_) return;
    closed_ = true;
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(ws_).socket().close(ec);
  }

 private:
  struct Out {
    std::shared_ptr<const std::string> data;
    bool binary;
  };

  void on_accept(beast::error_code ec) {
    if (ec) return close();
    srv_.sessions.push_back(weak_from_this());
    if (foxglove_) {
      send(std::make_shared<const std::string>(srv_.server_info), false);
      send(std::make_shared<const std::string>(srv_.advertise), false);
    } else {
      send(std::make_shared<const std::string>(srv_.history_json()), false);
      for (const auto& e : srv_.events) send(e, false);
      send(srv_.latest_json(), false);
    }
    read();
  }

  void read() {
    ws_.async_read(in_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->on_read(ec);
    });
  }

  void on_read(beast::error_code ec) {
    if (ec) return close();  // closed by the client, too large, timeout: all end the session
    // A token bucket on client messages: a flood ends the session.
    const auto now = SteadyClock::now();
    tokens_ = std::min(kClientBurst, tokens_ + kClientRate * std::chrono::duration<double>(now - last_).count());
    last_ = now;
    if ((tokens_ -= 1) < 0) {
      ++srv_.counters.dropped;
      return close();
    }
    if (foxglove_ && ws_.got_text()) handle(beast::buffers_to_string(in_.data()));
    in_.consume(in_.size());
    if (!closed_) read();
  }

  void status(int level, const std::string& message) {
    send(std::make_shared<const std::string>(
             json{{"op", "status"}, {"level", level}, {"message", message}}.dump()),
         false);
  }

  /// Foxglove client operations: subscribe and unsubscribe; anything else gets a status.
  void handle(const std::string& text) {
    const json j = json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("op") || !j["op"].is_string())
      return status(2, "expected a JSON object with a string 'op'");
    const std::string op = j["op"].get<std::string>();
    sub_of_channel_.resize(srv_.channel_latest.size(), -1);
    if (op == "subscribe" && j.contains("subscriptions") && j["subscriptions"].is_array()) {
      for (const auto& sub : j["subscriptions"]) {
        if (!sub.is_object() || !sub.contains("id") || !sub.contains("channelId") ||
            !sub["id"].is_number_unsigned() || !sub["channelId"].is_number_unsigned()) {
          status(2, "subscribe: every subscription needs unsigned 'id' and 'channelId'");
          continue;
        }
        const auto id = sub["id"].get<std::uint64_t>();
        const auto ch = sub["channelId"].get<std::uint64_t>();
        if (id > 0xffffffffu) {
          status(2, "subscribe: id " + std::to_string(id) + " does not fit 32 bits");
          continue;
        }
        if (ch == 0 || ch > sub_of_channel_.size()) {
          status(2, "subscribe: no channel " + std::to_string(ch));
          continue;
        }
        const bool reused = std::find(sub_of_channel_.begin(), sub_of_channel_.end(),
                                      static_cast<std::int64_t>(id)) != sub_of_channel_.end();
        if (reused || sub_of_channel_[ch - 1] >= 0) {
          status(2, "subscribe: id " + std::to_string(id) + " or channel " + std::to_string(ch) +
                        " already subscribed");
          continue;
        }
        sub_of_channel_[ch - 1] = static_cast<std::int64_t>(id);
        // The newest message at once (a finished run still shows its last step).
        srv_.ensure_channel(ch - 1);
        if (const auto& p = srv_.channel_latest[ch - 1])
          send_message(static_cast<std::uint32_t>(id), srv_.latest_ns, *p);
      }
    } else if (op == "unsubscribe" && j.contains("subscriptionIds") && j["subscriptionIds"].is_array()) {
      for (const auto& id : j["subscriptionIds"])
        if (id.is_number_unsigned())
          for (auto& s : sub_of_channel_)
            if (s == static_cast<std::int64_t>(id.get<std::uint64_t>())) s = -1;
    } else {
      status(1, "unsupported operation '" + op + "' (this server only streams: subscribe, unsubscribe)");
    }
  }

  void write_next() {
    if (queue_.empty() || closed_) {
      writing_ = false;
      return;
    }
    writing_ = true;
    ws_.binary(queue_.front().binary);
    ws_.async_write(net::buffer(*queue_.front().data),
                    [self = shared_from_this()](beast::error_code ec, std::size_t) {
                      self->queued_bytes_ -= self->queue_.front().data->size();
                      self->queue_.pop_front();
                      self->srv_.add_in_flight(-1);
                      if (ec) return self->close();
                      self->write_next();
                    });
  }

  LiveServer::Impl& srv_;
  websocket::stream<beast::tcp_stream> ws_;
  bool foxglove_;
  beast::flat_buffer in_;
  std::deque<Out> queue_;
  std::size_t queued_bytes_ = 0;
  bool writing_ = false, closed_ = false;
  std::vector<std::int64_t> sub_of_channel_;  ///< Foxglove: subscription id per channel, -1: none
  double tokens_ = kClientBurst;
  SteadyClock::time_point last_ = SteadyClock::now();
};

/// One HTTP connection: requests answered in turn until it closes or upgrades to WebSocket.
class HttpSession : public detail::HttpSession {
 public:
  HttpSession(LiveServer::Impl& srv, tcp::socket&& socket)
      : detail::HttpSession(std::move(socket), limits(srv.o)), srv_(srv) {}
  ~HttpSession() override {
    if (!taken()) --srv_.counters.open;  // else the WebSocket session's
  }

 private:
  static detail::HttpLimits limits(const Options& o) {
    detail::HttpLimits l;
    l.body_limit = kBodyLimit;
    l.body_limit_text = "request body over 1 KiB";
    l.request_timeout = o.request_timeout;
    l.server = kServer;
    return l;
  }

  void on_request(detail::Request&& req) override {
    if (websocket::is_upgrade(req)) return upgrade(std::move(req));
    answer(req);
  }

  void on_refused() override { ++srv_.counters.bad_requests; }

  void upgrade(http::request<http::string_body> req) {
    const auto offered = req[http::field::sec_websocket_protocol];
    const bool foxglove = lists(std::string_view(offered.data(), offered.size()), kFoxglove);
    const std::string target(req.target());
    if (!foxglove && target != "/ws")
      return reply_error(http::status::bad_request,
                         "WebSocket: use path /ws (the dashboard's stream) or subprotocol " +
                             std::string(kFoxglove));
    // The open connection is the WebSocket session's now.
    std::make_shared<WsSession>(srv_, take_stream(), foxglove)->start(std::move(req));
  }

  /// POST /api/switch: live control (--http-control), token first.
  void command(const http::request<http::string_body>& req) {
    const bool keep = req.keep_alive();
    auto refuse = [&](http::status st, const std::string& why) {
      ++srv_.counters.bad_requests;
      auto res = make(st, "application/json", json{{"error", why}}.dump(), req.version(), keep);
      if (st == http::status::unauthorized) res->set(http::field::www_authenticate, "Bearer");
      write(std::move(res));
    };
    if (req.method() != http::verb::post) {
      auto res = make(http::status::method_not_allowed, "text/plain; charset=utf-8", "only POST\n",
                      req.version(), false);
      res->set(http::field::allow, "POST");
      ++srv_.counters.bad_requests;
      return write(std::move(res));
    }
    const std::string& token = srv_.o.control_token;
    if (token.empty() || !srv_.o.on_switch)
      return refuse(http::status::forbidden,
                    "live control is off: this port is read-only (start the run with --http-control)");
    const auto auth = req[http::field::authorization];
    const std::string_view given(auth.data(), auth.size());
    constexpr std::string_view kBearer = "Bearer ";
    if (given.substr(0, kBearer.size()) != kBearer)
      return refuse(http::status::unauthorized,
                    "a command needs the header 'Authorization: Bearer TOKEN' (the token the run printed)");
    // Compared in constant time: the answer's timing says nothing of how much of it matched.
    const std::string_view t = given.substr(kBearer.size());
    unsigned char diff = t.size() == token.size() ? 0 : 1;
    for (std::size_t k = 0; k < token.size(); ++k)
      diff |= static_cast<unsigned char>(token[k] ^ (k < t.size() ? t[k] : 0));
    if (diff != 0) return refuse(http::status::forbidden, "wrong token");
    CommandAnswer a;
    try {
      a = srv_.o.on_switch(req.body());
    } catch (const std::exception& e) {
      a = {500, json{{"error", e.what()}}.dump()};
    }
    if (a.status >= 400) ++srv_.counters.bad_requests;
    write(make(static_cast<http::status>(a.status), "application/json", a.body, req.version(), keep));
  }

  void answer(const http::request<http::string_body>& req) {
    {
      std::string path(req.target());
      if (const auto q = path.find('?'); q != std::string::npos) path.resize(q);
      if (path == "/api/switch") return command(req);
    }
    if (req.method() != http::verb::get && req.method() != http::verb::head) {
      auto res = make(http::status::method_not_allowed, "text/plain; charset=utf-8",
                      "only GET and HEAD\n", req.version(), false);
      res->set(http::field::allow, "GET, HEAD");
      ++srv_.counters.bad_requests;
      return write(std::move(res));
    }
    std::string path(req.target());
    if (const auto q = path.find('?'); q != std::string::npos) path.resize(q);
    const bool keep = req.keep_alive();
    std::shared_ptr<http::response<http::string_body>> res;
    if (path == "/api/formation") {
      res = make(http::status::ok, "application/json", srv_.formation, req.version(), keep);
    } else if (path == "/api/snapshot") {
      res = make(http::status::ok, "application/json", *srv_.latest_json(), req.version(), keep);
    } else if (path == "/api/history") {
      res = make(http::status::ok, "application/json", srv_.history_json(), req.version(), keep);
    } else if (path == "/api/events") {
      std::string list = "[";
      for (const auto& e : srv_.events) list += (list.size() > 1 ? "," : "") + *e;
      res = make(http::status::ok, "application/json", list + "]", req.version(), keep);
    } else if (const detail::Asset* a = detail::find_asset(path);
               a && path.rfind("/editor/", 0) != 0) {  // the editor's page is the editor's
      res = make(http::status::ok, a->type, std::string(a->data()), req.version(), keep);
    } else {
      ++srv_.counters.bad_requests;
      res = make(http::status::not_found, "text/plain; charset=utf-8",
                 "not found: " + path.substr(0, 200) + "\n", req.version(), keep);
    }
    if (req.method() == http::verb::head) {
      const auto size = res->body().size();
      res->body().clear();
      res->content_length(size);
    }
    write(std::move(res));
  }

  std::shared_ptr<http::response<http::string_body>> make(http::status st, std::string_view type,
                                                         std::string body, unsigned version,
                                                         bool keep) {
    return detail::make_response(st, type, std::move(body), version, keep, kServer);
  }

  LiveServer::Impl& srv_;
};

void LiveServer::Impl::start() {
  server.start([this](tcp::socket&& socket) {
    ++counters.connections;
    if (counters.open >= o.max_clients) {
      ++counters.refused;
      beast::error_code ignored;
      socket.close(ignored);
      return;
    }
    ++counters.open;
    server.serve(std::make_shared<HttpSession>(*this, std::move(socket)));
  });
}

void LiveServer::Impl::stop() {
  server.stop([this] {
    for (auto& w : sessions)
      if (auto p = w.lock()) p->close();
    sessions.clear();
  });
}

void LiveServer::Impl::post_flush() {
  std::lock_guard<std::mutex> l(m);
  if (posted) return;
  posted = true;
  net::post(server.ioc(), [this] { flush(); });
}

void LiveServer::Impl::prune() {
  sessions.remove_if([](const std::weak_ptr<WsSession>& w) {
    const auto p = w.lock();
    return !p || p->closed();
  });
}

void LiveServer::Impl::flush() {
  std::optional<Snapshot> snap;
  std::vector<Event> evs;
  bool send_history = false;
  {
    std::lock_guard<std::mutex> l(m);
    snap.swap(pending);
    evs.swap(pending_events);
    std::swap(send_history, history_pending);
    posted = false;
  }
  prune();
  for (const auto& e : evs) {
    auto text = std::make_shared<const std::string>(event_json(e));
    events.push_back(text);
    if (events.size() > kMaxEvents) events.pop_front();
    for (auto& w : sessions)
      if (auto p = w.lock(); p && !p->foxglove()) p->send(text, false);
  }
  if (snap) broadcast_snapshot(std::move(*snap));
  if (send_history) {
    auto text = std::make_shared<const std::string>(history_json());
    for (auto& w : sessions)
      if (auto p = w.lock(); p && !p->foxglove()) p->send(text, false);
  }
  std::lock_guard<std::mutex> l(m);
  if (in_flight <= 0 && !posted) cv.notify_all();
}

void LiveServer::Impl::broadcast_snapshot(Snapshot sn) {
  latest_ns = static_cast<std::int64_t>(std::llround(sn.t * 1e9));
  ++counters.updates_sent;
  latest_snap = std::move(sn);  // moved, not copied
  latest_fresh = false;
  std::fill(channel_fresh.begin(), channel_fresh.end(), 0);
  std::shared_ptr<const std::string> text;  // written once, for the first dashboard client
  for (auto& w : sessions) {
    const auto p = w.lock();
    if (!p || p->closed()) continue;
    if (!p->foxglove()) {
      if (!text) text = latest_json();
      p->send(text, false);
      continue;
    }
    for (std::size_t c = 0; c < channel_latest.size(); ++c)
      if (const auto sub = p->subscription(c)) {
        ensure_channel(c);
        if (channel_latest[c]) p->send_message(*sub, latest_ns, *channel_latest[c]);
      }
  }
}

std::shared_ptr<const std::string> LiveServer::Impl::latest_json() {
  if (!latest_fresh) {
    latest = std::make_shared<const std::string>(snapshot_json.write(latest_snap, o.keep_serving));
    latest_fresh = true;
    ++counters.snapshots_written;
  }
  return latest;
}

LiveServer::LiveServer(const scenario::Scenario& s, Options o) : impl_(std::make_unique<Impl>(s, std::move(o))) {
  impl_->start();
}

LiveServer::~LiveServer() { impl_->stop(); }

std::uint16_t LiveServer::port() const { return impl_->server.port(); }

std::string LiveServer::url() const { return detail::url(impl_->o.address, impl_->server.port()); }

void LiveServer::update(Snapshot s) {
  {
    std::lock_guard<std::mutex> l(impl_->m);
    impl_->pending = std::move(s);
  }
  impl_->post_flush();
}

void LiveServer::event(Event e) {
  {
    std::lock_guard<std::mutex> l(impl_->m);
    impl_->pending_events.push_back(std::move(e));
    if (impl_->pending_events.size() > kMaxEvents)
      impl_->pending_events.erase(impl_->pending_events.begin());
  }
  impl_->post_flush();
}

void LiveServer::history(double t, const std::vector<double>& error_norms) {
  auto& h = *impl_;
  std::lock_guard<std::mutex> l(h.m);
  const std::size_t call = h.history_calls++;
  if (call % h.history_stride != 0) {
    h.history_tail = Impl::HistoryPoint{t, error_norms};
    return;
  }
  h.history_tail.reset();
  h.history.push_back({t, error_norms});
  if (h.history.size() <= kHistoryPoints) return;
  // Twice the stride: keep the even positions (calls at multiples of the new stride); the
  // newest, if dropped, stays as the tail.
  h.history_stride *= 2;
  if (h.history.size() % 2 == 0) h.history_tail = std::move(h.history.back());
  std::size_t kept = 0;
  for (std::size_t k = 0; k < h.history.size(); k += 2) h.history[kept++] = std::move(h.history[k]);
  h.history.resize(kept);
}

void LiveServer::finish(std::chrono::milliseconds flush) {
  {
    std::lock_guard<std::mutex> l(impl_->m);
    impl_->history_pending = true;
  }
  impl_->post_flush();
  std::unique_lock<std::mutex> l(impl_->m);
  impl_->cv.wait_for(l, flush, [this] { return !impl_->posted && impl_->in_flight <= 0; });
}

LiveServer::Stats LiveServer::stats() const {
  const auto& c = impl_->counters;
  return Stats{c.connections, c.open, c.refused, c.bad_requests, c.dropped, c.updates_sent, c.snapshots_written};
}

}  // namespace wingman::web
