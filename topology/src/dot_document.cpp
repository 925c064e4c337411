// The editable topology document: a statement tree over the lexer's tokens, and edits as text
// splices (see dot_document.h).
#include "wingman/topology/dot_document.h"

#include <algorithm>
#include <map>
#include <memory>
#include <regex>
#include <set>

#include "dot_lex.h"
#include "dot_scan.h"
#include "ids.h"

namespace wingman::topology {

using detail::Kind;
using detail::Token;

const char* role_name(Role r) {
  switch (r) {
    case Role::kNominal:
      return "nominal";
    case Role::kBackup:
      return "backup";
    case Role::kUnmarked:
      break;
  }
  return "";
}

namespace {
constexpr std::size_t kNone = static_cast<std::size_t>(-1);

bool is_keyword(const Token& t, const char* k) {
  return t.kind == Kind::Id && !t.quoted && fold_case(t.text) == k;
}
bool is_edge_op(const Token& t) { return t.kind == Kind::Arrow || t.kind == Kind::DashDash; }
}  // namespace

struct DotDocument::Impl {
  struct Attr {
    std::size_t key = kNone, value = kNone;  ///< token indices (value: kNone without '=')
  };
  /// One operand of an edge statement, or the subject of a node or subgraph statement.
  struct Operand {
    std::size_t first = 0, last = 0;  ///< token range, inclusive (a node's id and port)
    std::size_t id = kNone;           ///< a node's id token
    std::size_t body = kNone;         ///< a subgraph's body (index into bodies)
  };
  enum class Type { kGraphAttr, kDefault, kNode, kEdge, kSubgraph };
  struct Stmt {
    Type type = Type::kNode;
    std::size_t first = 0, last = 0;  ///< token range, inclusive, with its ';' if any
    std::vector<Operand> ops;
    std::size_t lists_first = kNone, lists_last = kNone;  ///< its `[ ... ]` lists' token range
    std::size_t last_rbracket = kNone;
    std::vector<Attr> attrs;
    std::string default_of;  ///< kDefault: "graph", "node" or "edge"
  };
  struct Body {
    std::size_t open = 0, close = 0;  ///< tokens '{' and '}'
    std::vector<Stmt> stmts;
  };
  /// Where an edge is written.
  struct Source {
    std::size_t body = 0, stmt = 0, pair = 0;  ///< statement, and its operands pair..pair+1
    std::size_t from_tok = 0, to_tok = 0;
  };

  std::vector<Token> toks;
  std::vector<Body> bodies;     ///< 0: the graph's body
  std::vector<Source> sources;  ///< parallel to DotDocument::edges_
  /// Node id tokens, and the statement that holds each.
  struct Mention {
    std::size_t tok, body, stmt;
  };
  std::map<std::string, std::vector<Mention>> mentions;

  std::string name;
  explicit Impl(std::string n) : name(std::move(n)) {}

  [[noreturn]] void fail(std::size_t tok, const std::string& what) const {
    throw TopologyError({Problem{name, toks[std::min(tok, toks.size() - 1)].line, what}});
  }
  const Token& at(std::size_t i) const { return toks[std::min(i, toks.size() - 1)]; }

  void parse() {
    std::size_t i = 0;
    if (is_keyword(at(i), "strict")) ++i;
    if (!is_keyword(at(i), "digraph")) fail(i, "expected 'digraph'");
    ++i;
    if (at(i).kind == Kind::Id) ++i;
    if (at(i).kind != Kind::LBrace) fail(i, "expected '{'");
    bodies.emplace_back();
    i = body(i, 0);
    if (at(i).kind != Kind::End) fail(i, "text after the end of the graph");
  }

