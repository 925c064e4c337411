// wingman/web/live_server.h: a live view of a formation for browsers and Foxglove, served over
// HTTP and WebSocket from inside the process that watches the run (wingman-monitor).
//
// One TCP port serves:
//   GET /                 the dashboard page (and its scripts, embedded in the binary)
//   GET /api/formation    the formation: UAVs, nominal leaders, backups, state/input/channel names
//                         and units, tolerances, and the DOT text of its drawing (JSON)
//   GET /api/snapshot     the newest snapshot (JSON, the dashboard's format)
//   GET /api/events       every event so far (JSON array, at most kMaxEvents)
//   GET /api/history      the run's error history so far (JSON, see LiveServer::history())
//   POST /api/switch      live control, only with Options::control_token (--http-control): the
//                         JSON body {"uav": FOLLOWER, "to": NEW_LEADER} goes to
//                         Options::on_switch, which answers (202 sent, 4xx refused); it needs
//                         the header `Authorization: Bearer TOKEN`: without it 401, with another
//                         token 403; with control off 403 (the port stays read-only)
//   WebSocket /ws         the dashboard's stream, as JSON text: on connecting the error history,
//                         every event so far and the newest snapshot; then new events and
//                         snapshots; after finish() the whole history once more
//   WebSocket, subprotocol foxglove.websocket.v1 (any path): the Foxglove WebSocket protocol,
//                         JSON encoding with JSON schemas: one channel per UAV (topic = its id:
//                         state, input, gain_norm, error against its current leader) and the
//                         channel "formation" (progress and per-edge errors)
// Anything else gets a 4xx answer: unknown path 404, method other than GET/HEAD (POST on
// /api/switch) 405, headers
// over 8 KiB 431, a body 413, a malformed request 400; then the connection is closed.
//
// Threads: the server runs its own thread (one Boost.Asio io_context). Every public member is
// thread-safe. update() and event() only copy their argument under a mutex and wake the server
// thread: serialization and sending happen there, the newest snapshot replaces one not yet sent,
// a snapshot is written as JSON only for the clients there are (the dashboard's once for all
// of them, reusing the previous text of every UAV that did not change; for a Foxglove client the
// channels it subscribed to),
// and a client that does not read fast enough is disconnected once its queue exceeds
// Options::max_queue_bytes, so no client can slow the caller.
//
// Error policy: the constructor throws std::invalid_argument for bad options and
// std::runtime_error when it cannot listen (naming the address and the cause). Nothing a client
// sends can throw out of the server thread.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "wingman/scenario/scenario.h"

