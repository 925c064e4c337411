#include "dot_scan.h"

#include <cstdio>

#include "ids.h"

namespace wingman::topology::detail {
namespace {

enum class Kind { End, Id, Arrow, DashDash, LBrace, RBrace, LBracket, RBracket, Equal, Semi,
                  Comma, Colon, Plus, Error };

struct Token {
  Kind kind = Kind::End;
  std::string text;  ///< ids: unquoted content (as Boost reads it); errors: the message
  bool quoted = false;
  std::size_t line = 0;
  std::size_t offset = 0;  ///< byte offset of its first character
};

std::string describe(const Token& t) {
  switch (t.kind) {
    case Kind::End: return "end of file";
    case Kind::Id: return "'" + display_id(t.text) + "'";
    case Kind::Arrow: return "'->'";
    case Kind::DashDash: return "'--'";
    case Kind::LBrace: return "'{'";
    case Kind::RBrace: return "'}'";
    case Kind::LBracket: return "'['";
    case Kind::RBracket: return "']'";
    case Kind::Equal: return "'='";
    case Kind::Semi: return "';'";
    case Kind::Comma: return "','";
    case Kind::Colon: return "':'";
    case Kind::Plus: return "'+'";
    case Kind::Error: return "error";
  }
  return "?";
}

class Lexer {
 public:
  explicit Lexer(std::string_view text) : s_(text) {}

  Token next() {
    skip_space_and_comments();
    Token t;
    t.line = line_;
    t.offset = pos_;
    if (!error_.empty()) return error(t, error_);
    if (pos_ >= s_.size()) return t;
    const auto c = static_cast<unsigned char>(s_[pos_]);
    if (is_id_start(c)) {
      const std::size_t b = pos_;
      while (pos_ < s_.size() && is_id_char(static_cast<unsigned char>(s_[pos_]))) ++pos_;
      return id(t, b, pos_, false);
    }
    if (c == '-' || c == '.' || (c >= '0' && c <= '9')) {
      if (c == '-' && pos_ + 1 < s_.size() && s_[pos_ + 1] == '>') return punct(t, Kind::Arrow, 2);
      if (c == '-' && pos_ + 1 < s_.size() && s_[pos_ + 1] == '-')
        return punct(t, Kind::DashDash, 2);
      const std::size_t b = pos_;
      if (c == '-') ++pos_;
      const std::size_t digits_from = pos_;
      while (pos_ < s_.size() && ((s_[pos_] >= '0' && s_[pos_] <= '9') || s_[pos_] == '.')) ++pos_;
      if (pos_ == digits_from) return error(t, "unexpected character '-'");
      return id(t, b, pos_, false);
    }
    if (c == '"') return quoted(t);
    if (c == '<') return html(t);
    switch (c) {
      case '{': return punct(t, Kind::LBrace, 1);
      case '}': return punct(t, Kind::RBrace, 1);
      case '[': return punct(t, Kind::LBracket, 1);
      case ']': return punct(t, Kind::RBracket, 1);
      case '=': return punct(t, Kind::Equal, 1);
      case ';': return punct(t, Kind::Semi, 1);
      case ',': return punct(t, Kind::Comma, 1);
      case ':': return punct(t, Kind::Colon, 1);
      case '+': return punct(t, Kind::Plus, 1);
      default: break;
    }
    if (c < 0x20 || c == 0x7f) return error(t, not_text(c));
    return error(t, std::string("unexpected character '") + static_cast<char>(c) + "'");
  }

 private:
  static bool is_id_start(unsigned char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_' || c >= 0x80;
  }
  static bool is_id_char(unsigned char c) { return is_id_start(c) || (c >= '0' && c <= '9'); }
  static bool is_space(unsigned char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
  }
  static std::string not_text(unsigned char c) {
    char buf[96];
    std::snprintf(buf, sizeof buf,
                  "byte 0x%02x is not text; a topology file is a DOT text file (binary file?)", c);
    return buf;
  }

