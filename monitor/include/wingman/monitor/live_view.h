// wingman/monitor/live_view.h: the monitor's terminal output during a run.
//
// On a terminal (and without --plain) a live view redrawn in place four times a second: a
// progress bar of sim time and one row per UAV, indented by depth, with its current leader
// (marked when it is not the nominal one), error norm against that leader and against the lead,
// adaptive gain norm and status; with more UAVs than fit the terminal, the worst are shown and
// the rest counted; recent events below. NO_COLOR turns colours off. Otherwise one progress line
// per second. No DDS here: the monitor hands in what it knows.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "wingman/scenario/scenario.h"
#include "wingman/sim/sim.h"

namespace wingman::monitor {

/// What the monitor knows of one UAV at the moment of drawing.
struct LiveUav {
  enum class State { kStarting, kReady, kRunning, kDone, kFailed, kLost };
  State state = State::kStarting;
  double gain_norm = 0;                   ///< newest: the largest channel's ||Theta||_F
  std::optional<topology::UavIndex> leader;  ///< current leader (after any switch)
};

class LiveView {
 public:
  /// `terminal`: draw the live view (else progress lines). `mode` "lockstep" / "realtime".
  LiveView(const scenario::Scenario& s, bool terminal, std::string mode, std::string run);
  /// How often show() should be called.
  std::chrono::milliseconds interval() const;
  /// Clears the terminal before the first frame (no-op for progress lines).
  void begin() const;
  /// One frame (or line): `k` steps done; tracking and uavs indexed like the formation;
  /// `events` the run's events so far (the newest few are shown).
  void show(std::int64_t k, const std::vector<sim::Tracking>& tracking,
            const std::vector<LiveUav>& uavs, const std::vector<sim::Event>& events) const;

 private:
  void draw(std::int64_t k, const std::vector<sim::Tracking>& tracking,
            const std::vector<LiveUav>& uavs, const std::vector<sim::Event>& events) const;
  void line(std::int64_t k, const std::vector<sim::Tracking>& tracking,
            const std::vector<LiveUav>& uavs) const;
  const scenario::Scenario& s_;
  bool terminal_;
  std::string mode_, run_;
};

}  // namespace wingman::monitor
