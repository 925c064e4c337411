#include "wingman/reference/event.h"

#include <algorithm>
#include <cstdio>

namespace wingman::reference {

namespace {
int kind_rank(const std::string& k) {
  if (k == "lost") return 0;
  if (k == "cut") return 1;
  if (k == "restored") return 2;
  return 3;
}
}  // namespace

std::string to_string(const Event& e) {
  char t_text[64];
  std::snprintf(t_text, sizeof t_text, "%.4g", e.t);
  const std::string t = "t = " + std::string(t_text) + " s: ";
  const std::string why = e.cause.empty() ? "" : " (" + e.cause + ")";
  if (e.kind == "lost") return t + e.uav + " lost" + why;
  if (e.kind == "cut") return t + "link " + e.from + " -> " + e.uav + " cut" + why;
  if (e.kind == "restored") return t + "link " + e.from + " -> " + e.uav + " restored" + why;
  if (e.kind == "switch")
    return t + e.uav + " switched from " + (e.from.empty() ? "-" : e.from) + " to " +
           (e.to.empty() ? "none" : e.to) + why;
  return t + e.kind + " " + e.uav + why;
}

void sort_events(const scenario::Scenario& s, std::vector<Event>& events) {
  std::vector<std::size_t> rank(s.formation.size());
  const auto& order = s.formation.topological_order();
  for (std::size_t r = 0; r < order.size(); ++r) rank[order[r]] = r;
  auto uav_rank = [&](const Event& e) {
    const auto i = s.formation.find(e.uav);
    return i ? rank[*i] : order.size();
  };
  std::stable_sort(events.begin(), events.end(), [&](const Event& a, const Event& b) {
    if (a.step != b.step) return a.step < b.step;
    if (kind_rank(a.kind) != kind_rank(b.kind)) return kind_rank(a.kind) < kind_rank(b.kind);
    return uav_rank(a) < uav_rank(b);
  });
}

}  // namespace wingman::reference