namespace wingman::web {

/// The answer to a command request: its HTTP status and JSON body.
struct CommandAnswer {
  int status = 200;
  std::string body;
};
/// Handles the JSON body of POST /api/switch (not parsed yet: malformed JSON is the handler's
/// to answer). Runs on the server thread: thread-safe and quick.
using CommandHandler = std::function<CommandAnswer(const std::string& body)>;

/// Where and how to serve.
struct Options {
  std::string address = "127.0.0.1";  ///< IPv4 or IPv6 literal to bind (0.0.0.0: every interface)
  std::uint16_t port = 0;             ///< TCP port; 0: any free port (see LiveServer::port())
  bool keep_serving = false;          ///< the caller keeps serving after finish() (informational:
                                      ///< shown on the page)
  std::size_t max_clients = 64;       ///< open connections at most; more are closed on accept
  std::size_t max_queue_bytes = 16u << 20;  ///< per WebSocket client; over it: disconnected
  std::chrono::milliseconds request_timeout{10000};  ///< to receive one HTTP request
  /// Live control (--http-control): POST /api/switch with `Authorization: Bearer TOKEN` goes to
  /// `on_switch`. Empty token or no handler: off, every command request gets 403.
  std::string control_token;
  CommandHandler on_switch;
};

/// "[ADDR:]PORT" ("8080", "0.0.0.0:8080", "[::1]:8080") into address and port of `base`.
/// Throws std::invalid_argument naming `what` (e.g. "--http") and what was expected.
Options parse_listen(const std::string& text, const std::string& what, Options base = {});

/// One UAV at one recorded step. Vectors follow the scenario's stacked layout
/// (Scenario::state_names, input_names, channel_names); units are SI (Scenario::state_units).
struct UavSnapshot {
  std::string id;
  std::string leader;    ///< its current leader's id; empty for the lead
  std::string status;    ///< "starting", "ready", "running", "done", "failed", "lost", ...
  bool has_data = false;  ///< false until its first sample arrived (then x, u, ... are empty)
  std::vector<double> x;          ///< state x_k [SI]
  std::vector<double> u;          ///< input u_k applied over the step [SI]
  std::vector<double> gain_norm;  ///< ||Theta||_F per channel (0 for the lead and the fixed law)
  std::vector<double> error;      ///< x - x_leader at the same step [SI]; empty for the lead
  double error_norm = 0;          ///< Euclidean norm of error
  bool converged = false;         ///< every |error_i| <= tolerance_i
};

/// The whole formation at one recorded step.
struct Snapshot {
  std::string status = "waiting";  ///< "waiting", "running", "completed", "failed"
  std::string mode;                ///< "lockstep" or "realtime"
  std::int64_t step = -1;          ///< the recorded step shown (-1: none yet)
  std::int64_t steps = 0;          ///< steps of the whole run
  double t = 0;                    ///< sim time of `step` [s]
  double wall_s = 0;               ///< wall time since the run started [s]
  double rtf = 0;                  ///< real-time factor: sim seconds per wall second
  std::vector<UavSnapshot> uavs;   ///< indexed like Scenario::formation
};

/// Something that happened during the run, shown in the dashboard's event list.
struct Event {
  double t = 0;          ///< sim time [s]
  std::string kind;      ///< "started", "converged", "left tolerance", "completed", "failed",
                         ///< and with faults "lost", "cut", "restored", "switch"
  std::string uav;       ///< the UAV concerned, if any
  std::string from, to;  ///< a link or a re-parenting: old and new leader
  std::string detail;    ///< free text
};

inline constexpr std::size_t kMaxEvents = 1000;  ///< kept for late clients; older ones dropped
/// Points of the error history kept per follower: the first, every 2^j-th history() call up to
/// this many, and the newest (at most kHistoryPoints + 1 points).
inline constexpr std::size_t kHistoryPoints = 2000;

class LiveServer {
 public:
  /// Listens on o.address:o.port and starts the server thread. `s` must outlive the server.
  LiveServer(const scenario::Scenario& s, Options o);
  ~LiveServer();  ///< closes every connection and joins the server thread
  LiveServer(const LiveServer&) = delete;
  LiveServer& operator=(const LiveServer&) = delete;

  /// The port actually bound (o.port, or the one picked for port 0).
  std::uint16_t port() const;
  /// "http://ADDR:PORT/" (for 0.0.0.0 / ::, the address as given).
  std::string url() const;

  /// The newest state; replaces a previous one that has not been sent yet. Never blocks on a
  /// client. Call it at most ~10 times a second: every call is serialized and sent to every
  /// client.
  void update(Snapshot s);
  /// Appends to the event list and sends it to every dashboard client. `e.t` is the event's own
  /// sim time; the page lists events in the order of t.
  void event(Event e);
  /// One point of the error history: sim time `t` [s] and, for each follower (the formation's
  /// UAVs with a nominal leader, in formation order), its error norm against its current
  /// leader [SI] (NaN: no sample). Call it for every recorded step, in increasing t; cheap (a
  /// copy under the mutex, nothing is sent). The history is decimated by stride: it keeps the
  /// calls whose index is a multiple of a stride that doubles (1, 2, 4, ...) whenever more than
  /// kHistoryPoints are kept, and always the newest; so a run of any length stays within
  /// (kHistoryPoints + 1) x (followers + 1) doubles (at 200 UAVs: 3.2 MB). Clients get it on
  /// connecting and once more after finish(); JSON {"type": "history", "stride": recorded steps
  /// between kept points, "ids": [followers], "t": [s], "e": [[per follower, 4 significant
  /// digits, null for NaN]]}.
  void history(double t, const std::vector<double>& error_norms);
  /// Sends everything pending, then the whole history to every dashboard client, and waits, at
  /// most `flush`, until every client has received it.
  void finish(std::chrono::milliseconds flush = std::chrono::milliseconds(2000));

  /// Counters, for tests and logs.
  struct Stats {
    std::uint64_t connections = 0;   ///< accepted in total
    std::uint64_t open = 0;          ///< open now
    std::uint64_t refused = 0;       ///< closed on accept (over max_clients)
    std::uint64_t bad_requests = 0;  ///< answered with 4xx
    std::uint64_t dropped = 0;       ///< WebSocket clients disconnected for not reading/flooding
    std::uint64_t updates_sent = 0;  ///< snapshots broadcast (update() calls taken)
    /// Dashboard JSON documents of a snapshot written: only for a snapshot some dashboard
    /// client or GET /api/snapshot asked for, and then once for all of them.
    std::uint64_t snapshots_written = 0;
  };
  Stats stats() const;

  struct Impl;  ///< implementation detail (src/live_server_impl.h)

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace wingman::web