  Token punct(Token& t, Kind k, std::size_t n) {
    pos_ += n;
    t.kind = k;
    return t;
  }
  Token error(Token& t, std::string msg) {
    t.kind = Kind::Error;
    t.text = std::move(msg);
    pos_ = s_.size();
    return t;
  }
  Token too_long(Token& t, std::size_t n) {
    return error(t, "token of " + std::to_string(n) + " bytes; the limit is " +
                        std::to_string(kMaxTokenBytes) + " bytes");
  }
  Token id(Token& t, std::size_t b, std::size_t e, bool q) {
    if (e - b > kMaxTokenBytes) return too_long(t, e - b);
    t.kind = Kind::Id;
    t.text.assign(s_.substr(b, e - b));
    t.quoted = q;
    return t;
  }

  Token quoted(Token& t) {
    std::string text;
    ++pos_;
    while (pos_ < s_.size()) {
      const char c = s_[pos_];
      if (c == '"') {
        ++pos_;
        t.kind = Kind::Id;
        t.text = std::move(text);
        t.quoted = true;
        return t;
      }
      if (c == '\0') return error(t, not_text(0));
      if (c == '\\' && pos_ + 1 < s_.size()) {
        const char d = s_[pos_ + 1];
        if (d == '"') {
          text += '"';
          pos_ += 2;
          continue;
        }
        if (d == '\n' || d == '\r') {  // line continuation, as Boost reads it
          pos_ += 2;
          if (d == '\r' && pos_ < s_.size() && s_[pos_] == '\n') ++pos_;
          ++line_;
          continue;
        }
      }
      if (c == '\n') ++line_;
      text += c;
      ++pos_;
      if (text.size() > kMaxTokenBytes) return too_long(t, text.size());
    }
    return error(t, "unterminated string: the '\"' opened here is never closed");
  }

  Token html(Token& t) {
    std::size_t depth = 0;
    const std::size_t b = pos_;
    while (pos_ < s_.size()) {
      const char c = s_[pos_++];
      if (c == '\0') return error(t, not_text(0));
      if (c == '\n') ++line_;
      if (c == '<') ++depth;
      if (c == '>' && --depth == 0) return id(t, b, pos_, true);
      if (pos_ - b > kMaxTokenBytes) return too_long(t, pos_ - b);
    }
    return error(t, "unterminated HTML string: the '<' opened here is never closed");
  }

  void skip_space_and_comments() {
    while (pos_ < s_.size()) {
      const auto c = static_cast<unsigned char>(s_[pos_]);
      if (c == '\n') {
        ++line_;
        ++pos_;
        at_line_start_ = true;
        continue;
      }
      if (is_space(c)) {
        ++pos_;
        continue;
      }
      const bool slash = c == '/' && pos_ + 1 < s_.size();
      if ((c == '#' && at_line_start_) || (slash && s_[pos_ + 1] == '/')) {
        while (pos_ < s_.size() && s_[pos_] != '\n') {
          if (s_[pos_] == '\0') {
            error_ = not_text(0);
            return;
          }
          ++pos_;
        }
        continue;
      }
      if (slash && s_[pos_ + 1] == '*') {
        const std::size_t open = line_;
        const auto end = s_.find("*/", pos_ + 2);
        const std::size_t stop = end == std::string_view::npos ? s_.size() : end + 2;
        for (; pos_ < stop; ++pos_) {
          if (s_[pos_] == '\n') ++line_;
          if (s_[pos_] == '\0') {
            error_ = not_text(0);
            return;
          }
        }
        if (end == std::string_view::npos) {
          line_ = open;
          error_ = "unterminated comment: the '/*' opened here is never closed";
          return;
        }
        continue;
      }
      at_line_start_ = false;
      return;
    }
  }

  std::string_view s_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
  bool at_line_start_ = true;
  std::string error_;
};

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