  /// Parses the body whose '{' is token `i` into bodies[b]; returns the token after its '}'.
  std::size_t body(std::size_t i, std::size_t b) {
    bodies[b].open = i++;
    for (;;) {
      const Token& t = at(i);
      if (t.kind == Kind::RBrace) break;
      if (t.kind == Kind::Semi) {
        ++i;
        continue;
      }
      if (t.kind == Kind::End) fail(i, "the '{' is never closed");
      Stmt s;
      s.first = i;
      if (t.kind == Kind::Id && !t.quoted &&
          (is_keyword(t, "graph") || is_keyword(t, "node") || is_keyword(t, "edge"))) {
        s.type = Type::kDefault;
        s.default_of = fold_case(t.text);
        ++i;
        if (at(i).kind != Kind::LBracket) fail(i, "expected '[' after '" + t.text + "'");
        i = lists(i, s);
      } else if (t.kind == Kind::Id && at(i + 1).kind == Kind::Equal) {
        s.type = Type::kGraphAttr;
        if (at(i + 2).kind != Kind::Id) fail(i + 2, "expected a value after '='");
        s.attrs.push_back(Attr{i, i + 2});
        i += 3;
      } else {
        Operand o;
        i = operand(i, o);
        s.ops.push_back(o);
        s.type = o.body != kNone ? Type::kSubgraph : Type::kNode;
        while (is_edge_op(at(i))) {
          s.type = Type::kEdge;
          Operand p;
          i = operand(i + 1, p);
          s.ops.push_back(p);
        }
        if (at(i).kind == Kind::LBracket) {
          if (s.type == Type::kSubgraph) fail(i, "attributes after a subgraph");
          i = lists(i, s);
        }
      }
      s.last = i - 1;
      if (at(i).kind == Kind::Semi) s.last = i++;
      bodies[b].stmts.push_back(std::move(s));
    }
    bodies[b].close = i;
    return i + 1;
  }

  std::size_t operand(std::size_t i, Operand& o) {
    o.first = i;
    const Token& t = at(i);
    if (is_keyword(t, "subgraph") || t.kind == Kind::LBrace) {
      if (t.kind != Kind::LBrace) {
        ++i;
        if (at(i).kind == Kind::Id) ++i;
        if (at(i).kind != Kind::LBrace) fail(i, "expected '{' after 'subgraph'");
      }
      o.body = bodies.size();
      bodies.emplace_back();
      i = body(i, o.body);
    } else if (t.kind == Kind::Id && !(is_keyword(t, "graph") || is_keyword(t, "node") ||
                                       is_keyword(t, "edge") || is_keyword(t, "digraph"))) {
      o.id = i++;
      for (int port = 0; port < 2 && at(i).kind == Kind::Colon; ++port) {
        if (at(i + 1).kind != Kind::Id) fail(i + 1, "expected a port name after ':'");
        i += 2;
      }
    } else {
      fail(i, "expected a node id or a subgraph, found " + describe(t));
    }
    o.last = i - 1;
    return i;
  }

  std::size_t lists(std::size_t i, Stmt& s) {
    s.lists_first = i;
    while (at(i).kind == Kind::LBracket) {
      ++i;
      while (at(i).kind != Kind::RBracket) {
        if (at(i).kind != Kind::Id) fail(i, "expected an attribute name, found " + describe(at(i)));
        Attr a{i, kNone};
        ++i;
        if (at(i).kind == Kind::Equal) {
          if (at(i + 1).kind != Kind::Id) fail(i + 1, "expected a value after '='");
          a.value = i + 1;
          i += 2;
        }
        s.attrs.push_back(a);
        if (at(i).kind == Kind::Comma || at(i).kind == Kind::Semi) ++i;
      }
      s.last_rbracket = i++;
    }
    s.lists_last = i - 1;
    return i;
  }

  /// The role an attribute list gives (the last role=... wins), or empty.
  std::optional<Role> role_of(const Stmt& s) const {
    std::optional<Role> r;
    for (const Attr& a : s.attrs)
      if (a.value != kNone && toks[a.key].text == "role") {
        const std::string& v = toks[a.value].text;
        r = v == "nominal" ? Role::kNominal : v == "backup" ? Role::kBackup : Role::kUnmarked;
      }
    return r;
  }

  // --- derived structure ---

  /// Node id tokens inside body b (nested ones too), in file order.
  void members(std::size_t b, std::vector<std::size_t>& out) const {
    for (const Stmt& s : bodies[b].stmts)
      for (const Operand& o : s.ops) {
        if (o.id != kNone) out.push_back(o.id);
        if (o.body != kNone) members(o.body, out);
      }
  }

