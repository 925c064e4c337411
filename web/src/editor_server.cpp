#include "wingman/web/editor_server.h"

#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <vector>

#include "assets.h"
#include "editor_scenario.h"
#include "http_common.h"
#include "http_server.h"
#include "wingman/topology/dot_document.h"
#include "wingman/topology/formation.h"
#include "wingman/topology/generate.h"
#include "wingman/util/process.h"

namespace wingman::web {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
namespace topo = wingman::topology;
using tcp = net::ip::tcp;
using json = nlohmann::json;

namespace {

constexpr std::size_t kUndoDepth = 1000;  ///< steps kept for undo
constexpr const char* kServer = "wingman-topology-edit";

/// A refusal: HTTP status and the text answered.
struct Refusal {
  http::status status;
  std::string why;
};

std::string text(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

/// The file's bytes, or empty when it does not exist. Throws TopologyError naming the file when
/// it cannot be read or is over the limit.
std::optional<std::string> read_if_exists(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return std::nullopt;
  if (std::filesystem::is_directory(path, ec))
    throw topo::TopologyError(
        {topo::Problem{path, 0, "is a directory; expected a DOT topology file"}});
  std::ifstream in(path, std::ios::binary);
  if (!in) throw topo::TopologyError({topo::Problem{path, 0, "cannot open file for reading"}});
  std::string s;
  char block[1 << 16];
  while (s.size() <= topo::kMaxFileBytes) {
    in.read(block, static_cast<std::streamsize>(sizeof block));
    s.append(block, static_cast<std::size_t>(in.gcount()));
    if (!in) break;
  }
  if (in.bad()) throw topo::TopologyError({topo::Problem{path, 0, "read error"}});
  if (s.size() > topo::kMaxFileBytes)
    throw topo::TopologyError({topo::Problem{
        path, 0, "file is larger than " + std::to_string(topo::kMaxFileBytes) + " bytes"}});
  return s;
}

std::string quote(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + "\"";
}

/// A drawing in draw_dot's style of a document whose formation is not valid (draw_dot needs a
/// valid one): the one UAV without a leader drawn as the lead, nominal edges solid, backups
/// dashed.
std::string draw_document(const topo::DotDocument& d, const std::string& title) {
  std::string dot = "digraph formation {\n";
  dot += "  graph [label=" + quote(title) +
         ", labelloc=t, fontname=\"Helvetica\", rankdir=TB, nodesep=0.3, ranksep=0.5];\n";
  dot += "  node [shape=ellipse, style=filled, fillcolor=\"#dbe9f6\", fontname=\"Helvetica\"];\n";
  dot += "  edge [fontname=\"Helvetica\", fontsize=9];\n";
  std::vector<std::string> roots;
  for (const auto& n : d.nodes()) {
    bool led = false;
    for (const auto& e : d.edges()) led = led || e.to == n.id;
    if (!led) roots.push_back(n.id);
  }
  for (const auto& n : d.nodes()) {
    dot += "  " + quote(n.id) + " [label=" + quote(n.id);
    if (roots.size() == 1 && roots[0] == n.id)
      dot += ", shape=doubleoctagon, penwidth=2, fillcolor=\"gold\"";
    dot += "];\n";
  }
  for (const auto& e : d.edges()) {
    dot += "  " + quote(e.from) + " -> " + quote(e.to);
    dot += e.nominal ? " [role=nominal, penwidth=1.6];\n"
                     : " [role=backup, style=dashed, color=gray50, fontcolor=gray40, "
                       "label=\"backup\", constraint=false];\n";
  }
  return dot + "}\n";
}

}  // namespace

EditorOptions parse_editor_listen(const std::string& text_, const std::string& what,
                                  EditorOptions base) {
  detail::parse_listen(text_, what, base.address, base.port);
  return base;
}

class EditorHttpSession;

struct EditorServer::Impl {
  Impl(std::string p, EditorOptions opt);
  void start();

  // --- the editing session (server thread only) ---
  std::shared_ptr<detail::Response> handle(const http::request<http::string_body>& req);
  json state() const;
  /// Replaces the document's text as one undoable step.
  void step(topo::DotDocument next);
  void edit(const json& j);
  json save(const json& j);

