// wingman/reference/event.h: what happens to a formation's links during a run, as the records
// (summary.json "events", the live view, the error figure) and the agents' messages carry it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "wingman/scenario/scenario.h"

namespace wingman::reference {

/// Something that happened to the formation during a run. Kinds: "lost" (a UAV left the
/// formation: `uav`), "cut" / "restored" (the link from -> uav), "switch" (uav re-parented
/// from -> to: a scheduled switch or a failover).
struct Event {
  std::int64_t step = 0;  ///< the step at which it took effect
  double t = 0;           ///< step * dt [s]
  std::string kind;
  std::string uav;
  std::string from, to;   ///< empty when not applicable
  std::string cause;      ///< why, for a switch: "scheduled", "lost", "cut", "silent", ...
};

/// "t = 20 s: slot switched from tail to left1 (lost)" and the like (t with 4 significant
/// digits).
std::string to_string(const Event& e);

/// Canonical order of a run's events: by step, then kind (lost, cut, restored, switch), then
/// the UAV's place in the topological order (a UAV not in the formation last). Stable: events
/// equal in all three keep their order. Both the simulator and the monitor sort with it.
void sort_events(const scenario::Scenario& s, std::vector<Event>& events);

}  // namespace wingman::reference
