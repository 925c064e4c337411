// The live server's shared state (LiveServer::Impl), private to web/src: live_server.cpp serves
// HTTP and WebSocket with it, payloads.cpp builds what it sends (the formation description, the
// dashboard's snapshot, event and history JSON, the Foxglove channels and their messages).
#pragma once

#include <atomic>
#include <boost/asio.hpp>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <list>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "http_server.h"
#include "snapshot_json.h"
#include "wingman/web/live_server.h"

namespace wingman::web {

namespace net = boost::asio;
using tcp = net::ip::tcp;
using SteadyClock = std::chrono::steady_clock;

class WsSession;

struct LiveServer::Impl {
  Impl(const scenario::Scenario& s, Options o);
  void start();
  void stop();

  // --- any thread ---
  void post_flush();
  void add_in_flight(std::int64_t d) {
    std::lock_guard<std::mutex> l(m);
    in_flight += d;
    if (in_flight <= 0 && !posted) cv.notify_all();
  }

  // --- server thread ---
  void flush();
  /// Takes the snapshot (kept as latest_snap) and sends it to every client: the dashboard's
  /// JSON only when a dashboard client is connected, and to each Foxglove client the channels
  /// it subscribed to, each written once for all of them.
  void broadcast_snapshot(Snapshot s);
  /// The dashboard's JSON of latest_snap, written (snapshot_json) only when it is asked for
  /// after latest_snap changed: with no dashboard client and no GET /api/snapshot, never.
  std::shared_ptr<const std::string> latest_json();
  /// Builds channel_latest[c] from latest_snap unless it is already from it: only for a
  /// channel some Foxglove client subscribed to (at 200 UAVs there are 201 channels, and a
  /// client rarely wants them all; the dashboard alone needs none).
  void ensure_channel(std::size_t c);
  std::string event_json(const Event& e) const;
  /// The history message (LiveServer::history()); copies the points under m.
  std::string history_json();
  void prune();

  const scenario::Scenario& s;
  Options o;

  // Shared with the callers of update()/event()/finish(); guarded by m. Declared before server:
  // sessions destroyed with its io_context's handlers still reach them.
  mutable std::mutex m;
  std::condition_variable cv;
  std::optional<Snapshot> pending;
  std::vector<Event> pending_events;
  bool posted = false;         ///< a flush is posted and has not run yet
  std::int64_t in_flight = 0;  ///< messages queued or being written, over every client
  struct HistoryPoint {
    double t;
    std::vector<double> e;  ///< per follower (history_ids)
  };
  std::vector<HistoryPoint> history;         ///< calls number 0, stride, 2 stride, ...
  std::optional<HistoryPoint> history_tail;  ///< the newest call when not one of those
  std::size_t history_calls = 0, history_stride = 1;
  bool history_pending = false;  ///< the next flush sends the history to every dashboard client

  struct Counters {
    std::atomic<std::uint64_t> connections{0}, open{0}, refused{0}, bad_requests{0}, dropped{0},
        updates_sent{0}, snapshots_written{0};
  } counters;

  detail::HttpServer server;  ///< io_context, server thread, acceptor, HTTP sessions

  std::vector<std::string> history_ids;  ///< the followers, in formation order (constant)

  // Server thread only.
  std::string formation;          ///< /api/formation
  std::string server_info, advertise;  ///< Foxglove: sent to every new client
  Snapshot latest_snap;           ///< the newest snapshot
  std::int64_t latest_ns = 0;     ///< its sim time [ns]
  detail::SnapshotJson snapshot_json;         ///< writes latest (latest_json)
  std::shared_ptr<const std::string> latest;  ///< dashboard JSON of latest_snap, when fresh
  bool latest_fresh = false;                  ///< latest is from latest_snap
  std::vector<std::shared_ptr<const std::string>> channel_latest;  ///< per Foxglove channel
  std::vector<char> channel_fresh;  ///< per channel: channel_latest[c] is from latest_snap
  std::deque<std::shared_ptr<const std::string>> events;          ///< dashboard JSON, bounded
  std::list<std::weak_ptr<WsSession>> sessions;
};

}  // namespace wingman::web
