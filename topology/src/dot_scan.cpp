#include "dot_scan.h"

#include "dot_lex.h"
#include "ids.h"

namespace wingman::topology::detail {
namespace {

/// One `{ }` level: a graph body or subgraph, which can also be an edge end.
struct Level {
  std::size_t open_line = 0;
  std::size_t members = 0;     ///< node-id mentions inside (an upper bound on its node count)
  std::size_t last_group = 0;  ///< size of the last edge end seen at this level (0: none)
  std::string last_node;       ///< id of that end when it was a single node
  bool pending_arrow = false;  ///< an arrow waits for its target
  bool graph_attrs = false;    ///< inside `graph [ ... ]`
};

class Checker {
 public:
  Checker(std::string_view text, const std::string& name) : lex_(text), name_(name) {}

  ScanResult run() {
    if (!header()) return finish();
    Token t = lex_.next();
    while (!stop_) {
      if (t.kind == Kind::Error) {
        problem(t.line, t.text);
        break;
      }
      Token la = lex_.next();
      body(t, la);
      if (la.kind == Kind::Error) {
        problem(la.line, la.text);
        break;
      }
      if (done_ && la.kind != Kind::End && !stop_) {
        problem(la.line, "text after the end of the graph: " + describe(la));
        break;
      }
      if (la.kind == Kind::End) {
        if (!done_) eof();
        break;
      }
      t = std::move(la);
    }
    return finish();
  }

 private:
  void problem(std::size_t line, std::string msg) {
    if (r_.problems.size() >= kMaxProblems) {
      stop_ = true;
      return;
    }
    r_.problems.push_back(Problem{name_, line, std::move(msg)});
  }
  void fatal(std::size_t line, std::string msg) {
    problem(line, std::move(msg));
    stop_ = true;
  }
  ScanResult finish() { return std::move(r_); }

  // [strict] digraph [ID] '{'
  bool header() {
    Token t = lex_.next();
    if (t.kind == Kind::End) {
      fatal(0, "file is empty; expected 'digraph NAME { ... }'");
      return false;
    }
    if (t.kind == Kind::Error) {
      fatal(t.line, t.text);
      return false;
    }
    if (t.kind == Kind::Id && !t.quoted && fold_case(t.text) == "strict") {
      problem(t.line,
              "'strict' makes Graphviz merge duplicate edges silently; wingman reports them "
              "instead: remove 'strict'");
      t = lex_.next();
    }
    const bool kw = t.kind == Kind::Id && !t.quoted;
    if (kw && fold_case(t.text) == "graph") {
      problem(t.line,
              "'graph' is undirected; a formation is a directed graph: write 'digraph'");
    } else if (!(kw && fold_case(t.text) == "digraph")) {
      fatal(t.line, "expected 'digraph' at the start of the file, found " + describe(t));
      return false;
    }
    t = lex_.next();
    if (t.kind == Kind::Id) t = lex_.next();
    if (t.kind == Kind::Error) {
      fatal(t.line, t.text);
      return false;
    }
    if (t.kind != Kind::LBrace) {
      fatal(t.line, "expected '{' after 'digraph NAME', found " + describe(t));
      return false;
    }
    levels_.emplace_back();
    levels_.back().open_line = t.line;
    return true;
  }

  void endpoint(Level& l, std::size_t size, const std::string& node, std::size_t line) {
    if (l.pending_arrow) {
      edges_ += l.last_group * size;
      if (edges_ > kMaxEdges) {
        fatal(line, "more than " + std::to_string(kMaxEdges) +
                        " edges (after expanding subgraphs); the limit is " +
                        std::to_string(kMaxEdges));
        return;
      }
      if (!l.last_node.empty() && !node.empty())
        r_.edge_lines[{l.last_node, node}].push_back(line);
      l.pending_arrow = false;
    }
    l.last_group = size;
    l.last_node = node;
  }

