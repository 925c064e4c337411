// The editable topology document: a statement tree over the lexer's tokens (reading, queries
// and the check); its edits, as text splices, are in dot_edit.cpp (see dot_document.h).
#include "wingman/topology/dot_document.h"

#include "dot_document_impl.h"

namespace wingman::topology {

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
