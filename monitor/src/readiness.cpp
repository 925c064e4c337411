#include "readiness.h"

#include <algorithm>
#include <utility>

#include "wingman/protocol/codec.h"
#include "wingman/util/text.h"

namespace wingman::monitor {

std::string not_ready_text(const topology::Formation& formation, const std::vector<topology::UavIndex>& uavs,
                           const std::vector<bool>& seen, const std::vector<msg::AgentState>& state) {
  std::vector<std::pair<std::string, std::vector<std::string>>> by_state;
  for (topology::UavIndex i : uavs) {
    const std::string s = seen[i] ? protocol::to_string(state[i]) : "never appeared";
    auto g = std::find_if(by_state.begin(), by_state.end(), [&](const auto& p) { return p.first == s; });
    if (g == by_state.end()) g = by_state.insert(by_state.end(), {s, {}});
    g->second.push_back(formation.uav(i).id);
  }
  std::string out;
  for (const auto& [s, ids] : by_state) {
    out += out.empty() ? "" : ", ";
    out += ids.size() == 1 ? ids[0] + " (" + s + ")"
                           : std::to_string(ids.size()) + " " + s + " (" + util::abbreviated_list(ids) + ")";
  }
  return out;
}

}  // namespace wingman::monitor
