// The statement tree of an editable topology document (dot_document.h), shared by the reading
// (dot_document.cpp) and the editing (dot_edit.cpp) halves.
#pragma once

#include <algorithm>
#include <map>
#include <memory>
#include <regex>
#include <set>

#include "dot_lex.h"
#include "dot_scan.h"
#include "ids.h"

#include "wingman/topology/dot_document.h"

namespace wingman::topology {

using detail::Kind;
using detail::Token;

namespace doc {
inline constexpr std::size_t kNone = static_cast<std::size_t>(-1);

inline bool is_keyword(const Token& t, const char* k) {
  return t.kind == Kind::Id && !t.quoted && fold_case(t.text) == k;
}
inline bool is_edge_op(const Token& t) { return t.kind == Kind::Arrow || t.kind == Kind::DashDash; }
}  // namespace doc

using doc::is_edge_op;
using doc::is_keyword;
using doc::kNone;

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

}  // namespace wingman::topology
