// The edits of an editable topology document (dot_document.h): each changes only the bytes it
// needs, as text splices, and is committed only when the result reads back.
#include "wingman/topology/dot_document.h"

#include "dot_document_impl.h"

namespace wingman::topology {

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

}  // namespace wingman::topology
