// wingman/monitor/monitor.h: the formation's observer (what wingman-monitor runs).
//
// Checks that exactly the topology's UAVs take part, starts the run once every agent is READY,
// tracks every follower against its leader and the lead, shows progress (LiveView), and writes
// the same trajectory.csv and summary.json as `wingman sim`.
#pragma once

#include <memory>

#include "wingman/runtime/options.h"

namespace wingman::monitor {

using runtime::MonitorOptions;

class Monitor {
 public:
  /// Loads and plans the scenario (throws like scenario::load_scenario / plan_formation) and
  /// creates the DDS entities (std::runtime_error).
  explicit Monitor(const MonitorOptions& o);
  ~Monitor();
  Monitor(const Monitor&) = delete;
  Monitor& operator=(const Monitor&) = delete;

  /// Runs to the end (--attach: joins the run under way, and Ctrl-C leaves it). Returns the exit
  /// code (runtime::Exit): 0 converged (or detached), 1 ran to the end but did not converge, 2 a
  /// UAV failed, vanished or never appeared, or interrupted, 3 a UAV lost without a plan, 4 the
  /// records have a gap (--take-over). Throws only when the records cannot be written.
  int run();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wingman::monitor
