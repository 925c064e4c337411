// Formation validation and derived data. Rules and messages: topology/README.md.
#include "wingman/topology/formation.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <set>
#include <unordered_map>
#include <utility>

#include "ids.h"

namespace wingman::topology {

std::string Problem::to_string() const {
  std::string s = file;
  if (line > 0) s += ":" + std::to_string(line);
  return s + ": " + message;
}

namespace {
std::string join_problems(const std::vector<Problem>& problems) {
  std::string s;
  for (const auto& p : problems) {
    if (!s.empty()) s += '\n';
    s += p.to_string();
  }
  return s;
}

std::string at_line(std::size_t line) {
  return line > 0 ? " at line " + std::to_string(line) : std::string();
}

std::string name_list(const std::vector<std::string>& names, std::size_t max_shown = 10) {
  std::string s;
  for (std::size_t i = 0; i < names.size() && i < max_shown; ++i) {
    if (i > 0) s += ", ";
    s += names[i];
  }
  if (names.size() > max_shown) s += ", ... (" + std::to_string(names.size()) + " in all)";
  return s;
}
}  // namespace

TopologyError::TopologyError(std::vector<Problem> problems)
    : std::invalid_argument(join_problems(problems)), problems_(std::move(problems)) {}

std::optional<UavIndex> Formation::find(std::string_view id) const {
  for (UavIndex i = 0; i < uavs_.size(); ++i)
    if (uavs_[i].id == id) return i;
  return std::nullopt;
}

std::vector<UavIndex> Formation::path_to_lead(UavIndex i) const {
  std::vector<UavIndex> path{i};
  while (uavs_.at(path.back()).leader) path.push_back(*uavs_[path.back()].leader);
  return path;
}

std::size_t Formation::backup_count() const {
  std::size_t n = 0;
  for (const auto& u : uavs_) n += u.backups.size();
  return n;
}

Formation Formation::build(std::string name, std::vector<std::string> ids,
                           std::vector<std::size_t> id_lines, std::vector<EdgeSpec> edges,
                           std::optional<std::string> declared_lead,
                           std::size_t declared_lead_line) {
  id_lines.resize(ids.size(), 0);
  std::vector<Problem> problems;
  auto problem = [&](std::size_t line, std::string msg) {
    problems.push_back(Problem{name, line, std::move(msg)});
  };

  if (ids.empty()) {
    problem(0, "no UAVs: expected at least one node, e.g. digraph formation { lead -> wing }");
    throw TopologyError(std::move(problems));
  }
  if (ids.size() > kMaxUavs) {
    problem(0, "formation has " + std::to_string(ids.size()) + " UAVs; the limit is " +
                   std::to_string(kMaxUavs));
    throw TopologyError(std::move(problems));
  }

  // Ids: pattern, length, keywords, case collisions.
  std::unordered_map<std::string, UavIndex> index;
  std::map<std::string, UavIndex> folded;
  for (UavIndex i = 0; i < ids.size(); ++i) {
    const std::string& id = ids[i];
    index.emplace(id, i);
    if (auto why = id_problem(id)) {
      problem(id_lines[i], *why);
      continue;
    }
    std::string f = fold_case(id);
    auto [it, fresh] = folded.emplace(f, i);
    if (!fresh)
      problem(id_lines[i], "UAV ids '" + ids[it->second] + "'" + at_line(id_lines[it->second]) +
                               " and '" + id +
                               "' differ only in letter case; ids name files, which must stay "
                               "distinct on case-insensitive file systems");
  }

  const std::size_t n = ids.size();
  std::optional<UavIndex> lead;
  if (declared_lead) {
    auto it = index.find(*declared_lead);
    if (it == index.end())
      problem(declared_lead_line, "graph attribute lead=\"" + display_id(*declared_lead) +
                                      "\": no UAV with that id in this formation");
    else
      lead = it->second;
  }

  // Edges: self-loops, duplicates, edges into a declared lead.
  struct InEdge {
    UavIndex from;
    std::optional<bool> nominal;
    std::size_t line;
  };
  std::vector<std::vector<InEdge>> in(n);
  std::map<std::pair<UavIndex, UavIndex>, std::size_t> seen;  // -> line of first
  for (const auto& e : edges) {
    auto fi = index.find(e.from), ti = index.find(e.to);
    if (fi == index.end() || ti == index.end()) {  // only via Formation::build misuse
      problem(e.line, "edge " + display_id(e.from) + " -> " + display_id(e.to) +
                          ": endpoint is not a declared UAV");
      continue;
    }
    const std::string label = "edge " + display_id(e.from) + " -> " + display_id(e.to);
    if (fi->second == ti->second) {
      problem(e.line, label + ": a UAV cannot receive from itself (self-loop)");
      continue;
    }
    auto [it, fresh] = seen.emplace(std::make_pair(fi->second, ti->second), e.line);
    if (!fresh) {
      problem(e.line, label + ": duplicate edge" +
                          (it->second > 0 ? " (first at line " + std::to_string(it->second) + ")"
                                          : std::string()));
      continue;
    }
    if (lead && ti->second == *lead) {
      problem(e.line, label + ": edge into the lead '" + display_id(ids[*lead]) +
                          "'; the lead receives from nobody");
      continue;
    }
    in[ti->second].push_back(InEdge{fi->second, e.nominal, e.line});
  }

  // The lead: declared, or the one UAV without in-edges.
  std::vector<UavIndex> roots;
  for (UavIndex i = 0; i < n; ++i)
    if (in[i].empty() && (!lead || i != *lead)) roots.push_back(i);
  if (!lead && !declared_lead) {
    if (roots.size() == 1) {
      lead = roots.front();
      roots.clear();
    } else if (roots.empty()) {
      problem(0,
              "no lead UAV: every UAV has an in-edge; expected exactly one UAV without a leader "
              "(or declare the lead with the graph attribute lead=ID)");
    } else {
      std::vector<std::string> names;
      for (auto r : roots) names.push_back(display_id(ids[r]));
      problem(id_lines[roots[1]],
              std::to_string(roots.size()) + " UAVs have no leader (" + name_list(names) +
                  "); expected exactly one lead: give the others a leader, or declare the lead "
                  "with the graph attribute lead=ID");
      roots.clear();
    }
  }
  for (auto r : roots)  // with a declared lead, every other UAV needs a leader
    problem(id_lines[r], "UAV " + display_id(ids[r]) + " has no leader; every UAV except the lead '" +
                             (lead ? display_id(ids[*lead]) : display_id(*declared_lead)) +
                             "' needs one");

  // Nominal leader of each follower.
  std::vector<std::optional<UavIndex>> leader(n);
  std::vector<std::vector<UavIndex>> backups(n);
  std::vector<std::size_t> leader_line(n, 0);
  for (UavIndex i = 0; i < n; ++i) {
    const auto& ins = in[i];
    if (ins.empty()) continue;
    const std::string who = "UAV " + display_id(ids[i]);
    // The edge marked role=nominal; failing that, the one edge not marked role=backup.
    std::vector<const InEdge*> nominal;
    for (const auto& e : ins)
      if (e.nominal == true) nominal.push_back(&e);
    const bool marked = !nominal.empty();
    if (!marked)
      for (const auto& e : ins)
        if (!e.nominal) nominal.push_back(&e);
    if (nominal.size() == 1) {
      leader[i] = nominal[0]->from;
      leader_line[i] = nominal[0]->line;
      for (const auto& e : ins)
        if (&e != nominal[0]) backups[i].push_back(e.from);
      continue;
    }
    std::vector<std::string> names;
    if (nominal.empty()) {
      for (const auto& e : ins) names.push_back(display_id(ids[e.from]));
      problem(ins[0].line, who + ": every in-edge is role=backup (from " + name_list(names) +
                               "); expected one nominal leader");
    } else if (!marked) {
      for (const auto* e : nominal) names.push_back(display_id(ids[e->from]));
      problem(nominal[1]->line, who + " has " + std::to_string(nominal.size()) + " leaders (" +
                                    name_list(names) +
                                    ") and none is marked role=nominal; mark exactly one");
    } else {
      for (const auto* e : nominal) names.push_back(display_id(ids[e->from]) + at_line(e->line));
      problem(nominal[1]->line, who + " has " + std::to_string(nominal.size()) +
                                    " nominal leaders (" + name_list(names) +
                                    "); expected exactly one");
    }
  }

  if (!problems.empty() || !lead) {
    std::stable_sort(problems.begin(), problems.end(), [](const Problem& a, const Problem& b) {
      return (a.line == 0 ? SIZE_MAX : a.line) < (b.line == 0 ? SIZE_MAX : b.line);
    });
    throw TopologyError(std::move(problems));
  }

  // Tree rooted at the lead: breadth-first over nominal children (file order).
  std::vector<std::vector<UavIndex>> children(n);
  for (UavIndex i = 0; i < n; ++i)
    if (leader[i]) children[*leader[i]].push_back(i);
  std::vector<UavIndex> order{*lead};
  std::vector<std::size_t> depth(n, 0);
  std::vector<char> reached(n, 0);
  reached[*lead] = 1;
  for (std::size_t k = 0; k < order.size(); ++k)
    for (UavIndex c : children[order[k]]) {
      reached[c] = 1;
      depth[c] = depth[order[k]] + 1;
      order.push_back(c);
    }
  if (order.size() != n) {
    // Every unreached UAV's leader chain ends in a cycle: report each cycle once.
    std::vector<char> reported(n, 0);
    for (UavIndex i = 0; i < n; ++i) {
      if (reached[i] || reported[i]) continue;
      std::vector<UavIndex> chain;
      std::vector<char> on_chain(n, 0);
      UavIndex u = i;
      while (!on_chain[u] && !reported[u]) {
        on_chain[u] = 1;
        chain.push_back(u);
        u = *leader[u];
      }
      for (auto c : chain) reported[c] = 1;
      if (!on_chain[u]) continue;  // ran into an already reported cycle
      // u is on a new cycle: print it in edge direction (leader -> follower).
      std::vector<UavIndex> cycle{u};
      for (UavIndex v = *leader[u]; v != u; v = *leader[v]) cycle.push_back(v);
      std::reverse(cycle.begin(), cycle.end());  // leader -> follower order
      std::rotate(cycle.begin(), std::min_element(cycle.begin(), cycle.end()), cycle.end());
      std::string s;
      std::size_t line = 0;
      for (auto c : cycle) {
        s += display_id(ids[c]) + " -> ";
        if (line == 0 || (leader_line[c] > 0 && leader_line[c] < line)) line = leader_line[c];
      }
      s += display_id(ids[cycle.front()]);
      problem(line, "nominal edges " + s + " form a cycle, cut off from the lead '" +
                        display_id(ids[*lead]) + "'; expected a tree rooted at the lead");
    }
    std::vector<std::string> cut;
    for (UavIndex i = 0; i < n; ++i)
      if (!reached[i]) cut.push_back(display_id(ids[i]));
    problem(0, std::to_string(cut.size()) + " UAVs not reachable from the lead '" +
                   display_id(ids[*lead]) + "' along nominal edges: " + name_list(cut));
    throw TopologyError(std::move(problems));
  }

  // Subtree sizes: children after parents in `order`, so accumulate in reverse.
  std::vector<std::size_t> subtree(n, 1);
  for (auto it = order.rbegin(); it != order.rend(); ++it)
    if (leader[*it]) subtree[*leader[*it]] += subtree[*it];

  // Backup sources must not lie in the follower's own subtree.
  for (UavIndex f = 0; f < n; ++f)
    for (const auto& e : in[f]) {
      if (e.from == leader[f]) continue;
      std::vector<UavIndex> chain{e.from};  // from the source up towards the lead
      while (chain.back() != f && leader[chain.back()]) chain.push_back(*leader[chain.back()]);
      if (chain.back() != f) continue;
      std::string path;
      for (auto it = chain.rbegin(); it != chain.rend(); ++it)
        path += (path.empty() ? "" : " -> ") + display_id(ids[*it]);
      problem(e.line, "edge " + display_id(ids[e.from]) + " -> " + display_id(ids[f]) +
                          ": backup source " + display_id(ids[e.from]) + " is in " +
                          display_id(ids[f]) + "'s own subtree (" + path +
                          "); switching to it would make a cycle");
    }
  if (!problems.empty()) throw TopologyError(std::move(problems));

  Formation fm;
  fm.name_ = std::move(name);
  fm.lead_ = *lead;
  fm.order_ = std::move(order);
  fm.uavs_.resize(n);
  for (UavIndex i = 0; i < n; ++i) {
    Uav& u = fm.uavs_[i];
    u.id = std::move(ids[i]);
    u.line = id_lines[i];
    u.leader = leader[i];
    u.backups = std::move(backups[i]);
    u.children = std::move(children[i]);
    u.depth = depth[i];
    u.subtree_size = subtree[i];
    fm.depth_ = std::max(fm.depth_, u.depth);
  }
  return fm;
}

}  // namespace wingman::topology
