// wingman/runtime/process.h: what the agent, the monitor and the launcher share as processes: the
// stop request (set by SIGINT/SIGTERM in the mains, checked by every wait of the runtime, each at
// most kIdleWait long), the exception types that end a run, the exit codes, scheduling, logging.
#pragma once

#include <chrono>
#include <stdexcept>
#include <string>

namespace wingman::runtime {

/// The longest a wait on a Notifier sleeps before it looks again: everything such a wait waits
/// for (data, credits, matches, START/STOP/LOST) notifies it, so this only bounds how late a
/// signal or a deadline is seen. Long, because every wake-up of an idle agent costs CPU, and
/// over a run's wall time (which grows with N) they add up (docs/performance.md#idle-wake-ups).
inline constexpr std::chrono::milliseconds kIdleWait{200};

/// Asks the runtime to stop (async-signal-safe: a lock-free atomic store).
void request_stop() noexcept;
/// Whether request_stop() was called.
bool stop_requested() noexcept;
/// Installs SIGINT and SIGTERM handlers that call request_stop().
void stop_on_signals();

/// Tells glibc's malloc to fault in as few pages as it can: in a VM a page fault is expensive
/// (bench/vm_costs.cpp measures it, a copy-on-write in a forked child more than a first touch),
/// and page faults are a large share of an agent's CPU (docs/performance.md#one-malloc-arena). So:
/// - freed memory stays in the process: no trimming of the heap's top, and no mmap for large
///   blocks (otherwise a large sample buffer is mapped, faulted in and unmapped each time until
///   malloc's dynamic threshold moves, and a heap top given back is faulted in again;
///   docs/performance.md#page-faults);
/// - one arena: every thread allocates from the main heap. By default each of Fast DDS's
///   threads that allocates gets an arena of its own (a fresh 64 MiB mapping it faults in page
///   by page), and a sample buffer that a receive thread allocated and the main thread frees
///   goes back to the receive thread's arena, so the arenas that allocate keep growing while
///   freed memory waits in the others; the few allocations per message do not contend (small
///   ones come from each thread's tcache).
/// An agent's RSS stays bounded by its peak use. Call it first in main, before any thread
/// exists (the fork server's children inherit it).
void tune_malloc();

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

/// The exit codes of wingman-agent, wingman-monitor and `wingman run`.
enum class Exit : int {
  kOk = 0,            ///< completed (the monitor and the launcher: and converged)
  kNotConverged = 1,  ///< the monitor and the launcher: ran to the end, not converged
  kFailed = 2,        ///< invalid input, a failure, a UAV lost or never seen, interrupted
  kStopped = 3,       ///< an agent: it obeyed a STOP (another process failed)
  /// the monitor and the launcher: the run completed, but a UAV was lost without a plan (its
  /// followers flew on)
  kUnplannedLoss = 3,
  /// the monitor and the launcher: the run completed, but its records have a gap: the run's
  /// monitor died in realtime and a replacement wrote them from the step it joined on (the gap
  /// is an event in summary.json and rows of `nan` in trajectory.csv)
  kRecordsMissing = 4,
};
constexpr int code(Exit e) { return static_cast<int>(e); }

/// The SCHED_RR priority of --rt-priority auto: low among realtime tasks (the kernel's
/// threaded interrupts run at 50), above every normal one.
inline constexpr int kDefaultRtPriority = 10;

/// What apply_rt_priority did.
struct Scheduling {
  std::string text;     ///< for the log: "SCHED_RR priority 10", "normal (...)"
  std::string refused;  ///< auto, refused: "SCHED_RR priority 10 refused: <why> (it takes ...)"
};

/// Parses --rt-priority: "auto" -1, "off" 0, "1".."99" that priority. Throws
/// std::invalid_argument saying what was expected.
int parse_rt_priority(const std::string& v);

/// Applies --rt-priority to the calling thread. The threads it creates afterwards (a
/// participant's) and the processes it starts inherit it, so call it before either. Why:
/// agents and the monitor wake for every message and every realtime period; in the normal class
/// a wake-up waits for the CPU's current task's slice, in SCHED_RR it preempts it
/// (docs/performance.md#round-robin-scheduling). Auto asks for SCHED_RR in a `realtime` run
/// only: a realtime run is about timing, while a lockstep run is a batch computation, which in
/// SCHED_RR would take the machine from every other process for its length. Auto falls back on
/// normal scheduling when the kernel refuses (not root, no CAP_SYS_NICE, `ulimit -r` too low);
/// throws std::invalid_argument naming --rt-priority when an explicit priority is refused.
Scheduling apply_rt_priority(int rt_priority, bool realtime);

/// spdlog to stderr, "[time] [name] [level] message"; level from `level`, else SPDLOG_LEVEL.
void setup_logging(const std::string& name, const std::string& level);

}  // namespace wingman::runtime