  /// Walks body b in order: mentions, and edges with their roles (`edge [role=...]` defaults are
  /// inherited by subgraphs and apply to the statements after them).
  void walk(std::size_t b, std::optional<Role> inherited, std::vector<DotDocument::Edge>& edges) {
    std::optional<Role> def = inherited;
    for (std::size_t k = 0; k < bodies[b].stmts.size(); ++k) {
      const Stmt& s = bodies[b].stmts[k];
      if (s.type == Type::kDefault && s.default_of == "edge") {
        if (auto r = role_of(s)) def = r;
        continue;
      }
      for (const Operand& o : s.ops) {
        if (o.id != kNone) mentions[toks[o.id].text].push_back(Mention{o.id, b, k});
        if (o.body != kNone) walk(o.body, def, edges);
      }
      if (s.type != Type::kEdge) continue;
      const std::optional<Role> own = role_of(s);
      const Role role = own ? *own : def ? *def : Role::kUnmarked;
      for (std::size_t p = 0; p + 1 < s.ops.size(); ++p) {
        std::vector<std::size_t> from, to;
        if (s.ops[p].id != kNone)
          from.push_back(s.ops[p].id);
        else
          members(s.ops[p].body, from);
        if (s.ops[p + 1].id != kNone)
          to.push_back(s.ops[p + 1].id);
        else
          members(s.ops[p + 1].body, to);
        for (std::size_t f : from)
          for (std::size_t t : to) {
            DotDocument::Edge e;
            e.from = toks[f].text;
            e.to = toks[t].text;
            e.role = role;
            e.line = toks[t].line;
            edges.push_back(std::move(e));
            sources.push_back(Source{b, k, p, f, t});
          }
      }
    }
  }
};

namespace {

struct Splice {
  std::size_t begin, end;
  std::string text;
};

std::string splice_text(const std::string& text, std::vector<Splice> splices) {
  std::sort(splices.begin(), splices.end(),
            [](const Splice& a, const Splice& b) { return a.begin > b.begin; });
  std::string out = text;
  for (const Splice& s : splices) out.replace(s.begin, s.end - s.begin, s.text);
  return out;
}

std::size_t line_start(const std::string& s, std::size_t at) {
  const auto nl = at == 0 ? std::string::npos : s.rfind('\n', at - 1);
  return nl == std::string::npos ? 0 : nl + 1;
}

bool blank(const std::string& s, std::size_t b, std::size_t e) {
  for (std::size_t i = b; i < e; ++i)
    if (s[i] != ' ' && s[i] != '\t' && s[i] != '\r') return false;
  return true;
}

/// The spaces before the first character of the line holding `at`.
std::string indent_at(const std::string& s, std::size_t at) {
  const std::size_t ls = line_start(s, at);
  std::size_t e = ls;
  while (e < s.size() && (s[e] == ' ' || s[e] == '\t')) ++e;
  return s.substr(ls, e - ls);
}

/// [b, e) widened to whole lines when nothing but spaces shares them (so a deleted statement
/// leaves no blank line).
Splice deletion(const std::string& s, std::size_t b, std::size_t e) {
  const std::size_t ls = line_start(s, b);
  std::size_t le = s.find('\n', e);
  if (le == std::string::npos) le = s.size();
  if (blank(s, ls, b) && blank(s, e, le)) return {ls, std::min(le + 1, s.size()), ""};
  // Keep one space between what stays on the line.
  while (b > ls && (s[b - 1] == ' ' || s[b - 1] == '\t')) --b;
  return {b, e, ""};
}

std::string quote_like(const Token& t, const std::string& id) {
  return t.quoted && t.text.find('<') != 0 ? "\"" + id + "\"" : id;
}

}  // namespace

DotDocument::DotDocument(std::string text, std::string name)
    : text_(std::move(text)), name_(std::move(name)) {
  if (text_.size() > kMaxFileBytes)
    throw TopologyError({Problem{name_, 0,
                                 "file is larger than " + std::to_string(kMaxFileBytes) +
                                     " bytes, the limit for a topology file"}});
  reparse();
}

void DotDocument::reparse() {
  detail::ScanResult scan = detail::scan_dot(text_, name_);
  if (!scan.problems.empty()) throw TopologyError(std::move(scan.problems));
  auto impl = std::make_shared<Impl>(name_);
  detail::Lexer lex(text_);
  for (;;) {
    impl->toks.push_back(lex.next());
    if (impl->toks.back().kind == Kind::End) break;
    if (impl->toks.back().kind == Kind::Error)
      impl->fail(impl->toks.size() - 1, impl->toks.back().text);
  }
  impl->parse();
  std::vector<Edge> edges;
  impl->walk(0, std::nullopt, edges);
  // Node order: first mention in the file, as the loader numbers them.
  std::vector<std::pair<std::size_t, std::string>> first;
  for (const auto& [id, ms] : impl->mentions) {
    std::size_t tok = ms.front().tok;
    for (const auto& m : ms) tok = std::min(tok, m.tok);
    first.emplace_back(tok, id);
  }
  std::sort(first.begin(), first.end());
  std::vector<Node> nodes;
  for (const auto& [tok, id] : first) nodes.push_back(Node{id, impl->toks[tok].line});
  // Which in-edge is nominal, by the loader's rule (all candidates when it is ambiguous).
  std::map<std::string, std::vector<std::size_t>> in;
  for (std::size_t k = 0; k < edges.size(); ++k) in[edges[k].to].push_back(k);
  for (const auto& [to, ks] : in) {
    bool marked = false;
    for (auto k : ks) marked = marked || edges[k].role == Role::kNominal;
    for (auto k : ks)
      edges[k].nominal = marked ? edges[k].role == Role::kNominal : edges[k].role != Role::kBackup;
  }
  nodes_ = std::move(nodes);
  edges_ = std::move(edges);
  impl_ = std::move(impl);
}

void DotDocument::commit(std::string text, const std::string& what) {
  std::string old = std::move(text_);
  text_ = std::move(text);
  try {
    reparse();
  } catch (const std::exception& e) {
    text_ = std::move(old);
    reparse();
    throw EditError(what + ": the edited text would not read back (" + e.what() + ")");
  }
}

bool DotDocument::has_node(std::string_view id) const {
  return std::any_of(nodes_.begin(), nodes_.end(), [&](const Node& n) { return n.id == id; });
}

bool DotDocument::has_edge(std::string_view from, std::string_view to) const {
  return std::any_of(edges_.begin(), edges_.end(),
                     [&](const Edge& e) { return e.from == from && e.to == to; });
}

namespace {

void need_node(const DotDocument& d, const std::string& id) {
  if (!d.has_node(id)) throw EditError("no UAV '" + display_id(id) + "' in " + d.name());
}

void need_new_id(const DotDocument& d, const std::string& id) {
  if (auto why = id_problem(id)) throw EditError(*why);
  if (d.has_node(id)) throw EditError("UAV '" + id + "' exists already");
}

std::size_t edge_index(const DotDocument& d, const std::string& from, const std::string& to) {
  need_node(d, from);
  need_node(d, to);
  for (std::size_t k = 0; k < d.edges().size(); ++k)
    if (d.edges()[k].from == from && d.edges()[k].to == to) return k;
  throw EditError("no edge " + display_id(from) + " -> " + display_id(to) + " in " + d.name());
}

/// `id` as DOT writes it: bare when it is a plain identifier, else quoted.
std::string dot_id(const std::string& id) {
  bool plain = !id.empty() && !(id[0] >= '0' && id[0] <= '9') && !is_dot_keyword(id);
  for (char c : id)
    plain = plain && ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '_');
  if (plain) return id;
  std::string q = "\"";
  for (char c : id) q += c == '"' ? std::string("\\\"") : std::string(1, c);
  return q + "\"";
}

std::string statement(const std::string& from, const std::string& to, Role role) {
  std::string s = dot_id(from) + " -> " + dot_id(to);
  if (role != Role::kUnmarked) s += std::string(" [role=") + role_name(role) + "]";
  return s + ";";
}

/// Text edits that need the statement tree.
struct Editor {
  const std::string& text;
  const DotDocument::Impl& im;