  /// Both texts of one undo step.
  struct Texts {
    std::string dot, yaml;
  };
  Texts texts() const { return {doc->text(), yaml}; }
  void restore(const Texts& t) {
    doc.emplace(t.dot, path);
    yaml = t.yaml;
  }
  /// The scenario's own problems: a UAV without an entry (and no "*"), an entry without a UAV.
  std::vector<topo::LocatedProblem> scenario_problems() const;
  std::vector<topo::LocatedProblem> problems() const {
    auto p = doc->check();
    const auto q = scenario_problems();
    p.insert(p.end(), q.begin(), q.end());
    return p;
  }

  std::string path;  ///< the topology file
  EditorOptions o;
  std::optional<std::string> disk;  ///< the file as loaded or last saved (empty: did not exist)
  std::optional<topo::DotDocument> doc;
  std::string scenario;                  ///< the scenario file opened, if one was (else empty)
  std::optional<std::string> yaml_disk;  ///< the scenario as loaded or last saved
  std::string yaml;                      ///< the scenario's text, kept in step
  std::vector<Texts> undo, redo;
  std::atomic<std::uint64_t> save_count{0};
  std::atomic<std::size_t> open{0};

  detail::HttpServer server;
};

/// One HTTP connection of the editor: requests answered in turn until it closes.
class EditorHttpSession : public detail::HttpSession {
 public:
  EditorHttpSession(EditorServer::Impl& srv, tcp::socket&& socket)
      : HttpSession(std::move(socket), limits(srv.o)), srv_(srv) {}
  ~EditorHttpSession() override { --srv_.open; }

 private:
  static detail::HttpLimits limits(const EditorOptions& o) {
    detail::HttpLimits l;
    l.body_limit = kMaxEditorBody;
    l.body_limit_text = "request body over " + std::to_string(kMaxEditorBody) + " bytes";
    l.request_timeout = o.request_timeout;
    l.server = kServer;
    return l;
  }
  void on_request(detail::Request&& req) override { write(srv_.handle(req)); }

  EditorServer::Impl& srv_;
};

EditorServer::Impl::Impl(std::string p, EditorOptions opt) : path(std::move(p)), o(std::move(opt)) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".yaml" || ext == ".yml") {  // a scenario: edit its topology, keep its uavs: in step
    scenario = path;
    yaml_disk = read_if_exists(scenario);
    if (!yaml_disk) throw std::invalid_argument(scenario + ": no such scenario file");
    yaml = *yaml_disk;
    const auto t = detail::scenario_topology(yaml);
    if (!t)
      throw std::invalid_argument(scenario + ": no top-level 'topology:' naming the topology file");
    std::filesystem::path tp = *t;
    if (tp.is_relative()) tp = std::filesystem::path(scenario).parent_path() / tp;
    path = tp.lexically_normal().string();
    detail::scenario_uav_keys(yaml, scenario);  // refuses a form it cannot keep in step
    if (!std::filesystem::exists(path))
      throw std::invalid_argument(scenario + ": its topology " + path + " does not exist");
  }
  disk = read_if_exists(path);
  std::string initial;
  if (disk) {
    initial = *disk;
  } else if (!o.new_text.empty()) {
    initial = o.new_text;
  } else {
    topo::GenerateOptions g;
    g.shape = topo::Shape::kChain;
    g.n = 2;
    initial = topo::generate_dot(g);
  }
  doc.emplace(initial, path);
  server.listen(o.address, o.port);
}

json EditorServer::Impl::state() const {
  const topo::DotDocument& d = *doc;
  json nodes = json::array(), edges = json::array(), listed = json::array();
  for (const auto& n : d.nodes()) nodes.push_back({{"id", n.id}, {"line", n.line}});
  for (const auto& e : d.edges())
    edges.push_back({{"from", e.from},
                     {"to", e.to},
                     {"role", topo::role_name(e.role)},
                     {"nominal", e.nominal},
                     {"line", e.line}});
  const auto checked = d.check();  // the loader's verdict, once: it dominates an edit's time
  auto found = checked;
  const auto own = scenario_problems();
  found.insert(found.end(), own.begin(), own.end());
  for (const auto& p : found) {
    json pe = json::array();
    for (const auto& [a, b] : p.edges) pe.push_back({a, b});
    listed.push_back({{"line", p.problem.line},
                      {"message", p.problem.message},
                      {"text", p.problem.to_string()},
                      {"uavs", p.uavs},
                      {"edges", pe}});
  }
  std::string dot, lead;
  if (checked.empty()) {
    const topo::Formation f = topo::parse_topology(d.text(), d.name());
    topo::DrawOptions draw;
    draw.title = std::filesystem::path(path).filename().string();
    dot = topo::draw_dot(f, draw);
    lead = f.uav(f.lead()).id;
  } else {
    dot = draw_document(d, std::filesystem::path(path).filename().string());
  }
  return {{"file", path},
          {"text", d.text()},
          {"scenario", scenario.empty() ? json(nullptr) : json(scenario)},
          {"scenario_text", yaml},
          {"dirty", !disk || *disk != d.text() || (!scenario.empty() && yaml != *yaml_disk)},
          {"exists", disk.has_value()},
          {"can_undo", !undo.empty()},
          {"can_redo", !redo.empty()},
          {"nodes", nodes},
          {"edges", edges},
          {"problems", listed},
          {"lead", lead},
          {"dot", dot}};
}

