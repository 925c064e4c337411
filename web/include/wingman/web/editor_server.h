// wingman/web/editor_server.h: the topology editor (wingman topology edit), served to a browser
// over HTTP from a loopback port.
//
// One file is edited at a time. The page draws the formation, sends each edit, and shows what the
// server answers: the document's UAVs and edges, its drawing (topology::draw_dot when the
// formation is valid, the same style otherwise) and every problem the loader finds in the edited
// text (the code of `wingman topology check`), each with the UAVs and edges it names.
//
//   GET  /                  the editor page (and its scripts, embedded in the binary)
//   GET  /api/state         the state below (JSON)
//   POST /api/edit          {"op": "add_uav"|"remove_uav"|"rename_uav"|"add_edge"|"remove_edge"|
//                           "retarget_edge"|"set_role", "id", "to", "from", "new_from",
//                           "new_to", "role": "nominal"|"backup"|""}: applies it, answers the state
//   POST /api/undo, /api/redo   one step back or forward (409 when there is none)
//   POST /api/new           {"shape": "chain"|"star"|"tree"|"v"|"random", "n", "branching",
//                           "seed"}: the text of `wingman topology generate` (an undoable step)
//   POST /api/reload        the file as it is on disk now (an undoable step)
//   POST /api/save          {"force": false}: writes the text to the file (atomically)
//
// State: {"file", "text", "dirty" (text differs from the file as loaded or last saved),
// "can_undo", "can_redo", "nodes": [{"id", "line"}], "edges": [{"from", "to", "role",
// "nominal", "line"}], "problems": [{"line", "message", "text" (file:line: message), "uavs",
// "edges": [[from, to]]}], "dot" (the drawing), "lead"}.
//
// A scenario file can be opened instead: its topology is edited, and its `uavs:` entries are kept
// in step. A renamed UAV keeps its entry (and its mentions in `events:`); a UAV without an entry
// is a problem unless a "*" entry covers it, and so is an entry naming no UAV. Save writes both
// files (each only when changed, each refused when stale). State adds "scenario" (its path or
// null) and "scenario_text".
//
// Refusals change nothing and answer text naming the cause: malformed JSON or a missing field
// 400; an unknown UAV or edge 404; an edit that cannot be applied (an id that is not valid or is
// taken, an edge that exists) 422; a save while the file changed on disk since it was loaded or
// last saved 409; a save of a formation with problems 422 unless "force": true. Unknown path
// 404, wrong method 405, headers over 8 KiB 431, a body over kMaxEditorBody 413.
//
// Threads: one server thread handles every request in turn, so edits are serialized. Every public
// member is thread-safe.
//
// Error policy: the constructor throws topology::TopologyError when the file exists and cannot be
// read as an editable topology, std::invalid_argument for bad options and std::runtime_error
// when it cannot listen (naming the address and the cause).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace wingman::web {

inline constexpr std::uint16_t kDefaultEditorPort = 8090;  ///< wingman topology edit's port
inline constexpr std::size_t kMaxEditorBody = 64u << 10;   ///< one request body [bytes]

struct EditorOptions {
  std::string address = "127.0.0.1";                 ///< IPv4 or IPv6 literal to bind
  std::uint16_t port = kDefaultEditorPort;           ///< TCP port; 0: any free port
  std::size_t max_clients = 16;                      ///< open connections at most
  std::chrono::milliseconds request_timeout{10000};  ///< to receive one HTTP request
  /// A file that does not exist yet starts as this text (e.g. generate_dot's); empty: a chain of
  /// two UAVs.
  std::string new_text;
};

/// "[ADDR:]PORT" into the address and port of `base` (as the dashboard's --http). Throws
/// std::invalid_argument naming `what`.
EditorOptions parse_editor_listen(const std::string& text, const std::string& what,
                                  EditorOptions base = {});

class EditorServer {
 public:
  /// Loads `path` (or starts a new file when it does not exist), listens, and starts the server
  /// thread. A `path` ending in .yaml or .yml is a scenario: its `topology:` file is edited and
  /// its `uavs:` kept in step (see above).
  EditorServer(std::string path, EditorOptions o);
  ~EditorServer();  ///< closes every connection and joins the server thread
  EditorServer(const EditorServer&) = delete;
  EditorServer& operator=(const EditorServer&) = delete;

  std::uint16_t port() const;
  /// "http://ADDR:PORT/".
  std::string url() const;
  /// The topology file edited, and the scenario file kept in step (empty: none).
  std::string file() const;
  std::string scenario() const;
  /// Saves done so far (for logs).
  std::uint64_t saves() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace wingman::web