  using Stmt = DotDocument::Impl::Stmt;
  const Stmt& stmt_of(const DotDocument::Impl::Source& s) const {
    return im.bodies[s.body].stmts[s.stmt];
  }
  std::size_t begin(const Stmt& s) const { return im.toks[s.first].offset; }
  std::size_t end(const Stmt& s) const { return im.toks[s.last].end; }
  std::string tok_text(std::size_t first, std::size_t last) const {
    return text.substr(im.toks[first].offset, im.toks[last].end - im.toks[first].offset);
  }

  /// Inserts a statement at the end of the graph's body, on a line of its own when the '}' is on
  /// one, indented like the body's last statement.
  Splice append(const std::string& stmt) const {
    const auto& root = im.bodies[0];
    const std::size_t close = im.toks[root.close].offset;
    const std::size_t ls = line_start(text, close);
    std::string indent = "  ";
    if (!root.stmts.empty()) {
      indent = indent_at(text, begin(root.stmts.back()));
    }
    if (blank(text, ls, close) && ls > im.toks[root.open].end)
      return {ls, ls, indent + stmt + "\n"};
    const bool space = close > 0 && (text[close - 1] == ' ' || text[close - 1] == '\n');
    return {close, close, (space ? "" : " ") + stmt + " "};
  }