void EditorServer::Impl::step(topo::DotDocument next) {
  if (next.text() == doc->text()) return;
  undo.push_back(texts());
  if (undo.size() > kUndoDepth) undo.erase(undo.begin());
  redo.clear();
  doc.emplace(std::move(next));
}

std::vector<topo::LocatedProblem> EditorServer::Impl::scenario_problems() const {
  std::vector<topo::LocatedProblem> out;
  if (scenario.empty()) return out;
  std::vector<detail::UavKey> keys;
  try {
    keys = detail::scenario_uav_keys(yaml, scenario);
  } catch (const std::invalid_argument& e) {
    out.push_back({topo::Problem{scenario, 0, e.what()}, {}, {}});
    return out;
  }
  bool wildcard = false;
  for (const auto& k : keys) wildcard = wildcard || k.id == "*";
  for (const auto& k : keys)
    if (k.id != "*" && !doc->has_node(k.id))
      out.push_back(
          {topo::Problem{scenario, k.line,
                         "uavs." + k.id + ": no UAV '" + k.id + "' in the topology " + path},
           {},
           {}});
  if (!wildcard)
    for (const auto& n : doc->nodes()) {
      bool listed = false;
      for (const auto& k : keys) listed = listed || k.id == n.id;
      if (!listed)
        out.push_back({topo::Problem{scenario, 0,
                                     "UAV '" + n.id +
                                         "' of the topology has no entry under uavs: "
                                         "(and there is no \"*\" entry for the others)"},
                       {n.id},
                       {}});
    }
  return out;
}

namespace {

std::string field(const json& j, const char* name) {
  if (!j.contains(name) || !j[name].is_string())
    throw Refusal{http::status::bad_request,
                  std::string("expected a string field '") + name + "' in the JSON object"};
  return j[name].get<std::string>();
}

void known(const topo::DotDocument& d, const std::string& id) {
  if (!d.has_node(id)) throw Refusal{http::status::not_found, "no UAV '" + id + "' in " + d.name()};
}

void known_edge(const topo::DotDocument& d, const std::string& from, const std::string& to) {
  known(d, from);
  known(d, to);
  if (!d.has_edge(from, to))
    throw Refusal{http::status::not_found, "no edge " + from + " -> " + to + " in " + d.name()};
}

topo::Role role_field(const json& j) {
  const std::string r = j.contains("role") ? field(j, "role") : std::string();
  if (r == "nominal") return topo::Role::kNominal;
  if (r == "backup") return topo::Role::kBackup;
  if (r.empty()) return topo::Role::kUnmarked;
  throw Refusal{http::status::bad_request,
                "role '" + r + "': expected \"nominal\", \"backup\" or \"\" (unmarked)"};
}

}  // namespace

void EditorServer::Impl::edit(const json& j) {
  const std::string op = field(j, "op");
  topo::DotDocument next = *doc;
  try {
    if (op == "add_uav") {
      next.add_uav(field(j, "id"));
    } else if (op == "remove_uav") {
      const auto id = field(j, "id");
      known(next, id);
      next.remove_uav(id);
    } else if (op == "rename_uav") {
      const auto id = field(j, "id");
      known(next, id);
      const auto to = field(j, "to");
      next.rename_uav(id, to);
      if (!scenario.empty()) {  // a renamed UAV keeps its entry and its events
        undo.push_back(texts());
        redo.clear();
        doc.emplace(std::move(next));
        yaml = detail::rename_in_scenario(yaml, id, to);
        return;
      }
    } else if (op == "add_edge") {
      const auto from = field(j, "from"), to = field(j, "to");
      known(next, from);
      known(next, to);
      next.add_edge(from, to, role_field(j));
    } else if (op == "remove_edge") {
      const auto from = field(j, "from"), to = field(j, "to");
      known_edge(next, from, to);
      next.remove_edge(from, to);
    } else if (op == "retarget_edge") {
      const auto from = field(j, "from"), to = field(j, "to");
      const auto nf = field(j, "new_from"), nt = field(j, "new_to");
      known_edge(next, from, to);
      known(next, nf);
      known(next, nt);
      next.retarget_edge(from, to, nf, nt);
    } else if (op == "set_role") {
      const auto from = field(j, "from"), to = field(j, "to");
      known_edge(next, from, to);
      next.set_role(from, to, role_field(j));
    } else {
      throw Refusal{http::status::bad_request,
                    "unknown op '" + op +
                        "'; expected add_uav, remove_uav, rename_uav, add_edge, remove_edge, "
                        "retarget_edge or set_role"};
    }
  } catch (const topo::EditError& e) {
    throw Refusal{http::status::unprocessable_entity, e.what()};
  }
  step(std::move(next));
}

