// wingman/agents/agent.h: one UAV as a DDS participant (what wingman-agent runs).
//
// The agent loads the scenario, builds its own plant and controller (scenario::plan_uav: the
// same plan, and core::UavSim::step, the same step function as `wingman sim`), takes its
// leader's samples through a LeaderInput, publishes its own samples (for its followers) and
// records (for the monitor), and reports its status. See docs/distributed.md.
#pragma once

#include <memory>
#include <string>

#include "wingman/runtime/options.h"

namespace wingman::agents {

using runtime::AgentOptions;

/// In a fork server (util/fork_server.h), before it forks: loads the scenario file `path` once,
/// so that an agent forked from it for the same file starts with it read and checked (the same
/// scenario::load_scenario; an agent of another file loads its own). A file that does not load
/// is left to the agents, which report it.
void preload_scenario(const std::string& path);

class Agent {
 public:
  /// Loads and plans (std::invalid_argument / topology::TopologyError on bad input,
  /// std::runtime_error when the design cannot hold) and creates the DDS entities
  /// (std::runtime_error naming what failed).
  explicit Agent(const AgentOptions& o);
  ~Agent();
  Agent(const Agent&) = delete;
  Agent& operator=(const Agent&) = delete;

  /// Waits for its peers and START, runs every step, publishes DONE. Returns the process exit
  /// code: 0 completed (or ended as planned), 2 failed (published as FAILED with the reason),
  /// 3 stopped by a STOP command (another process failed; published as FAILED, "stopped: ...").
  /// Never throws.
  int run();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wingman::agents
