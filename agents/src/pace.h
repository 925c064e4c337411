// agents/src/pace.h (private to the agent): what each clock adds to the step loop the two share.
// Realtime paces the steps by the wall clock, in chunks of one publish period, and keeps the
// lag of each chunk for the done line. Lockstep paces them by the data: a producer publishes no
// more than one window (protocol::lockstep_window) ahead of its slowest reader (transport/credits.h).
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "names.h"

namespace wingman::agents {

/// Realtime: steps per chunk, one publish period of wall time (at least 1, at most kMaxBatch).
std::int64_t chunk_steps(const AgentOptions& o, double dt);

/// Realtime: --playout in steps (wall ms * rate = sim ms); by default four chunks. Two cover a
/// leader whose chunk is computed in the same period as ours and arrives one period later, but
/// not one that is a period or two late, which a loaded machine makes common: each such burst
/// halts the reference and then runs it fast (reference/reference.h, "Realtime"), a transient
/// in the follower's error (docs/performance.md#playout-default).
std::int64_t playout_steps(const AgentOptions& o, double dt);

/// Realtime: the shortest wall time between two record messages to the monitor: 100 ms, longer
/// in formations of more than 50 UAVs, so that the monitor gets at most ~500 record messages a
/// second in all (each a delivery, an acknowledgment and a wake-up;
/// docs/performance.md#standby-grandparents). The records all come; only the live view's
/// refresh is coarser.
std::chrono::milliseconds realtime_record_period(std::size_t uavs);

/// Realtime pacing of one agent: chunk [k0, k1] is computed once the wall clock reaches its last
/// step k1 (t0 + k1 dt / rate), on what has arrived by then, and published at once: nothing is
/// computed ahead of its time, and the agent wakes once per period, not once per step.
class RealtimePace {
 public:
  using Clock = std::chrono::steady_clock;

  /// `steps`: the run's last step; the lag buffer is reserved for every chunk of the run (no
  /// heap growth once it has started: docs/performance.md#no-heap-growth-after-start).
  RealtimePace(const AgentOptions& o, double dt, std::int64_t steps);

  /// Steps per chunk (chunk_steps).
  std::int64_t every() const { return every_; }
  /// Step 0's wall time is now; the process's context switches count from here.
  void begin();
  /// Waits until the wall clock reaches step k1, calling `check` at least every 50 ms (it
  /// throws to end the run), and records how late the wait ended (the chunk's lag).
  void wait_for(std::int64_t k1, const std::function<void()>& check);

  /// How long START took to reach this agent [ms], by its source timestamp (the monitor's
  /// clock: exact on one host, across hosts as good as their clocks agree).
  void start_delay(double ms) { start_delay_ms_ = ms; }
  /// A follower's playout delay now [steps], for its largest.
  void playout_seen(std::int64_t steps) { max_playout_ = std::max(max_playout_, steps); }

  double last_lag_ms() const { return last_lag_ms_; }
  double worst_lag_ms() const { return worst_lag_ms_; }
  /// Steps as wall milliseconds.
  double wall_ms(std::int64_t steps) const;
  /// The realtime part of the done line: the lags (worst, last, p50, p99), the process's
  /// context switches per wall second since begin() (voluntary: a thread of it slept, each a
  /// wake-up; involuntary: one was preempted), when START came, and for a follower
  /// (`playout_now` >= 0) its playout delay at the end and at most.
  std::string summary(std::int64_t playout_now) const;

 private:
  /// The q-quantile of the chunks' lags [ms] (0 before the first).
  double lag_quantile(double q) const;

  double step_wall_;  ///< wall seconds per step
  std::int64_t every_;
  Clock::time_point t0_{};
  double start_delay_ms_ = 0;
  double worst_lag_ms_ = 0;  ///< latest start of a chunk behind its wall-clock time
  double last_lag_ms_ = 0;   ///< that of the last chunk (a growing lag shows here)
  std::vector<float> lags_ms_;  ///< every chunk's lag, for the distribution
  std::int64_t max_playout_ = 0;  ///< largest playout delay [steps]
  long voluntary0_ = 0, involuntary0_ = 0;  ///< the process's context switches at begin()
};

/// Lockstep: the producer's side of the credits of one UAV's samples, one credit topic per
/// reader (wingman/consumed/<uav>/<reader>): every follower that may read them and the monitor.
class CreditWindow {
 public:
  /// Whether reader `r` (a UAV id, or kMonitorReader) has left the formation: no credit from it
  /// is waited for any more.
  using Gone = std::function<bool(const std::string&)>;

  /// `readers`: the reader ids; `window`: how many steps past the slowest reader's credit a
  /// message may end (protocol::lockstep_window); `steps`: the run's last step (a credit beyond
  /// it is rejected at the boundary).
  CreditWindow(Dds& dds, const std::string& uav, const std::vector<std::string>& readers,
               Notifier* notifier, std::int64_t window, std::int64_t steps, Boundary& boundary,
               Gone gone);

  /// Takes every credit DDS holds (each checked at the boundary) and says whether a message
  /// ending at step `last` may go: every reader still in the formation has said hello and is
  /// within the window.
  bool allows(std::int64_t last);
  /// The readers that hold a message ending at `last` back: "uav3 (step 120), monitor (not
  /// matched)".
  std::string lagging(std::int64_t last) const;

 private:
  std::string uav_;
  std::int64_t window_, steps_;
  Boundary& boundary_;
  Gone gone_;
  std::vector<std::pair<std::string, dds::DataReader*>> readers_;
  std::map<std::string, std::int64_t> taken_;  ///< reader -> last step it took (kNotMatched)
};

}  // namespace wingman::agents
