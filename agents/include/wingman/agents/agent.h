// wingman/agents/agent.h: one UAV as a DDS participant (what wingman-agent runs).
//
// The agent loads the scenario, builds its own plant and controller (scenario::plan_uav: the
// same plan, and core::UavSim::step, the same step function as `wingman sim`), takes its
// leader's samples through a LeaderInput, publishes its own samples (for its followers) and
// records (for the monitor), and reports its status. See README.md, "Flying it distributed".
#pragma once

#include <memory>

#include "wingman/agents/options.h"

namespace wingman::agents {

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
  /// code: 0 completed (or ended as planned), 2 failed (published as FAILED with the reason).
  /// Never throws.
  int run();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wingman::agents