  /// Inserts statements just after the line of statement s.
  Splice after(const Stmt& s, const std::string& stmts) const {
    const std::size_t e = end(s);
    const std::size_t nl = text.find('\n', e);
    if (nl == std::string::npos) return {e, e, " " + stmts};
    const std::string indent = indent_at(text, begin(s));
    std::string t;
    std::size_t from = 0;
    while (from < stmts.size()) {  // one statement a line
      const auto semi = stmts.find(';', from);
      t += indent + stmts.substr(from, semi + 1 - from) + "\n";
      from = semi + 1;
      while (from < stmts.size() && stmts[from] == ' ') ++from;
    }
    return {nl + 1, nl + 1, t};
  }

  /// Node ids whose every mention lies in statement s's token range: they vanish with it.
  std::vector<std::string> only_in(const Stmt& s, const std::set<std::string>& ids) const {
    std::vector<std::string> out;
    for (const auto& id : ids) {
      const auto it = im.mentions.find(id);
      if (it == im.mentions.end()) continue;
      bool inside = true;
      for (const auto& m : it->second) inside = inside && m.tok >= s.first && m.tok <= s.last;
      if (inside) out.push_back(id);
    }
    return out;
  }

  bool plain(std::size_t body) const {
    for (const Stmt& s : im.bodies[body].stmts)
      if (s.type != DotDocument::Impl::Type::kNode || s.lists_first != kNone) return false;
    return true;
  }

  std::set<std::string> ids_of(const Stmt& s) const {
    std::set<std::string> ids;
    std::vector<std::size_t> toks;
    for (const auto& o : s.ops) {
      if (o.id != kNone) toks.push_back(o.id);
      if (o.body != kNone) im.members(o.body, toks);
    }
    for (auto t : toks) ids.insert(im.toks[t].text);
    return ids;
  }

  std::string attrs_text(const Stmt& s) const {
    return s.lists_first == kNone ? std::string() : " " + tok_text(s.lists_first, s.lists_last);
  }

  /// The text without edge `src` (one of statement s's edges).
  std::string remove_edge(const DotDocument::Impl::Source& src) const {
    const Stmt& s = stmt_of(src);
    const auto& ops = s.ops;
    const std::string attrs = attrs_text(s);
    auto vanish_text = [&](const std::vector<std::string>& ids) {
      std::string t;
      for (const auto& id : ids) t += (t.empty() ? "" : " ") + dot_id(id) + ";";
      return t;
    };
    // Which ids of s are still written by what replaces it decides what must be kept.
    const std::set<std::string> ids = ids_of(s);
    bool all_nodes = true;
    for (const auto& o : ops) all_nodes = all_nodes && o.id != kNone;
    std::vector<std::string> pieces;
    std::set<std::string> written;
    if (all_nodes) {  // a chain: split at the link
      std::vector<std::vector<std::size_t>> chains{{}};
      for (std::size_t k = 0; k < ops.size(); ++k) {
        chains.back().push_back(k);
        if (k == src.pair) chains.emplace_back();
      }
      for (const auto& c : chains) {
        if (c.size() < 2) continue;
        std::string p;
        for (auto k : c) {
          p += (p.empty() ? "" : " -> ") + tok_text(ops[k].first, ops[k].last);
          written.insert(im.toks[ops[k].id].text);
        }
        pieces.push_back(p + attrs + ";");
      }
    } else if (ops.size() == 2) {
      // `a -> {b c}` or `{b c} -> a`: drop the member from the list.
      const std::size_t side = ops[0].body != kNone ? 0 : 1;
      const std::size_t gone = side == 0 ? src.from_tok : src.to_tok;
      const auto& other = ops[1 - side];
      std::vector<std::size_t> mem;
      im.members(ops[side].body, mem);
      if (other.id != kNone && plain(ops[side].body) && mem.size() >= 2) {
        const auto& body = im.bodies[ops[side].body];
        for (const Stmt& m : body.stmts)
          if (m.ops[0].id == gone) {
            const std::size_t b = im.toks[m.first - 1].end, e = im.toks[m.last].end;
            std::vector<Splice> sp{{b, e, ""}};
            std::set<std::string> rest = {im.toks[gone].text};
            const auto v = only_in(s, rest);
            if (!v.empty()) sp.push_back(after(s, vanish_text(v)));
            return splice_text(text, sp);
          }
      }
    }
    if (!all_nodes && pieces.empty()) {  // expand into one statement an edge
      for (const auto& o : ops)
        if (o.body != kNone && !plain(o.body))
          throw EditError("edge " + im.toks[src.from_tok].text + " -> " + im.toks[src.to_tok].text +
                          " is written at line " + std::to_string(im.toks[src.to_tok].line) +
                          " in a statement with a subgraph of statements of its own, which the "
                          "editor does not split: change that line in a text editor");
      for (std::size_t p = 0; p + 1 < ops.size(); ++p) {
        std::vector<std::size_t> from, to;
        if (ops[p].id != kNone)
          from.push_back(ops[p].id);
        else
          im.members(ops[p].body, from);
        if (ops[p + 1].id != kNone)
          to.push_back(ops[p + 1].id);
        else
          im.members(ops[p + 1].body, to);
        for (auto f : from)
          for (auto t : to) {
            if (f == src.from_tok && t == src.to_tok) continue;
            pieces.push_back(dot_id(im.toks[f].text) + " -> " + dot_id(im.toks[t].text) + attrs +
                             ";");
            written.insert(im.toks[f].text);
            written.insert(im.toks[t].text);
          }
      }
    }
    std::set<std::string> dropped;
    for (const auto& id : ids)
      if (!written.count(id)) dropped.insert(id);
    const auto v = only_in(s, dropped);
    for (const auto& id : v) pieces.push_back(dot_id(id) + ";");
    if (pieces.empty()) return splice_text(text, {deletion(text, begin(s), end(s))});
    const std::string indent = indent_at(text, begin(s));
    std::string t;
    for (std::size_t k = 0; k < pieces.size(); ++k)
      t += (k ? "\n" + indent : std::string()) + pieces[k];
    return splice_text(text, {{begin(s), end(s), t}});
  }