  void body(const Token& t, const Token& la) {
    Level& l = levels_.back();
    if (subgraph_kw_ > 0 && t.kind != Kind::LBrace && !(subgraph_kw_ == 1 && t.kind == Kind::Id)) {
      problem(t.line, "'subgraph' without a body '{ ... }': referring to a subgraph by name is "
                      "not supported; list its members");
      subgraph_kw_ = 0;
    }
    switch (t.kind) {
      case Kind::Id: return id(t, la, l);
      case Kind::Arrow:
      case Kind::DashDash:
        if (t.kind == Kind::DashDash)
          problem(t.line, "undirected edge '--' in a digraph; write '->'");
        if (in_attr_) return;
        l.pending_arrow = true;
        return;
      case Kind::LBrace:
        if (in_attr_) return;
        if (subgraph_kw_ == 0) r_.anonymous_braces.push_back(t.offset);
        subgraph_kw_ = 0;
        if (levels_.size() >= kMaxNesting) {
          fatal(t.line, "subgraphs nested more than " + std::to_string(kMaxNesting) +
                            " deep; the limit is " + std::to_string(kMaxNesting));
          return;
        }
        levels_.emplace_back();
    levels_.back().open_line = t.line;
        return;
      case Kind::RBrace: {
        if (in_attr_) return;
        const std::size_t members = l.members;
        levels_.pop_back();
        if (levels_.empty()) {
          done_ = true;
          return;
        }
        levels_.back().members += members;
        endpoint(levels_.back(), members, std::string(), t.line);
        return;
      }
      case Kind::LBracket:
        if (in_attr_) {
          problem(t.line, "'[' inside an attribute list; expected ']' first");
          return;
        }
        in_attr_ = true;
        attr_line_ = t.line;
        return;
      case Kind::RBracket:
        if (!in_attr_) {
          problem(t.line, "']' without a matching '['");
          return;
        }
        in_attr_ = false;
        l.graph_attrs = false;
        return;
      case Kind::Equal:
        after_equal_ = true;
        return;
      case Kind::Colon:
        if (!in_attr_) after_colon_ = true;
        return;
      case Kind::Semi:
        if (!in_attr_) {
          l.last_group = 0;
          l.pending_arrow = false;
        }
        return;
      default:
        return;
    }
  }

  void id(const Token& t, const Token& la, Level& l) {
    const bool value = after_equal_, port = after_colon_;
    after_equal_ = after_colon_ = false;
    if (value || port) return;
    if (in_attr_) {
      if (t.text == "lead" && la.kind == Kind::Equal && l.graph_attrs) graph_lead(t);
      return;
    }
    if (la.kind == Kind::Equal) {  // graph attribute statement: ID '=' ID
      if (t.text == "lead") graph_lead(t);
      return;
    }
    if (!t.quoted && is_dot_keyword(t.text)) {
      const std::string k = fold_case(t.text);
      if (k == "subgraph") subgraph_kw_ = 1;
      if (k == "graph") l.graph_attrs = true;
      l.last_group = 0;
      l.pending_arrow = false;
      return;
    }
    if (subgraph_kw_ == 1) {  // the subgraph's name
      subgraph_kw_ = 2;
      return;
    }
    auto [it, fresh] = r_.node_line.emplace(t.text, t.line);
    if (fresh && r_.node_line.size() > kMaxUavs) {
      fatal(t.line, "more than " + std::to_string(kMaxUavs) + " UAVs ('" + display_id(t.text) +
                        "' is number " + std::to_string(r_.node_line.size()) +
                        "); the limit is " + std::to_string(kMaxUavs));
      return;
    }
    ++l.members;
    endpoint(l, 1, t.text, t.line);
  }

  void graph_lead(const Token& t) {
    if (levels_.size() > 1)
      problem(t.line, "graph attribute 'lead' inside a subgraph; set it at the top level");
    else
      r_.lead_line = t.line;
  }

  void eof() {
    if (in_attr_) problem(attr_line_, "the '[' opened here is never closed");
    for (auto it = levels_.rbegin(); it != levels_.rend(); ++it)
      problem(it->open_line, "the '{' opened here is never closed");
  }

  Lexer lex_;
  const std::string& name_;
  ScanResult r_;
  std::vector<Level> levels_;
  std::size_t edges_ = 0;
  std::size_t attr_line_ = 0;
  int subgraph_kw_ = 0;  ///< 1: just after 'subgraph'; 2: after its name
  bool in_attr_ = false, after_equal_ = false, after_colon_ = false;
  bool done_ = false, stop_ = false;
};

}  // namespace

ScanResult scan_dot(std::string_view text, const std::string& name) {
  return Checker(text, name).run();
}

}  // namespace wingman::topology::detail
