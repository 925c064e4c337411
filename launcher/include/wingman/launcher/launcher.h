// wingman/launcher/launcher.h: `wingman run`: starts one wingman-agent per UAV and a
// wingman-monitor as child processes, forwards Ctrl-C, reaps every child and returns the
// monitor's exit code. The monitor starts the run once every agent is READY. When an agent dies,
// the launcher publishes RUN_LOST naming it (its followers fail over, docs/scenarios.md#faults);
// when the run cannot go on, a STOP; it leaves nothing running.
#pragma once

#include "wingman/runtime/options.h"

namespace wingman::launcher {

struct LaunchOptions : runtime::MonitorOptions {
  /// --discovery was given; otherwise the launcher chooses: static discovery up to
  /// kStaticUpTo UAVs and with security, a Discovery Server of its own above.
  bool discovery_given = false;
  /// Agents forked from one pre-loaded wingman-agent (util/fork_server.h); false: each exec'd.
  bool fork_agents = true;
};

/// `wingman run` flies formations of at most this many UAVs with static discovery by default
/// (docs/performance.md#discovery-static-or-server).
inline constexpr std::size_t kStaticUpTo = 20;

/// Runs the formation. Fills in o.out (the records' folder, default out/<scenario>) and
/// o.dds.run (default: unique per launch). Returns the monitor's exit code (runtime::Exit), or
/// kFailed when the run could not start. Never throws: every error is printed on stderr, one
/// "error: ..." line per problem, before anything starts where it can be.
int launch(LaunchOptions& o);

}  // namespace wingman::launcher