  /// The text with the role attribute of statement s (a single edge) set to `role`.
  std::string set_role(const Stmt& s, Role role) const {
    const DotDocument::Impl::Attr* found = nullptr;
    std::size_t index = 0;
    for (std::size_t k = 0; k < s.attrs.size(); ++k)
      if (s.attrs[k].value != kNone && im.toks[s.attrs[k].key].text == "role") {
        found = &s.attrs[k];
        index = k;
      }
    if (found && role != Role::kUnmarked) {
      const Token& v = im.toks[found->value];
      return splice_text(text, {{v.offset, v.end, role_name(role)}});
    }
    if (found) {  // remove `role=x` and one separator next to it
      if (s.attrs.size() == 1) {
        const std::size_t b = im.toks[s.lists_first - 1].end, e = im.toks[s.lists_last].end;
        return splice_text(text, {{b, e, ""}});
      }
      if (index + 1 < s.attrs.size())
        return splice_text(
            text, {{im.toks[found->key].offset, im.toks[s.attrs[index + 1].key].offset, ""}});
      const auto& prev = s.attrs[index - 1];
      const std::size_t b = im.toks[prev.value != kNone ? prev.value : prev.key].end;
      return splice_text(text, {{b, im.toks[found->value].end, ""}});
    }
    if (role == Role::kUnmarked) return text;
    const std::string attr = std::string("role=") + role_name(role);
    if (s.last_rbracket != kNone) {
      const std::size_t at = im.toks[s.last_rbracket].offset;
      const bool empty = im.toks[s.last_rbracket - 1].kind == Kind::LBracket;
      return splice_text(text, {{at, at, (empty ? "" : ", ") + attr}});
    }
    const std::size_t at = im.toks[s.ops.back().last].end;
    return splice_text(text, {{at, at, " [" + attr + "]"}});
  }
};

}  // namespace

void DotDocument::add_uav(const std::string& id) {
  need_new_id(*this, id);
  Editor ed{text_, *impl_};
  commit(splice_text(text_, {ed.append(id + ";")}), "add UAV " + id);
}

void DotDocument::add_edge(const std::string& from, const std::string& to, Role role) {
  need_node(*this, from);
  need_node(*this, to);
  if (from == to)
    throw EditError("edge " + from + " -> " + to + ": a UAV cannot receive from itself");
  if (has_edge(from, to)) throw EditError("edge " + from + " -> " + to + " exists already");
  Editor ed{text_, *impl_};
  commit(splice_text(text_, {ed.append(statement(from, to, role))}),
         "add edge " + from + " -> " + to);
}

void DotDocument::remove_edge(const std::string& from, const std::string& to) {
  const std::size_t k = edge_index(*this, from, to);
  Editor ed{text_, *impl_};
  commit(ed.remove_edge(impl_->sources[k]), "remove edge " + from + " -> " + to);
}