json EditorServer::Impl::save(const json& j) {
  const bool force = j.contains("force") && j["force"].is_boolean() && j["force"].get<bool>();
  if (j.contains("force") && !j["force"].is_boolean())
    throw Refusal{http::status::bad_request, "'force' must be true or false"};
  std::optional<std::string> now;
  try {
    now = read_if_exists(path);
  } catch (const std::exception& e) {
    throw Refusal{http::status::conflict, std::string(e.what()) + "; nothing written"};
  }
  auto stale = [](const std::string& file, const std::optional<std::string>& then,
                  const std::optional<std::string>& now_) {
    if (now_ != then)
      throw Refusal{http::status::conflict,
                    file + (then ? (now_ ? " changed on disk" : " was deleted") : " was created") +
                        " since it was loaded; nothing written (reload it, or save elsewhere)"};
  };
  stale(path, disk, now);
  if (!scenario.empty()) {
    try {
      stale(scenario, yaml_disk, read_if_exists(scenario));
    } catch (const topo::TopologyError& e) {
      throw Refusal{http::status::conflict, std::string(e.what()) + "; nothing written"};
    }
  }
  const auto found = problems();
  if (!found.empty() && !force) {
    std::string why = "not saved: " + std::to_string(found.size()) + " problem" +
                      (found.size() == 1 ? "" : "s") + " (save with force to write it anyway)";
    for (const auto& p : found) why += "\n" + p.problem.to_string();
    throw Refusal{http::status::unprocessable_entity, why};
  }
  try {
    util::write_file_atomic(path, doc->text());
    disk = doc->text();
    if (!scenario.empty() && yaml != *yaml_disk) {
      util::write_file_atomic(scenario, yaml);
      yaml_disk = yaml;
    }
  } catch (const std::exception& e) {
    throw Refusal{http::status::internal_server_error, e.what()};
  }
  ++save_count;
  json s = state();
  s["saved"] = doc->text().size();
  return s;
}

