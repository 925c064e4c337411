// wingman/agents/runtime.h: what the agent and the monitor share as processes: the stop request
// (set by SIGINT/SIGTERM in the mains, checked by every wait of the runtime, each at most 50 ms
// long) and the one exception type that ends a run.
#pragma once

#include <stdexcept>

namespace wingman::agents {

/// Asks the runtime to stop (async-signal-safe: a lock-free atomic store).
void request_stop() noexcept;
/// Whether request_stop() was called.
bool stop_requested() noexcept;
/// Installs SIGINT and SIGTERM handlers that call request_stop().
void stop_on_signals();

/// A failure that ends the run; the agent publishes it as its FAILED status with this reason,
/// the monitor reports it as the run's error.
struct Failure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace wingman::agents