void DotDocument::set_role(const std::string& from, const std::string& to, Role role) {
  const std::size_t k = edge_index(*this, from, to);
  const auto& src = impl_->sources[k];
  const auto& s = impl_->bodies[src.body].stmts[src.stmt];
  Editor ed{text_, *impl_};
  const bool single = s.ops.size() == 2 && s.ops[0].id != kNone && s.ops[1].id != kNone;
  if (single) return commit(ed.set_role(s, role), "set role of " + from + " -> " + to);
  // Written with other edges: split it off into a statement of its own, with its attributes.
  const std::string split = dot_id(from) + " -> " + dot_id(to) + ed.attrs_text(s) + ";";
  DotDocument copy = *this;
  copy.remove_edge(from, to);
  Editor ed2{copy.text_, *copy.impl_};
  copy.commit(splice_text(copy.text_, {ed2.append(split)}), "set role of " + from + " -> " + to);
  copy.set_role(from, to, role);
  commit(copy.text_, "set role of " + from + " -> " + to);
}

void DotDocument::retarget_edge(const std::string& from, const std::string& to,
                                const std::string& new_from, const std::string& new_to) {
  const std::size_t k = edge_index(*this, from, to);
  need_node(*this, new_from);
  need_node(*this, new_to);
  const std::string what = "edge " + from + " -> " + to + " to " + new_from + " -> " + new_to;
  if (from == new_from && to == new_to) return;
  if (new_from == new_to) throw EditError(what + ": a UAV cannot receive from itself");
  if (has_edge(new_from, new_to))
    throw EditError(what + ": " + new_from + " -> " + new_to + " exists already");
  const auto& src = impl_->sources[k];
  const auto& s = impl_->bodies[src.body].stmts[src.stmt];
  Editor ed{text_, *impl_};
  const bool single = s.ops.size() == 2 && s.ops[0].id != kNone && s.ops[1].id != kNone;
  if (single) {  // rename the ends in place: the attributes stay
    std::vector<Splice> sp;
    const Token& f = impl_->toks[src.from_tok];
    const Token& t = impl_->toks[src.to_tok];
    if (new_from != from) sp.push_back({f.offset, f.end, quote_like(f, new_from)});
    if (new_to != to) sp.push_back({t.offset, t.end, quote_like(t, new_to)});
    std::set<std::string> left;
    if (new_from != from) left.insert(from);
    if (new_to != to) left.insert(to);
    std::string keep;
    for (const auto& id : ed.only_in(s, left)) keep += (keep.empty() ? "" : " ") + dot_id(id) + ";";
    if (!keep.empty()) sp.push_back(ed.after(s, keep));
    return commit(splice_text(text_, sp), what);
  }
  // Written with other edges: removed there, added as a statement of its own with the
  // statement's attributes (and its role, when that came from an `edge [...]` default).
  std::string moved = dot_id(new_from) + " -> " + dot_id(new_to) + ed.attrs_text(s) + ";";
  const bool own_role = std::any_of(s.attrs.begin(), s.attrs.end(), [&](const Impl::Attr& a) {
    return a.value != kNone && impl_->toks[a.key].text == "role";
  });
  if (!own_role && edges_[k].role != Role::kUnmarked)
    moved = statement(new_from, new_to, edges_[k].role);
  DotDocument copy = *this;
  copy.remove_edge(from, to);
  Editor ed2{copy.text_, *copy.impl_};
  commit(splice_text(copy.text_, {ed2.append(moved)}), what);
}

void DotDocument::rename_uav(const std::string& id, const std::string& to) {
  need_node(*this, id);
  if (id == to) return;
  need_new_id(*this, to);
  std::vector<Splice> sp;
  for (const auto& m : impl_->mentions.at(id)) {
    const Token& t = impl_->toks[m.tok];
    sp.push_back({t.offset, t.end, quote_like(t, to)});
  }
  // The graph attribute lead, as `lead=x` or `graph [lead=x]` at the top level.
  for (const auto& s : impl_->bodies[0].stmts) {
    if (s.type != Impl::Type::kGraphAttr &&
        !(s.type == Impl::Type::kDefault && s.default_of == "graph"))
      continue;
    for (const auto& a : s.attrs)
      if (a.value != kNone && impl_->toks[a.key].text == "lead" &&
          impl_->toks[a.value].text == id) {
        const Token& v = impl_->toks[a.value];
        sp.push_back({v.offset, v.end, quote_like(v, to)});
      }
  }
  commit(splice_text(text_, sp), "rename UAV " + id + " to " + to);
}