std::shared_ptr<detail::Response> EditorServer::Impl::handle(
    const http::request<http::string_body>& req) {
  std::string target(req.target());
  if (const auto q = target.find('?'); q != std::string::npos) target.resize(q);
  const bool keep = req.keep_alive();
  const unsigned v = req.version();
  auto reply = [&](http::status st, std::string_view type, std::string body) {
    auto res = detail::make_response(st, type, std::move(body), v, keep, kServer);
    if (req.method() == http::verb::head) {
      const auto size = res->body().size();
      res->body().clear();
      res->content_length(size);
    }
    return res;
  };
  const bool get = req.method() == http::verb::get || req.method() == http::verb::head;
  const bool api_post = target == "/api/edit" || target == "/api/undo" || target == "/api/redo" ||
                        target == "/api/new" || target == "/api/reload" || target == "/api/save";
  if (api_post && req.method() != http::verb::post) {
    auto res = reply(http::status::method_not_allowed, "text/plain; charset=utf-8", "only POST\n");
    res->set(http::field::allow, "POST");
    return res;
  }
  if (!api_post && !get) {
    auto res =
        reply(http::status::method_not_allowed, "text/plain; charset=utf-8", "only GET and HEAD\n");
    res->set(http::field::allow, "GET, HEAD");
    return res;
  }
  try {
    if (target == "/api/state") return reply(http::status::ok, "application/json", text(state()));
    if (api_post) {
      json body = json::object();
      if (!req.body().empty()) {
        body = json::parse(req.body(), nullptr, false);
        if (body.is_discarded() || !body.is_object())
          throw Refusal{http::status::bad_request, "malformed JSON: expected a JSON object"};
      }
      if (target == "/api/edit") {
        edit(body);
      } else if (target == "/api/undo" || target == "/api/redo") {
        auto& from = target == "/api/undo" ? undo : redo;
        auto& to = target == "/api/undo" ? redo : undo;
        if (from.empty())
          throw Refusal{http::status::conflict,
                        std::string("nothing to ") + (target == "/api/undo" ? "undo" : "redo")};
        to.push_back(texts());
        restore(from.back());
        from.pop_back();
      } else if (target == "/api/new") {
        const std::string shape = field(body, "shape");
        topo::GenerateOptions g;
        const auto s = topo::parse_shape(shape);
        if (!s)
          throw Refusal{http::status::bad_request,
                        "shape '" + shape + "': expected chain, star, tree, v or random"};
        g.shape = *s;
        auto number = [&](const char* name, std::uint64_t& out) {
          if (!body.contains(name)) return;
          if (!body[name].is_number_unsigned())
            throw Refusal{http::status::bad_request,
                          std::string("'") + name + "' must be a whole number"};
          out = body[name].get<std::uint64_t>();
        };
        std::uint64_t n = g.n, branching = g.branching;
        number("n", n);
        number("branching", branching);
        number("seed", g.seed);
        g.n = static_cast<std::size_t>(n);
        g.branching = static_cast<std::size_t>(branching);
        try {
          step(topo::DotDocument(topo::generate_dot(g), path));
        } catch (const std::invalid_argument& e) {
          throw Refusal{http::status::unprocessable_entity, e.what()};
        }
      } else if (target == "/api/reload") {
        std::optional<std::string> now;
        try {
          now = read_if_exists(path);
          if (!now) throw Refusal{http::status::not_found, path + " does not exist"};
          std::optional<std::string> y;
          if (!scenario.empty()) {
            y = read_if_exists(scenario);
            if (!y) throw Refusal{http::status::not_found, scenario + " does not exist"};
          }
          topo::DotDocument next(*now, path);
          if (next.text() != doc->text() || (y && *y != yaml)) {
            undo.push_back(texts());
            redo.clear();
            doc.emplace(std::move(next));
            if (y) yaml = *y;
          }
          yaml_disk = y;
        } catch (const topo::TopologyError& e) {
          throw Refusal{http::status::unprocessable_entity, e.what()};
        }
        disk = now;
      } else if (target == "/api/save") {
        return reply(http::status::ok, "application/json", text(save(body)));
      }
      return reply(http::status::ok, "application/json", text(state()));
    }
    std::string asset = target == "/" || target == "/index.html" ? "/editor/" : target;
    const detail::Asset* a = nullptr;
    if (asset.rfind("/editor/", 0) == 0 || asset.rfind("/vendor/viz", 0) == 0)
      a = detail::find_asset(asset);
    if (a) return reply(http::status::ok, a->type, std::string(a->data()));
    return reply(http::status::not_found, "text/plain; charset=utf-8",
                 "not found: " + target.substr(0, 200) + "\n");
  } catch (const Refusal& r) {
    return reply(r.status, "text/plain; charset=utf-8", r.why + "\n");
  } catch (const std::exception& e) {  // a bug: answer it rather than lose the connection
    return reply(http::status::internal_server_error, "text/plain; charset=utf-8",
                 std::string("internal error: ") + e.what() + "\n");
  }
}

void EditorServer::Impl::start() {
  server.start([this](tcp::socket&& socket) {
    if (open >= o.max_clients) {
      beast::error_code ignored;
      socket.close(ignored);
      return;
    }
    ++open;
    server.serve(std::make_shared<EditorHttpSession>(*this, std::move(socket)));
  });
}

EditorServer::EditorServer(std::string path, EditorOptions o)
    : impl_(std::make_unique<Impl>(std::move(path), std::move(o))) {
  impl_->start();
}

EditorServer::~EditorServer() { impl_->server.stop(); }

std::uint16_t EditorServer::port() const { return impl_->server.port(); }

std::string EditorServer::url() const { return detail::url(impl_->o.address, impl_->server.port()); }

std::string EditorServer::file() const { return impl_->path; }

std::string EditorServer::scenario() const { return impl_->scenario; }

std::uint64_t EditorServer::saves() const { return impl_->save_count; }

}  // namespace wingman::web
