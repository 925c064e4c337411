// monitor/src/readiness.h: how the monitor names the UAVs that are not ready yet, in its
// "waiting for" lines and its "not ready after" error, at any formation size.
#pragma once

#include <string>
#include <vector>

#include "wingman/topology/formation.h"
#include "wingmanPubSubTypes.h"

namespace wingman::monitor {

/// `uavs` by state, in the order the states are first met, each state's ids abbreviated
/// (util::abbreviated_list): "uav05 (starting)", or "92 starting (uav092, ..., uav184), 316 never
/// appeared (uav185, ..., uav499)". `seen[i]`: whether UAV i's status has arrived; `state[i]` its
/// last one. Both indexed by formation index.
std::string not_ready_text(const topology::Formation& formation, const std::vector<topology::UavIndex>& uavs,
                           const std::vector<bool>& seen, const std::vector<msg::AgentState>& state);

}  // namespace wingman::monitor