void DotDocument::remove_uav(const std::string& id) {
  need_node(*this, id);
  DotDocument copy = *this;
  for (;;) {
    const auto it = std::find_if(copy.edges_.begin(), copy.edges_.end(),
                                 [&](const Edge& e) { return e.from == id || e.to == id; });
    if (it == copy.edges_.end()) break;
    copy.remove_edge(it->from, it->to);
  }
  std::vector<Splice> sp;
  std::set<std::pair<std::size_t, std::size_t>> done;
  for (const auto& m : copy.impl_->mentions.at(id)) {
    const auto& s = copy.impl_->bodies[m.body].stmts[m.stmt];
    if (s.type != Impl::Type::kNode)
      throw EditError("UAV " + id + " is written at line " +
                      std::to_string(copy.impl_->toks[m.tok].line) +
                      " in a statement the editor does not take apart: change it in a text editor");
    if (!done.insert({m.body, m.stmt}).second) continue;
    const auto& body = copy.impl_->bodies[m.body];
    if (m.body != 0 && body.stmts.size() == 1) {  // the only member of `{ id }`: keep `{ }`
      sp.push_back({copy.impl_->toks[s.first].offset, copy.impl_->toks[s.last].end, ""});
      continue;
    }
    sp.push_back(
        deletion(copy.text_, copy.impl_->toks[s.first].offset, copy.impl_->toks[s.last].end));
  }
  commit(splice_text(copy.text_, sp), "remove UAV " + id);
}

std::vector<LocatedProblem> DotDocument::check() const {
  std::vector<LocatedProblem> out;
  try {
    parse_topology(text_, name_);
    return out;
  } catch (const TopologyError& e) {
    for (const Problem& p : e.problems()) out.push_back(LocatedProblem{p, {}, {}});
  }
  static const std::regex edge_re(R"(edge ([A-Za-z0-9_]+) -> ([A-Za-z0-9_]+))");
  static const std::regex cycle_re(
      R"(nominal edges ((?:[A-Za-z0-9_]+ -> )+[A-Za-z0-9_]+) form a cycle)");
  static const std::regex uav_re(R"(^UAV ([A-Za-z0-9_]+))");
  static const std::regex list_re(
      R"((?:have no leader \(|along nominal edges: )([A-Za-z0-9_, ]+))");
  static const std::regex quoted_re(R"('([A-Za-z0-9_]+)')");
  for (LocatedProblem& lp : out) {
    const std::string& msg = lp.problem.message;
    std::set<std::string> uavs;
    std::set<std::pair<std::string, std::string>> edges;
    std::smatch m;
    if (std::regex_search(msg, m, cycle_re)) {
      std::vector<std::string> ids;
      const std::string chain = m[1];
      static const std::regex id_re("[A-Za-z0-9_]+");
      for (auto it = std::sregex_iterator(chain.begin(), chain.end(), id_re);
           it != std::sregex_iterator(); ++it)
        ids.push_back(it->str());
      for (std::size_t k = 0; k + 1 < ids.size(); ++k) edges.insert({ids[k], ids[k + 1]});
    } else if (std::regex_search(msg, m, edge_re)) {
      edges.insert({m[1], m[2]});
    } else if (std::regex_search(msg, m, uav_re)) {
      uavs.insert(m[1]);
    }
    if (std::regex_search(msg, m, list_re)) {
      const std::string list = m[1];
      static const std::regex id_re("[A-Za-z0-9_]+");
      for (auto it = std::sregex_iterator(list.begin(), list.end(), id_re);
           it != std::sregex_iterator(); ++it)
        if (has_node(it->str())) uavs.insert(it->str());
    }
    if (msg.rfind("UAV ids ", 0) == 0)
      for (auto it = std::sregex_iterator(msg.begin(), msg.end(), quoted_re);
           it != std::sregex_iterator(); ++it)
        if (has_node((*it)[1].str())) uavs.insert((*it)[1].str());
    if (uavs.empty() && edges.empty() && lp.problem.line > 0) {  // what is written on its line
      for (const Edge& e : edges_)
        if (e.line == lp.problem.line) edges.insert({e.from, e.to});
      if (edges.empty())
        for (const Node& n : nodes_)
          if (n.line == lp.problem.line) uavs.insert(n.id);
    }
    for (const auto& e : edges)
      if (has_edge(e.first, e.second)) lp.edges.push_back(e);
    for (const auto& u : uavs)
      if (has_node(u)) lp.uavs.push_back(u);
  }
  return out;
}

}  // namespace wingman::topology
