// wingman/agents/runtime.h: what the agent and the monitor share as processes: the stop request
// (set by SIGINT/SIGTERM in the mains, checked by every wait of the runtime, each at most
// kIdleWait long) and the one exception type that ends a run.
#pragma once

#include <chrono>
#include <stdexcept>

namespace wingman::agents {

/// The longest a wait on a Notifier sleeps before it looks again: everything such a wait waits
/// for (data, credits, matches, START/STOP/LOST) notifies it, so this only bounds how late a
/// signal or a deadline is seen. It was 20 - 50 ms: 20 - 50 wake-ups a second in every idle
/// agent, a cost that grew with the run's wall time and so with N (BENCHMARKS.md, "Idle
/// wake-ups").
inline constexpr std::chrono::milliseconds kIdleWait{200};

/// Asks the runtime to stop (async-signal-safe: a lock-free atomic store).
void request_stop() noexcept;
/// Whether request_stop() was called.
bool stop_requested() noexcept;
/// Installs SIGINT and SIGTERM handlers that call request_stop().
void stop_on_signals();

/// Tells glibc's malloc to keep freed memory in the process: no trimming of the heap's top, and
/// no mmap for large blocks (a 160 KB sample buffer was an mmap, 40 first-touch page faults and
/// a munmap each time, until malloc's dynamic threshold moved; freed heap tops were given back
/// and faulted in again). A page fault costs ~10 us of system time in this project's VMs; an
/// agent's RSS is bounded by its peak use anyway. Call it first in main (the fork server's
/// children inherit it). BENCHMARKS.md, "Page faults, the Discovery Server's period, gettid".
void keep_freed_memory();

/// A failure that ends the run; the agent publishes it as its FAILED status with this reason,
/// the monitor reports it as the run's error.
struct Failure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The run ends because a STOP command said so (another process failed): an agent exits with
/// code 3, not 2, so that the launcher does not take it for a UAV lost.
struct Stopped : Failure {
  using Failure::Failure;
};

}  // namespace wingman::agents
